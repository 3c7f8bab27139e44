"""hexa from Python: load, check, run and study hybrid automata that steer a six-legged robot.

    import hexa
    nav = hexa.load("automata/navigation.ha")
    findings = nav.check(time_budget=2.0).findings
    run = nav.run()                      # the paper's simulation I, as `hexa run` runs it
    run.summary["end"]                   # the report of `hexa run --format json`
    df = run.trace.to_pandas()           # one NumPy array per column underneath

Everything numeric is the CLI's, bit for bit: the same configuration, executor and plant run
in the extension module (`hexa._hexa`, Rust), with the GIL released; Ctrl-C raises
`KeyboardInterrupt` within a step.
"""

from __future__ import annotations

import json as _json
import os as _os
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

from . import _hexa
from ._hexa import (
    ConfigError,
    Error,
    InternalError,
    ModelError,
    ParseError,
    ReadError,
    RunError,
    StudyError,
    WorldError,
)

__version__ = _hexa.__version__

__all__ = [
    "load",
    "loads",
    "Automaton",
    "Check",
    "Finding",
    "Search",
    "Run",
    "Trace",
    "Svg",
    "Html",
    "study",
    "Study",
    "world",
    "Error",
    "ParseError",
    "ModelError",
    "ConfigError",
    "RunError",
    "WorldError",
    "StudyError",
    "ReadError",
    "InternalError",
]


def _override_text(name: str, value: Any) -> str:
    """A parameter override as `--set NAME=VALUE` writes it (a float by its round-trip repr)."""
    if isinstance(value, bool):
        text = "true" if value else "false"
    elif isinstance(value, (int, float)):
        text = repr(float(value))
    elif isinstance(value, (tuple, list)) and len(value) == 2:
        text = "[{}, {}]".format(repr(float(value[0])), repr(float(value[1])))
    elif isinstance(value, str):
        text = value
    else:
        raise ConfigError(
            "set {}: a parameter takes a number, a pair [x, y] or a bool, not {!r}".format(name, value)
        )
    return "{}={}".format(name, text)


def _overrides(set: Optional[Mapping[str, Any]]) -> List[str]:
    return [_override_text(k, v) for k, v in (set or {}).items()]


def loads(text: str, name: str = "<string>", plant: Any = None) -> "Automaton":
    """Parses and checks `text` as a robot automaton (the hexapod's ports), or, with `plant`, an
    automaton of that Python plant's ports (see `Automaton.run`). `name` names it in messages.

    Raises `ParseError` (syntax) or `ModelError` (names, types, ports): a `hexa.Error` with
    `diagnostic` (the rendered messages), `code`, `file`, `line`, `column` and `diagnostics`.
    """
    if plant is not None:
        return Automaton(None, text, name, plant)
    return Automaton(_hexa.loads(text, name), text, name, None)


def load(path: Union[str, "_os.PathLike[str]"], plant: Any = None) -> "Automaton":
    """Reads and loads a `.ha` file (see `loads`); the file names it in messages. It is read as
    `hexa` reads it: a file that cannot be opened raises `OSError`; a directory, one longer than
    a `.ha` file may be (64 MiB) or one that is not UTF-8 raises `ReadError`."""
    path = _os.fspath(path)
    return loads(_hexa.read_input(path, "ha"), name=path, plant=plant)


class Finding:
    """A finding of `hexa check`: its code, severity, standing, message and place, and its
    witness and certificate as dicts; `record` is the whole JSON record."""

    def __init__(self, record: Dict[str, Any]):
        self.record = record
        self.code: str = record.get("code")
        self.severity: str = record.get("severity")
        self.standing: Optional[str] = record.get("standing")
        self.message: str = record.get("message")
        self.file: str = record.get("file")
        self.line: Optional[int] = record.get("line")
        self.column: Optional[int] = record.get("column")
        self.witness: Optional[Any] = record.get("witness")
        self.certificate: Optional[Any] = record.get("certificate")

    @property
    def span(self) -> Dict[str, Optional[int]]:
        """Where it is: line, column, end_line, end_column (1-based, the end exclusive)."""
        return {k: self.record.get(k) for k in ("line", "column", "end_line", "end_column")}

    def __repr__(self) -> str:
        return "<hexa.Finding {} {} at {}:{}:{}: {}>".format(
            self.severity, self.code, self.file, self.line, self.column, self.message
        )


