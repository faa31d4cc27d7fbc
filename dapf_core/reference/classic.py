"""The classic potential-field walk in plain Python: the specification `dapf_core.descent.classic` is tested against.

The textbook method (Khatib's field, descended on a grid): from x_s move to the lowest of the
eight points around, as long as it is lower than where the robot stands; stop at x_T, or where
nothing around is lower (a local minimum: the classic method is stuck there). It is Fig. 2
without lines 7-9, and without their memory: DAPF's descent (descent.py) differs only in
what it does at the local minimum.

`potential` is the field both walk on: V_total = V_g + V_r + V_o (eqs. 1-4), written as the
direct sum over the obstacles' perimeter points. dapf_core.field.potential computes the same sum as a
convolution (preset "paper"; the default "short" preset cuts each 1/r off after a few cells),
with gains from eqs. 7-9.
"""

from __future__ import annotations

import math

import numpy as np

from .descent import EIGHT, Node


def classic_walk(V: np.ndarray, x_s: Node, x_T: Node) -> tuple[list[Node], bool]:
    """Steepest descent on V (ny, nx), +inf where blocked, from node x_s: returns (the nodes
    walked, x_s first, and whether the walk reached x_T; if not, the last one is where it stuck).
    Of equal lowest neighbours the first in EIGHT's order is taken."""
    ny, nx = V.shape
    walk = [x_s]
    x_i = x_s
    while x_i != x_T:
        i, j = x_i
        x_l, V_l = x_i, V[x_i]  # the lowest point so far: the robot's own
        for di, dj in EIGHT:
            w = (i + di, j + dj)
            if 0 <= w[0] < ny and 0 <= w[1] < nx and V[w] < V_l:  # strictly lower only
                x_l, V_l = w, V[w]
        if x_l == x_i:  # nothing around is lower: a local minimum
            break
        walk.append(x_l)
        x_i = x_l
    return walk, x_i == x_T


def potential(xs: np.ndarray, ys: np.ndarray, goal, start, obstacle_points, K_g: float, K_r: float, K_o: float,
              r_min: float) -> np.ndarray:
    """V_total (ny, nx) at the nodes (xs[j], ys[i]) (eq. 4): V_g = K_g r_g (eq. 1) pulls to the
    goal, V_o = K_o / r_o (eq. 2) pushes from each obstacle perimeter point, V_r = K_r / r_r
    (eq. 3) from the start. r_o and r_r below r_min count as r_min (no division by zero)."""
    V = np.zeros((len(ys), len(xs)))
    for i, y in enumerate(ys):
        for j, x in enumerate(xs):
            r_g = math.hypot(x - goal[0], y - goal[1])
            r_r = math.hypot(x - start[0], y - start[1])
            V_o = sum(K_o / max(math.hypot(x - px, y - py), r_min) for px, py in obstacle_points)
            V[i, j] = K_g * r_g + K_r / max(r_r, r_min) + V_o
    return V
