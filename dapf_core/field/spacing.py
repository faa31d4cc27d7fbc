"""The grid spacing dh: eq. 5 read as dh = 0.085 x 3500 / O, and its clamps.

Capped at diag / 150, lowered for the narrowest gap between obstacles (down to GAP_CELLS
nodes; narrower necks become portals), and raised to respect the grid's cell cap.
"""

from __future__ import annotations

import math

from ..geometry.freespace import FreeSpace
from ..geometry.necks import narrowest_gap
from ..scenarios.params import FieldParams
from ..scenarios.scenario import Scenario

GAP_CELLS = 160_000  # the narrowest-gap rule refines the grid up to this many nodes, no further


def rule_dh(scenario: Scenario, free_space: FreeSpace, params: FieldParams) -> tuple[float, str]:
    """Grid spacing from eq. 5 (read as 0.085 * 3500 / O) and its clamps; returns (dh, why)."""
    diag = math.hypot(scenario.width, scenario.height)
    floor = math.sqrt(scenario.width * scenario.height / params.max_cells)
    if params.dh is not None:
        return max(float(params.dh), floor), "given" if params.dh >= floor else "given, raised to the cell cap"
    n = len(scenario.obstacles)
    dh, why = diag / 150.0, "cap diag/150"
    # Eq. 5 is in the paper's units (a 750 x 750 space): scaled with the scene.
    unit = math.sqrt(scenario.width * scenario.height) / 750.0
    if n and 0.085 * 3500.0 / n * unit < dh:
        dh, why = 0.085 * 3500.0 / n * unit, "eq. 5: 0.085*3500/O" + (f", x{unit:.3g} for the scene's size" if unit != 1 else "")
    gap = narrowest_gap(free_space, search=2.5 * dh)
    if gap is not None and gap / 2.5 < dh:
        # Refined for a gap, but not beyond GAP_CELLS nodes: narrower necks are portals.
        gap_floor = math.sqrt(scenario.width * scenario.height / min(GAP_CELLS, params.max_cells))
        if gap / 2.5 >= gap_floor:
            dh, why = gap / 2.5, f"narrowest gap {gap:.3g}"
        elif gap_floor < dh:
            dh, why = gap_floor, f"narrowest gap {gap:.3g}, held at {GAP_CELLS} cells (narrower necks are portals)"
    if dh < floor:
        dh, why = floor, f"cell cap {params.max_cells}"
    return dh, why
