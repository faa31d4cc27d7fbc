"""What DAPF keeps across plans of the same obstacles: spacings, grids, portals, field terms."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ..scenarios.params import FieldParams
from .grid import Grid


class GridMemo:
    """The DAPF work that depends only on bounds, obstacles and parameters, kept across plans
    (one per PlanCache, emptied with it): grid spacings, grids, portals, perimeter points and
    obstacle terms. Each `*_of` method returns the kept value or computes and keeps it.
    """

    def __init__(self) -> None:
        self._spacings: dict[tuple[float | None, int], tuple[float, str]] = {}
        self._grids: dict[float, Grid] = {}
        self._portals: dict[float, tuple[list, np.ndarray]] = {}
        self._points: dict[tuple[float, int | None], tuple[np.ndarray, int]] = {}
        self._terms: dict[tuple, np.ndarray] = {}
        self.route: tuple[tuple, np.ndarray] | None = None  # (start, goal) and the exact route between them
        self.route_graph: Any = None  # the VisibilityGraph the route came from (kept for the goal's descent)
        self.necks: dict[float, np.ndarray] = {}  # neck waypoints for pull-through, by neck width
        self.neck_graphs: dict[tuple, Any] = {}  # neck points as grid vertices (gridpath.py), by grid

    def spacing_of(self, params: FieldParams, compute: Callable[[], tuple[float, str]]) -> tuple[float, str]:
        """(dh, why) for these parameters' dh and cell cap."""
        return _kept(self._spacings, (params.dh, params.max_cells), compute)

    def grid_of(self, dh: float, compute: Callable[[], Grid]) -> Grid:
        return _kept(self._grids, float(dh), compute)

    def portals_of(self, dh: float, compute: Callable[[], tuple[list, np.ndarray]]) -> tuple[list, np.ndarray]:
        """(portals, merged labels) of the grid with spacing dh."""
        return _kept(self._portals, float(dh), compute)

    def points_of(self, dh: float, p: int | None, compute: Callable[[], tuple[np.ndarray, int]]) -> tuple[np.ndarray, int]:
        """(perimeter points, points per obstacle) for spacing dh and the parameter p."""
        return _kept(self._points, (float(dh), p), compute)

    def term_of(self, key: tuple, compute: Callable[[], np.ndarray]) -> np.ndarray:
        """The summed obstacle term for a grid and kernel described by `key`."""
        return _kept(self._terms, key, compute)


def _kept(store: dict, key, compute):
    if key not in store:
        store[key] = compute()
    return store[key]
