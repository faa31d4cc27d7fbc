"""One registry of seeded scenario families: the paper's random squares and the neck families.

Every family is `make(seed, n) -> Scenario`: the same seed gives the same scene, `n` is the
number of obstacles where the family has one (the paper's N) and is ignored where the family
fixes its own (slits, rooms, pinches, mazes). Benchmarks, tests and examples draw from here.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from . import necks
from .random import random_scenario
from .scenario import Scenario


@dataclass(frozen=True)
class Family:
    """A named family: what it is in a line, and `make(seed, n)`; `n` None takes `default_n`."""

    name: str
    description: str
    make: Callable[[int, int], Scenario]
    default_n: int = 0  # 0: the family sets its own obstacle count

    def scene(self, seed: int, n: int | None = None) -> Scenario:
        return self.make(int(seed), int(n if n is not None else self.default_n))


def _neck(build: Callable[[int], Scenario]) -> Callable[[int, int], Scenario]:
    return lambda seed, n: build(seed)


FAMILIES: dict[str, Family] = {f.name: f for f in (
    Family("paper", "the paper's setting: N squares of side 10-30 in 750 x 750, start and goal in opposite corners",
           lambda seed, n: random_scenario(n, seed), 200),
    Family("dense", "N larger squares (side 20-40): narrower gaps, more traps",
           lambda seed, n: random_scenario(n, seed, side=(20, 40), name=f"dense_n{n}_s{seed}"),
           200),
    Family("rotated", "N rectangles (aspect 1-3) at random angles",
           lambda seed, n: random_scenario(n, seed, rotated=True, name=f"rotated_n{n}_s{seed}"), 100),
    Family("slit", "a wall across the scene with one slit, one ulp to a few units wide, straight or Z", _neck(necks.slit_scene)),
    Family("rooms", "thin-walled rooms with doors 1-5 wide or narrower, some clutter", _neck(necks.rooms_scene)),
    Family("pinch", "a wall of pieces meeting at one point (corners, nested, an apex), touching or ulps short",
           _neck(necks.pinch_scene)),
    Family("maze", "a perfect maze of thin walls, some ending a neck short of the next", _neck(necks.maze_scene)),
)}
NECK_FAMILIES = ("slit", "rooms", "pinch", "maze")


def family_scene(family: str, seed: int, n: int | None = None) -> Scenario:
    """One seeded scene of a registered family; an unknown name is a ValueError naming the known ones."""
    found = FAMILIES.get(family)
    if found is None:
        raise ValueError(f"family: unknown {family!r} (known: {', '.join(FAMILIES)})")
    return found.scene(seed, n)