class Search(Finding):
    """A search the check left open (undecided within its budget, or resting on the sampled
    ranges): its code, standing, subject and place."""

    def __init__(self, record: Dict[str, Any]):
        super().__init__(record)
        self.subject = record.get("subject")

    def __repr__(self) -> str:
        return "<hexa.Search {} {} at {}:{}:{}>".format(
            self.code, self.standing, self.file, self.line, self.column
        )


class Check:
    """What `Automaton.check` found: `findings` (the front end's and the analysis') and the
    `searches` it left open."""

    def __init__(self, findings: List[Finding], searches: List[Search]):
        self.findings = findings
        self.searches = searches

    def __iter__(self):
        return iter(self.findings)

    def __len__(self) -> int:
        return len(self.findings)

    def __repr__(self) -> str:
        return "<hexa.Check: {} findings, {} open searches>".format(
            len(self.findings), len(self.searches)
        )


class Svg:
    """An SVG drawing that Jupyter shows inline."""

    def __init__(self, text: str):
        self.text = text

    def _repr_svg_(self) -> str:
        return self.text

    def save(self, path: str) -> None:
        with open(path, "w", encoding="utf-8") as f:
            f.write(self.text)


class Html:
    """A self-contained HTML page (the replay) that Jupyter shows inline in an iframe."""

    def __init__(self, text: str):
        self.text = text

    def _repr_html_(self) -> str:
        import html

        return (
            '<iframe srcdoc="{}" style="width:100%;height:640px;border:0" '
            'sandbox="allow-scripts"></iframe>'.format(html.escape(self.text, quote=True))
        )

    def save(self, path: str) -> None:
        with open(path, "w", encoding="utf-8") as f:
            f.write(self.text)


class Trace:
    """A run's trace by column: `t_s`, `behaviour` (integer codes, names in
    `behaviour_names`), the plant's columns (`cog_x_m`, …), the variables and the names the run
    recorded (`record=`: a vec2 `p` as `p.x`, `p.y`, a guard as 0 or 1), each a NumPy array
    (read-only: a view of the memory the run filled, kept while any view of it lives)."""

    def __init__(self, raw: Any):
        import numpy as np

        names = raw.column_names
        self.names: List[str] = list(names)
        self.behaviour_names: List[str] = list(raw.behaviour_names)
        self.columns: Dict[str, Any] = {
            name: np.asarray(column) for name, column in zip(names, raw.buffers())
        }

    def __getitem__(self, name: str):
        return self.columns[name]

    def __contains__(self, name: str) -> bool:
        return name in self.columns

    def __len__(self) -> int:
        return len(self.columns["t_s"])

    def keys(self) -> List[str]:
        return list(self.names)

    def behaviours(self) -> List[str]:
        """The behaviour of each row by name (a Python list: for NumPy, use the codes)."""
        names = self.behaviour_names
        return [names[c] for c in self.columns["behaviour"].tolist()]

    def to_pandas(self):
        """A pandas DataFrame, `behaviour` a categorical of the behaviours' names."""
        import pandas as pd

        data = dict(self.columns)
        data["behaviour"] = pd.Categorical.from_codes(
            self.columns["behaviour"].astype("int64"), categories=self.behaviour_names
        )
        return pd.DataFrame(data, columns=self.names)

    def to_polars(self):
        """A polars DataFrame, `behaviour` a categorical of the behaviours' names."""
        import polars as pl

        names = pl.Series("names", self.behaviour_names, dtype=pl.Utf8)
        behaviour = names.gather(self.columns["behaviour"].astype("int64")).cast(pl.Categorical)
        cols = [
            behaviour.alias("behaviour") if n == "behaviour" else pl.Series(n, self.columns[n])
            for n in self.names
        ]
        return pl.DataFrame(cols)

    def __repr__(self) -> str:
        return "<hexa.Trace: {} rows × {} columns>".format(len(self), len(self.names))


