"""hexa.study(spec, backend="ray"): the runs as Ray tasks on a local Ray (two CPUs, on the
loopback), the rows those of the in-process study, bit for bit but `wall_s`."""

import os

import pytest

import hexa

try:
    import ray
except ImportError:  # pragma: no cover - depends on the machine
    ray = None


@pytest.fixture(scope="module")
def local_ray():
    if ray is None:
        if os.environ.get("CI"):
            pytest.fail("ray is not installed, and CI runs the Ray test: pip install ray")
        pytest.skip("ray is not installed (pip install ray): the Ray backend is not tested")
    ray.init(num_cpus=2, include_dashboard=False, _node_ip_address="127.0.0.1", log_to_driver=False)
    yield ray
    ray.shutdown()


def test_a_study_on_ray_has_the_rows_of_one_in_process(local_ray, root):
    spec = {
        "name": "on-ray",
        "seed": 2,
        "until": 3,
        "base": str(root),
        "automata": [{"file": "automata/navigation.ha"}, {"file": "automata/bug0.ha"}],
        "worlds": [{"generate": "rooms", "count": 3, "seed": 1, "size": 4}],
    }
    here = hexa.study(spec)
    there = hexa.study(spec, backend="ray", chunk=2)
    strip = lambda rows: [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]
    assert there.runs == here.runs == 6
    assert strip(there.rows) == strip(here.rows)
    shard = hexa.study(spec, backend="ray", shard=(1, 2))
    assert [r["index"] for r in shard.rows] == [1, 3, 5]
    assert strip(shard.rows) == [r for r in strip(here.rows) if r["index"] % 2 == 1]
