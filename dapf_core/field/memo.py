"""What DAPF keeps across plans of the same obstacles: spacings, grids, portals, field terms."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..scenarios.params import FieldParams
from .grid import Grid


class GridMemo:
    """The DAPF work that depends only on bounds, obstacles and parameters, kept across plans
    (one per PlanCache, emptied with it): grid spacings, grids, portals, perimeter points and
    obstacle terms. Each `*_of` method returns the kept value or computes and keeps it. The
    layers above keep their own state in subclasses (descent/dapf.py's DescentMemo, the
    pipeline's PipelineMemo), so none of it is parked here.
    """

    def __init__(self) -> None:
        self._spacings: dict[tuple[float | None, int], tuple[float, str]] = {}
        self._grids: dict[float, Grid] = {}
        self._portals: dict[float, tuple[list, np.ndarray]] = {}
        self._points: dict[tuple[float, int | None], tuple[np.ndarray, int]] = {}
        self._terms: dict[tuple, np.ndarray] = {}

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
