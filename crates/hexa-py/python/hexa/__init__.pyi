# Type stubs of the package `hexa` (its runtime is __init__.py over the extension `_hexa`).
from os import PathLike
from typing import Any, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import world as world
from ._study import Study as Study

__version__: str

class Error(Exception):
    """An error of hexa: `diagnostic` (the rendered messages), `code`, `file`, `line`,
    `column` (1-based; None where there is no place), `diagnostics` (JSON records)."""

    code: str
    file: str
    line: Optional[int]
    column: Optional[int]
    diagnostic: str
    diagnostics: List[Dict[str, Any]]

class ParseError(Error): ...
class ModelError(Error): ...
class ConfigError(Error): ...
class RunError(Error): ...
class WorldError(Error): ...
class StudyError(Error): ...
class ReadError(Error): ...
class InternalError(Error): ...

def loads(text: str, name: str = ..., plant: Any = ...) -> Automaton: ...
def load(path: Union[str, PathLike[str]], plant: Any = ...) -> Automaton: ...

class Finding:
    record: Dict[str, Any]
    code: str
    severity: str
    standing: Optional[str]
    message: str
    file: str
    line: Optional[int]
    column: Optional[int]
    witness: Optional[Any]
    certificate: Optional[Any]
    @property
    def span(self) -> Dict[str, Optional[int]]: ...

class Search(Finding):
    subject: Any

class Check:
    findings: List[Finding]
    searches: List[Search]
    def __iter__(self) -> Iterator[Finding]: ...
    def __len__(self) -> int: ...

class Svg:
    text: str
    def _repr_svg_(self) -> str: ...
    def save(self, path: str) -> None: ...

class Html:
    text: str
    def _repr_html_(self) -> str: ...
    def save(self, path: str) -> None: ...

class Trace:
    names: List[str]
    behaviour_names: List[str]
    columns: Dict[str, np.ndarray]
    def __getitem__(self, name: str) -> np.ndarray: ...
    def __contains__(self, name: str) -> bool: ...
    def __len__(self) -> int: ...
    def keys(self) -> List[str]: ...
    def behaviours(self) -> List[str]: ...
    def to_pandas(self) -> Any: ...
    def to_polars(self) -> Any: ...

class Run:
    summary: Dict[str, Any]
    @property
    def trace(self) -> Trace: ...
    @property
    def events(self) -> List[Dict[str, Any]]: ...
    @property
    def end(self) -> str: ...
    def plot(self) -> Svg: ...
    def series(self) -> Svg: ...
    def replay(self) -> Html: ...
    def _repr_svg_(self) -> Optional[str]: ...
    def _repr_html_(self) -> Optional[str]: ...

class Automaton:
    text: str
    file: str
    plant: Any
    @property
    def name(self) -> str: ...
    @property
    def behaviours(self) -> List[str]: ...
    @property
    def params(self) -> Dict[str, Any]: ...
    @property
    def warnings(self) -> List[Dict[str, Any]]: ...
    def check(
        self,
        budget: Optional[int] = ...,
        time_budget: Optional[float] = ...,
        dt: Optional[float] = ...,
        set: Optional[Mapping[str, Any]] = ...,
    ) -> Check: ...
    def run(
        self,
        scenario: Any = ...,
        set: Optional[Mapping[str, Any]] = ...,
        dt: Optional[float] = ...,
        until: Optional[float] = ...,
        noise_seed: Optional[int] = ...,
        on_chatter: Optional[str] = ...,
        events: bool = ...,
        trace: bool = ...,
        plots: bool = ...,
        replay: bool = ...,
        record: Optional[Sequence[str]] = ...,
        **options: Any,
    ) -> Run: ...

def study(
    spec: Any,
    shard: Optional[Tuple[int, int]] = ...,
    backend: Optional[str] = ...,
    frame: Optional[str] = ...,
    chunk: Optional[int] = ...,
) -> Any: ...
