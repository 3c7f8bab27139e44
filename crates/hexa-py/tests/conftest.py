"""Fixtures of the package's tests: the repository's root, and the `hexa` binary the CLI's
side of each comparison runs (HEXA_BIN, else the workspace's build, built when absent)."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


def _binary() -> pathlib.Path:
    given = os.environ.get("HEXA_BIN")
    if given:
        return pathlib.Path(given)
    built = [ROOT / "target" / p / "hexa" for p in ("release", "debug")]
    found = [b for b in built if b.exists()]
    if found:
        # The newest build: the one of this checkout's sources.
        return max(found, key=lambda b: b.stat().st_mtime)
    subprocess.run(["cargo", "build", "--quiet", "-p", "hexa-cli"], cwd=ROOT, check=True)
    return ROOT / "target" / "debug" / "hexa"


@pytest.fixture(scope="session")
def root() -> pathlib.Path:
    return ROOT


@pytest.fixture(scope="session")
def hexa_bin() -> pathlib.Path:
    return _binary()


@pytest.fixture
def cli(hexa_bin):
    """Runs the CLI from the repository's root: `cli("run", ...)` → CompletedProcess."""

    def run(*args, check=True, cwd=ROOT, env=None):
        p = subprocess.run(
            [str(hexa_bin), *map(str, args)], cwd=cwd, capture_output=True, text=True, env=env
        )
        if check and p.returncode not in (0, 1):
            raise AssertionError("hexa {} exited {}:\n{}".format(args, p.returncode, p.stderr))
        return p

    return run
