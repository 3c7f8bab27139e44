"""A study on Ray: the runs, in chunks, as Ray tasks on the cluster `ray.init` connected to
(each task runs its chunk in the worker's process, in parallel there, and returns the rows as
the results file's JSON lines), gathered in run order. The rows are the in-process study's,
bit for bit but `wall_s`."""

from __future__ import annotations

import os
from typing import Any, List, Optional, Tuple

from ._study import Study, _spec


def study(spec: Any, shard: Optional[Tuple[int, int]] = None, chunk: Optional[int] = None) -> Study:
    """Runs the study's runs (those of `shard`) as Ray tasks of `chunk` runs each (default: a
    chunk per CPU of the cluster, four times over). Calls `ray.init()` when Ray is not
    initialised."""
    import ray

    if not ray.is_initialized():
        ray.init()
    from . import _hexa

    toml, js, file, base = _spec(spec)
    # The spec travels as its text (a dict as JSON), its files as the driver names them,
    # relative to the driver's working directory (a worker runs its chunk there).
    sent = {"toml": toml, "json": js, "file": file, "base": base, "cwd": os.getcwd()}
    name, total, runs = _hexa.plan_runs(toml, js, file, base, None if shard is None else tuple(shard))
    if chunk is None:
        cpus = int(ray.cluster_resources().get("CPU", 1)) or 1
        chunk = max(1, -(-len(runs) // (4 * cpus)))
    task = ray.remote(_remote)
    pending = [task.remote(sent, runs[i : i + chunk]) for i in range(0, len(runs), chunk)]
    lines: List[str] = []
    for part in ray.get(pending):
        lines.extend(part)
    return Study(name, total, lines)


def _remote(sent: dict, runs: List[int]) -> List[str]:
    from . import _hexa

    os.chdir(sent["cwd"])
    return _hexa.study(sent["toml"], sent["json"], sent["file"], sent["base"], None, runs)[2]