class Run:
    """A run: `summary` (the report of `hexa run --format json`, a dict), `trace`, `events`
    (the lines of `--events`, dicts); `plot()`, `series()` and `replay()` for Jupyter."""

    def __init__(self, raw: Any):
        self._raw = raw
        self.summary: Dict[str, Any] = _json.loads(raw.summary_json)
        self._trace: Optional[Trace] = None
        undefined = getattr(raw, "undefined", None)
        if undefined is not None:
            import warnings

            warnings.warn(undefined, RuntimeWarning, stacklevel=3)

    @property
    def trace(self) -> Trace:
        if self._trace is None:
            self._trace = Trace(self._raw)
        return self._trace

    @property
    def events(self) -> List[Dict[str, Any]]:
        return [_json.loads(line) for line in self._raw.events_json]

    @property
    def end(self) -> str:
        """How the run ended (`time-limit`, `at-rest`, an error's or a detector's kind)."""
        return self.summary["end"]["kind"]

    def plot(self) -> Svg:
        """As `hexa run --plot` draws it: a robot run's paths (reference point and CoG by
        behaviour); a closed automaton's phase portrait of its first two real variables (or
        vector components), the transitions marked."""
        svg = self._raw.paths_svg
        if svg is None:
            raise RunError(
                "this run has no drawing: a run with plots=True has one (a closed automaton's "
                "needs two real variables or vector components)"
            )
        return Svg(svg)

    def series(self) -> Svg:
        """As `hexa run --plot-series` draws them, against time: a robot run's v, ω, the
        reference point's speed and the distance to the goal; a closed automaton's variables;
        then the names recorded (`record=`)."""
        svg = self._raw.series_svg
        if svg is None:
            raise RunError("this run has no series: a run with plots=True has them")
        return Svg(svg)

    def replay(self) -> Html:
        """The replay page (`hexa run --html`): a run made with `replay=True`."""
        page = self._raw.replay_html
        if page is None:
            raise RunError("this run has no replay page: run it with replay=True")
        return Html(page)

    def _repr_svg_(self) -> Optional[str]:
        return self._raw.paths_svg

    def _repr_html_(self) -> Optional[str]:
        page = self._raw.replay_html
        return Html(page)._repr_html_() if page is not None else None

    def __repr__(self) -> str:
        end = self.summary.get("end", {})
        return "<hexa.Run: {} at t = {} s, {} steps>".format(
            end.get("kind"), end.get("t_s"), self.summary.get("steps")
        )


def _record_names(record: Any) -> List[str]:
    """The names of `record=`: a list, or one text of names separated by commas (as `--record`)."""
    if record is None:
        return []
    if isinstance(record, str):
        return record.split(",")
    return [str(n) for n in record]


def _scenario(scenario: Any) -> Optional[Tuple[str, str]]:
    """A scenario as `(name, TOML text)`: a path (read within a scenario's limit), a
    `hexa.world.World`, or TOML text."""
    if scenario is None:
        return None
    toml = getattr(scenario, "toml", None)
    if toml is not None:
        return (getattr(scenario, "name", "<world>"), toml)
    if isinstance(scenario, tuple):
        return (str(scenario[0]), str(scenario[1]))
    text = _os.fspath(scenario)
    if "\n" not in text and _os.path.exists(text):
        return (text, _hexa.read_input(text, "scenario"))
    if "\n" in text or "=" in text:
        return ("<scenario>", text)
    raise ConfigError("scenario: `{}` is no file (give a path, TOML text or a hexa.world.World)".format(text))


