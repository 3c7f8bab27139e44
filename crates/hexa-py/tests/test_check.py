"""Automaton.check: findings as objects, the same records as `hexa check --format json`."""

import json

import hexa


def _cli_records(cli, path, *args):
    p = cli("check", path, "--format", "json", *args)
    return [json.loads(line) for line in p.stdout.splitlines() if line.strip()]


def test_findings_are_the_clis_records(cli, root):
    path = "examples/findings/hard_switch.ha"
    a = hexa.load(root / path)
    check = a.check(budget=2000)
    cli_findings = [r for r in _cli_records(cli, path, "--budget", "2000") if r["kind"] == "finding"]
    ours = [f.record for f in check.findings]
    for r in ours + cli_findings:
        r["file"] = r["file"].split("/")[-1]
    assert ours == cli_findings
    assert any(f.code == "chattering" for f in check.findings), check.findings
    chat = next(f for f in check.findings if f.code == "chattering")
    assert chat.severity in ("warning", "error")
    assert chat.standing is not None
    assert chat.span["line"] == chat.line and chat.line >= 1
    assert chat.witness is None or isinstance(chat.witness, (dict, list))


def test_a_clean_automaton_has_no_error_findings(root):
    a = hexa.load(root / "automata" / "thermostat.ha")
    check = a.check(time_budget=2.0)
    assert all(f.severity != "error" for f in check.findings)
    assert all(isinstance(s, hexa.Search) for s in check.searches)


def test_a_bad_time_budget_is_a_config_error(root):
    a = hexa.load(root / "automata" / "thermostat.ha")
    try:
        a.check(time_budget=-1)
    except hexa.ConfigError as e:
        assert "time_budget" in str(e)
    else:
        raise AssertionError("no error")
