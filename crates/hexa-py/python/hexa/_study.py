"""`hexa.study`: a study file, or a dict of the same shape, run as `hexa study` runs it, the
rows as dicts (the results file's JSON lines) or a DataFrame; in this process (the runs in
parallel, in Rust), or on Ray (`backend="ray"`, `hexa.ray`)."""

from __future__ import annotations

import json
import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from . import _hexa


class Study:
    """A study's rows: `rows` (dicts, in run order, as the results file's lines), `lines` (the
    JSON lines themselves), `name`, `runs` (the study's number of runs), `summary()` (the
    table `hexa study` prints)."""

    def __init__(self, name: str, runs: int, lines: List[str]):
        self.name = name
        self.runs = runs
        self.lines = lines
        self.rows: List[Dict[str, Any]] = [json.loads(line) for line in lines]

    def summary(self, worst: int = 9) -> str:
        """The summary table, as `hexa study` prints it."""
        return _hexa.summary(self.lines, worst)

    def plot(self):
        """The comparison plot `hexa study --plots` draws (comparison.svg): the success rate and
        the path ratio of each automaton on each kind of world."""
        from . import Svg

        return Svg(_hexa.comparison_svg(self.lines, "{}: success rate and path ratio".format(self.name)))

    def _repr_svg_(self) -> str:
        return self.plot().text

    def to_pandas(self):
        import pandas as pd

        return pd.DataFrame(self.rows)

    def to_polars(self):
        import polars as pl

        return pl.DataFrame(self.rows)

    def __len__(self) -> int:
        return len(self.rows)

    def __iter__(self):
        return iter(self.rows)

    def __repr__(self) -> str:
        return "<hexa.Study {}: {} of {} runs>".format(self.name, len(self.rows), self.runs)


def _spec(spec: Any) -> Tuple[Optional[str], Optional[str], str, str]:
    """`(toml, json, file, base)` of a study file's path, its TOML text, or a dict; a dict's
    paths are relative to the working directory (or its `base`)."""
    if isinstance(spec, Mapping):
        spec = dict(spec)
        base = os.fspath(spec.pop("base", "."))
        return (None, json.dumps(spec), "<study>", base)
    path = os.fspath(spec)
    if "\n" not in path and os.path.exists(path):
        text = _hexa.read_input(path, "study")
        return (text, None, path, os.path.dirname(path) or ".")
    if "\n" in path or "=" in path:
        return (path, None, "<study>", ".")
    from . import StudyError

    raise StudyError("study: `{}` is no file (give a path, TOML text or a dict)".format(path))


def run_lines(
    spec: Any, shard: Optional[Tuple[int, int]] = None, runs: Optional[Sequence[int]] = None
) -> Tuple[str, int, List[str]]:
    """The study's name, its number of runs and the rows (JSON lines) of `shard` or `runs`."""
    toml, js, file, base = _spec(spec)
    return _hexa.study(
        toml, js, file, base, None if shard is None else tuple(shard), None if runs is None else list(runs)
    )


def study(
    spec: Any,
    shard: Optional[Tuple[int, int]] = None,
    backend: Optional[str] = None,
    frame: Optional[str] = None,
    chunk: Optional[int] = None,
):
    """Runs a study as `hexa study` does: `spec` is a study file's path, its text, or a dict of
    the same shape (README, "Studies"). `shard=(k, n)` runs only the runs whose number is k
    modulo n. `backend="ray"` sends the runs, in chunks of `chunk`, as Ray tasks to the cluster
    `ray.init` connected to. Returns a `Study`; `frame="pandas"` or `"polars"` returns its rows
    as that DataFrame instead."""
    if backend is None or backend == "local":
        result = Study(*run_lines(spec, shard=shard))
    elif backend == "ray":
        from . import ray as _ray

        result = _ray.study(spec, shard=shard, chunk=chunk)
    else:
        from . import StudyError

        raise StudyError("backend must be None, \"local\" or \"ray\", not {!r}".format(backend))
    if frame == "pandas":
        return result.to_pandas()
    if frame == "polars":
        return result.to_polars()
    return result
