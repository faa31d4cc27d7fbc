"""Exact free-space geometry known in advance, for obstacle sets that bring their own.

A grid map knows its obstacles' union and its free region cell by cell (maps/region.py), while
merging tens of thousands of cell polygons with GEOS takes minutes. The map loader registers a
factory for them here, keyed by the obstacle tuple itself (identity, not equality); the free
space asks here first. A scenario without a registered hint (e.g. one read from JSON) is merged
as always, to the same point sets.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable
from typing import Any

_LIMIT = 8  # maps kept (their geometry is computed on first use)
_hints: OrderedDict[int, list[Any]] = OrderedDict()
_lock = threading.RLock()  # a factory may register its box test while building

#: (union of the obstacles, free region, component label per region polygon (joined at pinch points))
Geometry = tuple[Any, Any, list[int]]
#: blocked(xs, ys, hx, hy) -> bool[len(ys), len(xs)]: does the closed box [x-hx, x+hx] x [y-hy, y+hy]
#: around node (xs[j], ys[i]) meet the obstacles? (what the field's grid asks of a union)
BoxTest = Callable[[Any, Any, float, float], Any]
_box_tests: OrderedDict[int, tuple[Any, BoxTest]] = OrderedDict()


def register(obstacles: tuple, bounds: tuple, factory: Callable[[], Geometry]) -> None:
    """Remember how to build the exact geometry of `obstacles` within `bounds`."""
    with _lock:
        _hints[id(obstacles)] = [obstacles, tuple(bounds), factory, None]
        _hints.move_to_end(id(obstacles))
        while len(_hints) > _LIMIT:
            _hints.popitem(last=False)


def lookup(obstacles: tuple, bounds: tuple) -> Geometry | None:
    """The registered geometry of exactly this obstacle tuple and bounds (built once), or None."""
    with _lock:
        entry = _hints.get(id(obstacles))
        if entry is None or entry[0] is not obstacles or entry[1] != tuple(bounds):
            return None
        if entry[3] is None:
            entry[3] = entry[2]()
        return entry[3]


def register_box_test(union: Any, test: BoxTest) -> None:
    """Remember a fast exact box test for this union object (e.g. a grid map's, by its cells)."""
    with _lock:
        _box_tests[id(union)] = (union, test)
        while len(_box_tests) > _LIMIT:
            _box_tests.popitem(last=False)


def box_test(union: Any) -> BoxTest | None:
    """The box test registered for exactly this union object, or None."""
    with _lock:
        entry = _box_tests.get(id(union))
        return entry[1] if entry is not None and entry[0] is union else None
