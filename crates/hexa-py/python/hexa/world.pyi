# Type stubs of hexa.world.
from os import PathLike
from typing import Optional, Union

class World:
    name: str
    toml: str
    optimal_m: float
    def __init__(self, name: str, toml: str, optimal_m: float) -> None: ...
    def save(self, path: Union[str, PathLike[str]]) -> None: ...

def generate(kind: str, seed: int = ..., size: Optional[float] = ...) -> World: ...
def import_movingai(
    map: Union[str, PathLike[str]],
    scen: Union[str, PathLike[str]],
    row: int = ...,
    cell: float = ...,
    spacing: Optional[float] = ...,
) -> World: ...
