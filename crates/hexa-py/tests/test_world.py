"""hexa.world: generated and imported worlds, the scenario `hexa world` writes."""

import pytest

import hexa


def _body(text):
    return "\n".join(l for l in text.splitlines() if not l.startswith("# hexa world") and not l.startswith("# Optimal") and not l.startswith("# Published")).strip()


def test_a_generated_world_is_the_clis(cli, root):
    w = hexa.world.generate("maze", seed=3, size=4.0)
    p = cli("world", "--kind", "maze", "--seed", "3", "--size", "4")
    assert _body(w.toml) == _body(p.stdout)
    assert w.optimal_m > 0
    assert "maze" in w.name
    run = hexa.load(root / "automata" / "navigation.ha").run(scenario=w, until=1.0, plots=False)
    assert run.summary["steps"] == 100


def test_a_bad_kind_is_a_world_error():
    with pytest.raises(hexa.WorldError) as e:
        hexa.world.generate("castle")
    assert "castle" in str(e.value)
    with pytest.raises(hexa.WorldError):
        hexa.world.generate("rooms", size=-1)


MAP = """type octile
height 6
width 8
map
........
........
...@@...
...@@...
........
........
"""
SCEN = """version 1
0\tx.map\t8\t6\t0\t0\t7\t5\t9.24264069
"""


def test_a_movingai_problem_is_the_clis(cli, tmp_path):
    (tmp_path / "x.map").write_text(MAP)
    (tmp_path / "x.scen").write_text(SCEN)
    w = hexa.world.import_movingai(tmp_path / "x.map", tmp_path / "x.scen", row=0, cell=0.25)
    p = cli("world", "--import", tmp_path / "x.map", "--scen", tmp_path / "x.scen",
            "--row", "0", "--cell", "0.25")
    assert p.returncode == 0, p.stderr
    assert _body(w.toml) == _body(p.stdout)
    assert w.optimal_m == pytest.approx(9.24264069 * 0.25, rel=1e-12)
    with pytest.raises(hexa.WorldError) as e:
        hexa.world.import_movingai(tmp_path / "x.map", tmp_path / "x.scen", row=5)
    assert "row" in str(e.value) or "problems" in str(e.value)