class Automaton:
    """A loaded automaton (see `load`): its `name`, `behaviours`, `params`, `warnings`;
    `check()` and `run()`."""

    def __init__(self, raw: Any, text: str, file: str, plant: Any):
        self._raw = raw
        self.text = text
        self.file = file
        self.plant = plant
        if plant is not None:
            self._check_plant_load()

    def _check_plant_load(self) -> None:
        ports = getattr(self.plant, "ports", None)
        if ports is None:
            raise RunError("a plant has `ports`: a list of port declarations (dicts)")

    @property
    def name(self) -> str:
        if self._raw is None:
            return self.file
        return self._raw.name

    @property
    def behaviours(self) -> List[str]:
        return self._raw.behaviours

    @property
    def params(self) -> Dict[str, Any]:
        return self._raw.params

    @property
    def warnings(self) -> List[Dict[str, Any]]:
        return self._raw.warnings

    def check(
        self,
        budget: Optional[int] = None,
        time_budget: Optional[float] = None,
        dt: Optional[float] = None,
        set: Optional[Mapping[str, Any]] = None,
    ) -> Check:
        """Checks the automaton as `hexa check` does: `budget` boxes per proof, or rounds of
        growing budgets within `time_budget` seconds; `dt` the step the run would take."""
        if self._raw is None:
            raise RunError("the check runs on robot automata (loaded without a plant)")
        findings, searches = self._raw.check(budget, time_budget, dt, _overrides(set))
        return Check([Finding(f) for f in findings], [Search(s) for s in searches])

    def run(
        self,
        scenario: Any = None,
        set: Optional[Mapping[str, Any]] = None,
        dt: Optional[float] = None,
        until: Optional[float] = None,
        noise_seed: Optional[int] = None,
        on_chatter: Optional[str] = None,
        events: bool = True,
        trace: bool = True,
        plots: bool = True,
        replay: bool = False,
        record: Optional[Sequence[str]] = None,
        **options: Any,
    ) -> Run:
        """Runs the automaton as `hexa run` does: in `scenario` (a path, TOML text or a
        `hexa.world.World`; none: a robot automaton runs in the paper's simulation I), with
        the parameter overrides `set`, the step `dt` and the time limit `until` (s), the noise
        seed, and the executor's options by their study-file keys (`on_chatter`, `max_jumps`,
        `event_tol`, `chatter_count`, `chatter_window`, `on_zeno`, `on_stall`, …). `events`
        keeps the events, `trace` the rows, `plots` the drawings, `replay` the replay page.
        `record` (a list, or one text of names separated by commas) names inputs (by name or port: `sensor.goal_distance`), outputs, lets and
        named guards to add to the trace, the series plot and the replay page, as `hexa run
        --record` does (a vec2 `p` as the columns `p.x` and `p.y`, a guard as 0 or 1); a name
        that is none of them raises `ConfigError` with the closest one, and a recorded column
        with no finite value at some row warns (`RuntimeWarning`).

        An automaton loaded with a Python `plant` runs against it from `plant.initial()`
        (`dt` and `until` default to 0.01 s and 60 s)."""
        if on_chatter is not None:
            options["on_chatter"] = on_chatter
        if self.plant is not None:
            if scenario is not None or set or options or record:
                raise ConfigError("a run against a Python plant takes only dt and until")
            return Run(
                _hexa.run_python_plant(
                    self.text,
                    self.file,
                    self.plant,
                    0.01 if dt is None else float(dt),
                    60.0 if until is None else float(until),
                )
            )
        return Run(
            _hexa.run(
                self._raw,
                _scenario(scenario),
                _overrides(set),
                dt,
                until,
                noise_seed,
                list(options.items()),
                events,
                trace,
                plots,
                replay,
                _record_names(record),
            )
        )

    def __repr__(self) -> str:
        if self._raw is None:
            return "<hexa.Automaton {!r} for {}>".format(self.file, getattr(self.plant, "name", "a Python plant"))
        return repr(self._raw)


from . import world  # noqa: E402
from ._study import Study, study  # noqa: E402
