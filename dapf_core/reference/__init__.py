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
dapf_core.
"""

from .classic import classic_walk, potential
from .descent import Descent, Minimum, dapf_descent
from .grid_search import Found, grid_a_star
from .pruning import prune

__all__ = ["Descent", "Found", "Minimum", "classic_walk", "dapf_descent", "grid_a_star", "potential", "prune"]
