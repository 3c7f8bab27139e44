"""The package reads files as `hexa` does (`hexa::input`): each kind within its limit, the
error naming the file and the limit; a file that cannot be opened is Python's `OSError`."""

import pytest

import hexa

MIB = 1 << 20


def _long_file(path, size):
    """A sparse file of `size` bytes (reading it stops one byte past the limit)."""
    with open(path, "wb") as f:
        f.truncate(size)
    return path


def test_a_ha_file_over_its_limit_is_refused_naming_the_file_and_the_limit(tmp_path):
    path = _long_file(tmp_path / "huge.ha", 64 * MIB + 1)
    with pytest.raises(hexa.ReadError) as e:
        hexa.load(path)
    err = e.value
    assert isinstance(err, hexa.Error)
    assert err.file == str(path)
    assert err.code == "read"
    message = str(err)
    assert str(path) in message
    assert "64 MiB" in message and "a `.ha` file" in message


def test_a_study_file_over_its_limit_and_one_whose_automaton_is_are_refused(tmp_path):
    path = _long_file(tmp_path / "huge.toml", 16 * MIB + 1)
    with pytest.raises(hexa.ReadError) as e:
        hexa.study(path)
    assert str(path) in str(e.value) and "16 MiB" in str(e.value)
    # The study's own files are read by the same reader (`hexa::input::Disk`).
    huge = _long_file(tmp_path / "big.ha", 64 * MIB + 1)
    with pytest.raises(hexa.StudyError) as e:
        hexa.study({"automata": [{"file": str(huge)}], "worlds": [{"generate": "maze"}]})
    assert str(huge) in str(e.value) and "64 MiB" in str(e.value)


def test_a_scenario_that_is_not_utf8_is_refused_at_its_byte(tmp_path, root):
    path = tmp_path / "bad.toml"
    path.write_bytes(b'name = "x"\n\xff\n')
    nav = hexa.load(root / "automata" / "navigation.ha")
    with pytest.raises(hexa.ReadError) as e:
        nav.run(scenario=path)
    assert "not UTF-8" in str(e.value) and "line 2" in str(e.value)


def test_a_glob_of_a_study_that_names_no_file_says_so(tmp_path, root):
    spec = {
        "automata": [{"file": str(root / "automata" / "navigation.ha")}],
        "worlds": [{"files": str(tmp_path / "none" / "*.toml")}],
    }
    with pytest.raises(hexa.StudyError) as e:
        hexa.study(spec)
    assert "names no file" in str(e.value)
