"""Contour lines of a gridded field (marching squares), so a basin reads as nested rings on the
surface: a local minimum's bowl shows as closed lines even where its colour barely changes.

Pure numpy on the display grid: values v[i, j] at (xs[j], ys[i]), each crossing placed by linear
interpolation along a cell's edge, a saddle cell resolved by its centre's value.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

CONTOUR_LEVELS = 16  # lines over the surface's colour range: about one per sixteenth of it
BISECTIONS = 16  # steps finding a spill level: to 2^-16 of the field's range, far below a pixel


def contour_levels(vrange: tuple[float, float] | None, count: int = CONTOUR_LEVELS) -> np.ndarray:
    """`count` evenly spaced levels strictly inside `vrange` (none without a range)."""
    if vrange is None or not vrange[1] > vrange[0]:
        return np.empty(0)
    lo, hi = vrange
    return lo + (hi - lo) * np.arange(1, count + 1) / (count + 1)


def contour_segments(xs, ys, values, levels, valid=None, cells=None) -> np.ndarray:
    """(n, 2, 2) line segments (scenario x, y) where `values` (ny, nx), linear along each cell
    edge, crosses each of `levels`. Cells with a corner outside `valid` (ny, nx; e.g.
    under an obstacle) or a non-finite corner are skipped, and so are cells outside `cells`
    (ny - 1, nx - 1) when given."""
    xs, ys, v = np.asarray(xs, float), np.asarray(ys, float), np.asarray(values, float)
    if v.ndim != 2 or v.shape[0] < 2 or v.shape[1] < 2:
        return np.empty((0, 2, 2))
    ok = np.isfinite(v) if valid is None else (np.asarray(valid, bool) & np.isfinite(v))
    cell_ok = ok[:-1, :-1] & ok[:-1, 1:] & ok[1:, 1:] & ok[1:, :-1]
    if cells is not None:
        cell_ok &= np.asarray(cells, bool)
    v = np.where(ok, v, 0.0)
    a, b, c, d = v[:-1, :-1], v[:-1, 1:], v[1:, 1:], v[1:, :-1]  # corners (i,j) (i,j+1) (i+1,j+1) (i+1,j)
    low = np.minimum(np.minimum(a, b), np.minimum(c, d))
    high = np.maximum(np.maximum(a, b), np.maximum(c, d))
    x0, y0 = np.meshgrid(xs[:-1], ys[:-1])  # each cell's lower-left corner ...
    x1, y1 = np.meshgrid(xs[1:], ys[1:])  # ... and its upper-right one
    levels = np.sort(np.asarray(levels, float).reshape(-1))
    # Every (cell, level) the level crosses (a corner below it, one at or above), all at once: most
    # cells see one level or none.
    ok_cells = np.flatnonzero(cell_ok.ravel())
    lo_k = np.searchsorted(levels, low.ravel()[ok_cells], side="right")  # first level above the low corner
    hi_k = np.searchsorted(levels, high.ravel()[ok_cells], side="right")  # first level above the high one
    per = hi_k - lo_k
    if not per.sum():
        return np.empty((0, 2, 2))
    at = np.repeat(ok_cells, per)
    level = levels[np.repeat(lo_k, per) + (np.arange(per.sum()) - np.repeat(np.cumsum(per) - per, per))]
    ca, cb, cc, cd = (q.ravel()[at] for q in (a, b, c, d))
    cx0, cy0, cx1, cy1 = (q.ravel()[at] for q in (x0, y0, x1, y1))
    above = [q >= level for q in (ca, cb, cc, cd)]
    # Each edge's crossing: bottom a-b, right b-c, top d-c, left a-d.
    edges = ((ca, cb, above[0], above[1]), (cb, cc, above[1], above[2]), (cd, cc, above[3], above[2]),
             (ca, cd, above[0], above[3]))
    cross, pts = [], []
    for k, (p, q, ap, aq) in enumerate(edges):
        cross.append(ap != aq)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.clip((level - p) / (q - p), 0.0, 1.0)
        if k == 0:
            pts.append((cx0 + t * (cx1 - cx0), cy0))
        elif k == 1:
            pts.append((cx1, cy0 + t * (cy1 - cy0)))
        elif k == 2:
            pts.append((cx0 + t * (cx1 - cx0), cy1))
        else:
            pts.append((cx0, cy0 + t * (cy1 - cy0)))
    count = sum(c_.astype(int) for c_ in cross)
    case = above[0] * 1 + above[1] * 2 + above[2] * 4 + above[3] * 8
    centre_above = (ca + cb + cc + cd) / 4 >= level
    pairs = []
    # Two crossings: the one segment joining them (every pair of edges, each cell has one).
    for e1 in range(4):
        for e2 in range(e1 + 1, 4):
            pairs.append(((count == 2) & cross[e1] & cross[e2], e1, e2))
    # Saddles (four crossings): two segments, each cutting off one corner. Corners a, b, c, d
    # sit between edges (left, bottom), (bottom, right), (right, top), (top, left).
    saddle = count == 4
    cut_ac = saddle & (((case == 5) & ~centre_above) | ((case == 10) & centre_above))
    cut_bd = saddle & ~cut_ac
    pairs += [(cut_ac, 3, 0), (cut_ac, 1, 2), (cut_bd, 0, 1), (cut_bd, 2, 3)]
    out = []
    for mask, e1, e2 in pairs:
        if mask.any():
            p1 = np.column_stack([pts[e1][0][mask], pts[e1][1][mask]])
            p2 = np.column_stack([pts[e2][0][mask], pts[e2][1][mask]])
            out.append(np.stack([p1, p2], axis=1))
    return np.concatenate(out) if out else np.empty((0, 2, 2))


def basins(values, valid=None, min_depth: float = 0.01, top: float = 1.0) -> list[tuple[int, int, float, np.ndarray]]:
    """The traps of a gridded field: each local minimum (i, j) that is not the lowest node, the
    level its basin spills over at (where it first joins a lower node's region, 4-neighbours),
    and the basin's nodes below that level, as (i, j, spill level, mask). Basins shallower than
    `min_depth` and minima at or above `top` (a clipped plateau) are left out."""
    v = np.asarray(values, float)
    ok = np.isfinite(v) if valid is None else (np.asarray(valid, bool) & np.isfinite(v))
    if not ok.any():
        return []
    field = np.where(ok, v, np.inf)
    low = ndimage.minimum_filter(field, size=3, mode="nearest")
    found: list[tuple[int, int, float, np.ndarray]] = []
    lowest = float(field.min())
    for i, j in zip(*np.nonzero(ok & (field == low) & (field < top) & (field > lowest))):
        floor = float(field[i, j])
        lo, hi = floor, float(field[ok].max())
        if not _joins(field, (i, j), hi) or _joins(field, (i, j), floor + min_depth):
            continue  # never spills, or shallower than min_depth: one test, no bisection
        for _ in range(BISECTIONS):  # bisect the spill level
            mid = (lo + hi) / 2
            lo, hi = (lo, mid) if _joins(field, (i, j), mid) else (mid, hi)
        if hi - floor < min_depth or any(f[3][i, j] for f in found):  # shallow, or a dimple of a basin found
            continue
        labels, _ = ndimage.label(field <= lo)
        found.append((int(i), int(j), hi, labels == labels[i, j]))
    return found


def _joins(field: np.ndarray, node: tuple[int, int], level: float) -> bool:
    """Node's region of `field` <= `level` (4-neighbours) holds a node lower than it."""
    labels, _ = ndimage.label(field <= level)
    return bool((field[labels == labels[node]] < field[node]).any())


def rim_segments(xs, ys, values, basin: np.ndarray, level: float, valid=None) -> np.ndarray:
    """The contour of one basin (a mask from `basins`) just under its spill `level`: the line round
    its floor (in the cells with a corner in the basin), open where obstacles (outside `valid`) wall it in."""
    b = np.asarray(basin, bool)
    touching = b[:-1, :-1] | b[:-1, 1:] | b[1:, 1:] | b[1:, :-1]
    return contour_segments(xs, ys, values, [level - 1e-3], valid, touching)
