"""The method in plain Python: short, textbook-shaped readings of the paper, for students.

Each module is one idea, in pure Python and numpy, written to be read and changed, not to be
fast; the compiled kernels of dapf_core are tested against them step by step
(tests/test_reference.py), so what they say is what the planner does. Read them in the
order of the paper:

1. `classic` -- section 3.1: the field V_total = V_g + V_r + V_o (eqs. 1-4) and the classic
   walk down it, which stops in the first local minimum.
2. `descent` -- section 3.2, Fig. 2: DAPF's descent, the same walk with a memory of every
   point seen, so that at a local minimum it takes "the next lowest point" and climbs out.
   Passages through necks narrower than the grid are extra neighbours.
3. `pruning` -- section 3.3, Fig. 4: dropping waypoints the path can see past.
4. `grid_search` -- not in the paper: A* over the same grid, which dapf uses to check
   whether the descent took a far door.

They take plain arrays, tuples and callables (a potential grid, a blocked mask, nodes, node
pairs, a `segment_free(a, b)` test) and return plain data; nothing here imports the rest of
dapf_core. A first experiment: a U of obstacle points open towards the start, where the
classic walk gets stuck and DAPF climbs out (tests/test_reference.py runs it)::

    >>> import numpy as np
    >>> from dapf_core import reference
    >>> xs = ys = np.arange(41) * 0.25  # node (i, j) sits at (xs[j], ys[i])
    >>> wall = [(x, 3.0) for x in xs[16:25]] + [(6.0, y) for y in ys[12:29]] + [(x, 7.0) for x in xs[16:25]]
    >>> V = reference.potential(xs, ys, goal=(9.0, 5.0), start=(1.0, 5.0), obstacle_points=wall,
    ...                         K_g=1.0, K_r=0.1, K_o=0.05, r_min=0.125)
    >>> for x, y in wall:
    ...     V[round(y / 0.25), round(x / 0.25)] = np.inf  # the wall itself is blocked
    >>> walk, reached = reference.classic_walk(V, (20, 4), (20, 36))  # from (1, 5) to (9, 5)
    >>> reached, walk[-1]  # stuck inside the U, at (5.5, 5)
    (False, (20, 22))
    >>> descent = reference.dapf_descent(V, (20, 4), (20, 36))
    >>> descent.reached, [m.x_l for m in descent.minima]  # the same minimum, escaped
    (True, [(20, 22)])
"""

from .classic import classic_walk, potential
from .descent import Descent, Minimum, dapf_descent
from .grid_search import Found, grid_a_star
from .pruning import prune

__all__ = ["Descent", "Found", "Minimum", "classic_walk", "dapf_descent", "grid_a_star", "potential", "prune"]
