"""Exact 2D orientation predicates: one float filter with an exact rational fallback.

Every collision decision in dapf reduces to signs of orient2d, so these signs must be exact
for the float inputs given. Shewchuk's error bound decides which need the slow exact path;
it lives here once, in numpy (`orient_filter`, `orient`) and compiled for the kernels
(`orient_or_unsure`, `orient_points`).
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
from numba import njit

# Shewchuk's ccwerrboundA = (3 + 16 eps) eps for eps = 2**-53.
ORIENT_ERRBOUND = (3.0 + 16.0 * 2.0**-53) * 2.0**-53
UNSURE_SIGN = 2  # what `orient_or_unsure` returns when the float filter cannot decide


def orient_filter(ax, ay, bx, by, cx, cy) -> tuple[np.ndarray, np.ndarray]:
    """(float determinant of a -> b -> c, certain): its sign is exact wherever `certain` holds."""
    left = np.subtract(ax, cx, dtype=float) * np.subtract(by, cy, dtype=float)
    right = np.subtract(ay, cy, dtype=float) * np.subtract(bx, cx, dtype=float)
    det = np.atleast_1d(left - right)
    return det, np.abs(det) > ORIENT_ERRBOUND * (np.abs(left) + np.abs(right))


def orient(ax, ay, bx, by, cx, cy) -> np.ndarray:
    """Sign of the turn a -> b -> c (+1 left, -1 right, 0 collinear), exact, as int8 array.

    Inputs broadcast (scalars or arrays); the result has at least one dimension. The float
    filter runs on the operands as given (no broadcast copies): this is called thousands of
    times per plan on a few values, so per-call overhead is most of its cost.
    """
    det, certain = orient_filter(ax, ay, bx, by, cx, cy)
    sign = np.sign(det).astype(np.int8)
    uncertain = ~certain
    if uncertain.any():
        # Exactly zero when each product has an exactly-zero factor (float subtraction is exact at 0).
        dxa, dyb = np.subtract(ax, cx, dtype=float), np.subtract(by, cy, dtype=float)
        dya, dxb = np.subtract(ay, cy, dtype=float), np.subtract(bx, cx, dtype=float)
        exact_zero = ((dxa == 0) | (dyb == 0)) & ((dya == 0) | (dxb == 0))
        sign[uncertain & exact_zero] = 0
        slow = np.flatnonzero(uncertain & ~exact_zero)
        if slow.size:
            flat = [np.broadcast_to(np.asarray(v, dtype=float), sign.shape).ravel() for v in (ax, ay, bx, by, cx, cy)]
            out = sign.ravel()
            for k in slow:
                out[k] = orient_exact(*(float(v[k]) for v in flat))
            sign = out.reshape(sign.shape)
    return sign


def orient_exact(ax: float, ay: float, bx: float, by: float, cx: float, cy: float) -> int:
    """The exact sign in Python integers: each float is n / 2^k, so scaling all six by the
    largest denominator (a power of two every other one divides) keeps them integers and the
    sign of the determinant (several times faster than Fraction arithmetic)."""
    ratios = [v.as_integer_ratio() for v in (ax, ay, bx, by, cx, cy)]
    d = max(r[1] for r in ratios)
    n = [num * (d // den) for num, den in ratios]
    det = (n[0] - n[4]) * (n[3] - n[5]) - (n[1] - n[5]) * (n[2] - n[4])
    return (det > 0) - (det < 0)


def orient_fraction(ax: float, ay: float, bx: float, by: float, cx: float, cy: float) -> int:
    """The same sign with Fraction arithmetic (the reference the tests compare against)."""
    det = (Fraction(ax) - Fraction(cx)) * (Fraction(by) - Fraction(cy)) - (Fraction(ay) - Fraction(cy)) * (
        Fraction(bx) - Fraction(cx)
    )
    return (det > 0) - (det < 0)


@njit(cache=True, nogil=True)
def orient_or_unsure(ax, ay, bx, by, cx, cy):
    """Sign of a -> b -> c (+1, -1, 0) for floats, compiled, or UNSURE_SIGN when the filter cannot tell."""
    dxa, dyb, dya, dxb = ax - cx, by - cy, ay - cy, bx - cx
    left = dxa * dyb
    right = dya * dxb
    det = left - right
    bound = ORIENT_ERRBOUND * (abs(left) + abs(right))
    if det > bound:
        return 1
    if det < -bound:
        return -1
    if (dxa == 0.0 or dyb == 0.0) and (dya == 0.0 or dxb == 0.0):
        return 0
    return UNSURE_SIGN


def orient_points(a, b, c) -> int:
    """Exact sign of the turn a -> b -> c for three single points: the compiled filter, then
    exact rationals where it cannot tell."""
    ax, ay, bx, by, cx, cy = float(a[0]), float(a[1]), float(b[0]), float(b[1]), float(c[0]), float(c[1])
    sign = orient_or_unsure(ax, ay, bx, by, cx, cy)
    return int(sign) if sign != UNSURE_SIGN else orient_exact(ax, ay, bx, by, cx, cy)


def strictly_between(px, py, ax, ay, bx, by) -> np.ndarray:
    """For p collinear with segment ab: is p strictly inside the segment (not at an end)?"""
    px, py, ax, ay, bx, by = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (px, py, ax, ay, bx, by)))
    in_x = np.minimum(ax, bx) <= px
    in_x &= px <= np.maximum(ax, bx)
    in_y = np.minimum(ay, by) <= py
    in_y &= py <= np.maximum(ay, by)
    not_end = ~(((px == ax) & (py == ay)) | ((px == bx) & (py == by)))
    return in_x & in_y & not_end


def polyline_length(path: np.ndarray) -> float:
    """Euclidean length of a (k, 2) polyline."""
    path = np.asarray(path, dtype=float)
    if len(path) < 2:
        return 0.0
    return float(np.hypot(*np.diff(path, axis=0).T).sum())
