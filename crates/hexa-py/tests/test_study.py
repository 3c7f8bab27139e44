"""hexa.study: the rows of `hexa study`, bit for bit but `wall_s`; shards; a dict spec; the
summary table."""

import json

import pytest

import hexa

SPEC = """name = "small"
seed = 1
until = 4

[[automata]]
file = "{root}/automata/navigation.ha"

[[automata]]
file = "{root}/automata/bug2.ha"

[[worlds]]
generate = "clutter"
count = 3
seed = 1
size = 4
"""


@pytest.fixture(scope="module")
def study_file(tmp_path_factory, root):
    path = tmp_path_factory.mktemp("study") / "small.toml"
    path.write_text(SPEC.replace("{root}", str(root)))
    return path


def _rows(text):
    rows = [json.loads(l) for l in text.splitlines() if l.strip()]
    for r in rows:
        r.pop("wall_s")
    return sorted(rows, key=lambda r: r["index"])


def test_the_rows_are_the_clis_but_wall_s(cli, study_file, tmp_path):
    out = tmp_path / "all.jsonl"
    cli("study", study_file, "--out", out, "--quiet")
    s = hexa.study(study_file)
    assert s.name == "small" and s.runs == 6 and len(s) == 6
    ours = [dict(r) for r in s.rows]
    for r in ours:
        r.pop("wall_s")
    assert ours == _rows(out.read_text())
    assert "navigation" in s.summary() and "bug2" in s.summary()


def test_shards_join_to_the_whole_study(study_file):
    whole = hexa.study(study_file)
    parts = [hexa.study(study_file, shard=(k, 3)) for k in range(3)]
    assert [r["index"] for r in parts[1].rows] == [1, 4]
    joined = sorted((r for p in parts for r in p.rows), key=lambda r: r["index"])
    strip = lambda rows: [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]
    assert strip(joined) == strip(whole.rows)
    with pytest.raises(hexa.StudyError):
        hexa.study(study_file, shard=(3, 3))


def test_a_dict_spec_is_a_study_file(root, study_file):
    spec = {
        "name": "small",
        "seed": 1,
        "until": 4,
        "base": str(root),
        "automata": [{"file": "automata/navigation.ha"}, {"file": "automata/bug2.ha"}],
        "worlds": [{"generate": "clutter", "count": 3, "seed": 1, "size": 4}],
    }
    a = hexa.study(spec)
    b = hexa.study(study_file)
    strip = lambda rows: [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]
    assert strip(a.rows) == strip(b.rows)
    df = hexa.study(spec, frame="pandas")
    assert len(df) == 6 and "automaton" in df.columns


def test_a_bad_study_is_a_study_error(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\nnot_a_key = 3\n')
    with pytest.raises(hexa.StudyError) as e:
        hexa.study(bad)
    assert "bad.toml" in str(e.value)
    with pytest.raises(hexa.StudyError):
        hexa.study({"automata": [{"file": "no/such.ha"}], "worlds": [{"generate": "maze"}]})
