"""hexa.load / hexa.loads and the errors they raise: kinds, the rendered diagnostic, and the
first error's code, file, line and column."""

import pytest

import hexa


def test_load_reads_a_file_and_names_it(root):
    nav = hexa.load(root / "automata" / "navigation.ha")
    assert nav.name == "navigation"
    assert nav.file.endswith("automata/navigation.ha")
    assert "Goal" in nav.behaviours or len(nav.behaviours) >= 2
    assert isinstance(nav.params, dict) and nav.params
    assert all(isinstance(v, (float, bool, list)) for v in nav.params.values())


def test_a_syntax_error_is_a_parse_error_at_its_line_and_column():
    text = "automaton broken\n\nbehaviour A {\n  flow x' = \n}\n"
    with pytest.raises(hexa.ParseError) as e:
        hexa.loads(text, name="broken.ha")
    err = e.value
    assert isinstance(err, hexa.Error)
    assert err.code == "syntax"
    assert err.file == "broken.ha"
    assert err.line is not None and err.line >= 3
    assert err.column is not None and err.column >= 1
    assert "broken.ha:" in err.diagnostic
    assert any(d["code"] == "syntax" for d in err.diagnostics)
    assert str(err).startswith("broken.ha:{}:{}".format(err.line, err.column))


def test_an_unknown_name_is_a_model_error(root):
    text = (root / "automata" / "thermostat.ha").read_text()
    bad = text.replace("automaton", "automaton", 1) + "\nparam p = undefined_name_q + 1\n"
    with pytest.raises(hexa.ModelError) as e:
        hexa.loads(bad, name="t.ha")
    assert e.value.code != "syntax"
    assert e.value.line is not None
    assert "undefined_name_q" in e.value.diagnostic


def test_a_missing_file_is_an_os_error(tmp_path):
    with pytest.raises(FileNotFoundError):
        hexa.load(tmp_path / "nope.ha")


def test_an_override_of_no_parameter_is_a_config_error(root):
    nav = hexa.load(root / "automata" / "navigation.ha")
    with pytest.raises(hexa.ConfigError):
        nav.run(set={"no_such_param": 1.0}, until=0.1)
