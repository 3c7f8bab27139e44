"""Ctrl-C: SIGINT to a Python process in a long run (the GIL released, Rust stepping) raises
KeyboardInterrupt there, within a step; and in a check."""

import os
import signal
import subprocess
import sys
import textwrap

import pytest

RUN = textwrap.dedent(
    """
    import sys, hexa
    a = hexa.load(sys.argv[1])
    print("running", flush=True)
    try:
        a.run(until=1e9, trace=False, events=False, plots=False)
    except KeyboardInterrupt:
        print("interrupted", flush=True)
        sys.exit(42)
    print("ended", flush=True)
    """
)


@pytest.mark.skipif(os.name != "posix", reason="SIGINT to a subprocess: POSIX")
def test_sigint_raises_keyboard_interrupt_in_a_run(root):
    p = subprocess.Popen(
        [sys.executable, "-c", RUN, str(root / "automata" / "thermostat.ha")],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    try:
        assert p.stdout.readline().strip() == "running"
        # The run has 10^11 steps: it is in them when the signal comes.
        import time

        time.sleep(0.5)
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=60)
    finally:
        p.kill()
    assert p.returncode == 42, (out, err)
    assert "interrupted" in out
