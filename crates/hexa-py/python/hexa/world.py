"""Worlds: generated (`generate`: rooms, clutter, maze) and imported from the Moving AI
benchmarks (`import_movingai`), each a `World` that `Automaton.run(scenario=...)` takes and
that saves as the scenario file `hexa world` writes."""

from __future__ import annotations

import os
from typing import Optional, Union

from . import _hexa


class World:
    """A world as a scenario: its `name`, its TOML text (`toml`) and its optimal length (m:
    the grid's A* length for a generated world, the published one for an imported problem)."""

    def __init__(self, name: str, toml: str, optimal_m: float):
        self.name = name
        self.toml = toml
        self.optimal_m = optimal_m

    def save(self, path: Union[str, "os.PathLike[str]"]) -> None:
        """Writes the scenario file."""
        with open(path, "w", encoding="utf-8") as f:
            f.write(self.toml)

    def __repr__(self) -> str:
        return "<hexa.world.World {} (optimal {:.3f} m)>".format(self.name, self.optimal_m)


def generate(kind: str, seed: int = 0, size: Optional[float] = None) -> World:
    """A generated world, as `hexa world --kind KIND --seed SEED --size SIZE` makes it: `kind`
    is rooms, clutter or maze; `size` the side of the square, m (default: the kind's)."""
    return World(*_hexa.generate(kind, seed, size))


def import_movingai(
    map: Union[str, "os.PathLike[str]"],
    scen: Union[str, "os.PathLike[str]"],
    row: int = 0,
    cell: float = 0.25,
    spacing: Optional[float] = None,
) -> World:
    """Problem `row` (0-based) of a Moving AI `.scen` file on its `.map`, with cells of `cell`
    m and walls as points `spacing` m apart (default: a fifth of a cell, at most 0.05 m), as
    `hexa world --import` makes it."""
    return World(*_hexa.import_movingai(os.fspath(map), os.fspath(scen), row, cell, spacing))
