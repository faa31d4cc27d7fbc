"""What the app looks like, in one place: colours, labels, camera presets, legend and stats text.

Pure functions of plain data (no viser), so the panel, the scene and `dapf shot` agree.
"""

from __future__ import annotations

import html
import math
from dataclasses import dataclass

import numpy as np

from dapf_core import ON_REQUEST, PLANNERS, PRUNING_OPTIONS, Pruning

from .surface import colormap, legend_stops

SURFACE_HEIGHT = 2.0  # scene units the potential surface spans, bottom to top
OBSTACLE_TOP = SURFACE_HEIGHT + 0.45  # obstacles stand on the ground and rise through the sheet to here
FLAT_OBSTACLE_TOP = 0.12  # obstacles in the plan view (and with the surface hidden): low slabs
LABEL_HEIGHT = 0.7  # start's and goal's labels (and drag handles) stand this far above their marker
DEFAULT_PATHS = tuple(p.name for p in PLANNERS)  # the paths every plan has (the legend lists them)
COLORS: dict[str, tuple[int, int, int]] = {p.name: p.color for p in (*PLANNERS, *ON_REQUEST)}
LABELS: dict[str, str] = {p.name: p.label for p in (*PLANNERS, *ON_REQUEST)}
LINES: dict[str, str] = {p.name: p.line for p in (*PLANNERS, *ON_REQUEST)}
#: World thickness and height above the sheet of each path; later ones are drawn over earlier ones.
PATH_THICKNESS = {"dapf": 0.045, "pruned": 0.06, "tight": 0.07, "vg": 0.06, "classic": 0.07,
                  "prm_star": 0.055, "rrt_star": 0.055, "informed_rrt_star": 0.055, "voronoi": 0.06}
PATH_LIFT = {"dapf": 0.03, "pruned": 0.07, "tight": 0.12, "vg": 0.16, "classic": 0.05,
             "prm_star": 0.09, "rrt_star": 0.1, "informed_rrt_star": 0.11, "voronoi": 0.14}
OUTLINE = (20, 20, 20)
# The surface's contour lines: dark and thin, so a basin's nested rings read on every viridis colour.
CONTOUR_COLOR, CONTOUR_THICKNESS, CONTOUR_LIFT = (35, 35, 45), 0.022, 0.018
# A trap's basin rim (its spill level's contour): a contour line three times as thick. Dark like the
# contours, not a colour: a hue's blend with viridis at its edges would read as a path's colour.
RIM_COLOR, RIM_THICKNESS = CONTOUR_COLOR, 0.066
GREY = (120, 120, 120)
# Okabe-Ito colours that stand out on viridis where each sits: start (blue) on the high, yellow
# side; goal (green) and escaped minima (white) in the low, purple basins.
START_COLOR, GOAL_COLOR = (0, 114, 178), (0, 158, 115)
OBSTACLE_COLOR, SELECTED_COLOR = (150, 150, 160), (230, 159, 0)
SPACE_COLOR, SPACE_OPACITY = (204, 121, 167), 0.35  # the configuration space: reddish purple, see-through
MINIMUM_COLOR = (255, 255, 255)
ROBOT_COLOR = (25, 25, 25)
# The replay: cells taken by the descent from the start (orange) and from the goal (pink: no
# viridis colour, no planner's), the frontier (white), the rim a basin spills over.
DESCENT_TINTS: dict[str, tuple[int, int, int]] = {"start": (230, 159, 0), "goal": (240, 165, 210)}
GOAL_RAW_COLOR = (150, 60, 120)  # the goal's descent's raw path (a solid line, thinner than pruned's dashes)
FRONTIER_COLOR = (255, 255, 255)
SPILL_COLOR = (213, 94, 0)
PRUNING_LABELS: dict[Pruning, str] = {
    "tight": "prune + tighten", "pruned": "prune (paper, Fig. 4)", "none": "none (raw only)",
}
assert set(PRUNING_LABELS) == set(PRUNING_OPTIONS)
DESCENT_LABELS = {"start": "the start's descent", "goal": "the goal's descent", "both": "both descents, joined",
                  "grid": "the grid's shortest path"}
GRAPH_COLOR = (86, 180, 233)  # the VG's sky blue

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class CameraPreset:
    """Where a camera looks from (a direction towards the camera) and its vertical field of view."""

    view_from: Vec3
    fov: float  # radians
    flat: bool  # the surface laid flat (a heat map) and everything on the ground


CAMERA_PRESETS: dict[str, CameraPreset] = {
    "oblique": CameraPreset((0.0, -0.62, 0.78), 0.75, False),
    # Straight down through a narrow lens from far away: a plan view with (almost) no perspective.
    # The tiny tilt keeps +z the camera's up direction.
    "plan": CameraPreset((0.0, -0.002, 1.0), 0.06, True),
    "side": CameraPreset((-0.55, -0.7, 0.45), 0.75, False),
}
CAMERA_ALIASES = {"top": "plan"}


def check_camera(preset: str) -> str:
    """The preset `preset` names ("top" is the plan view), else ValueError naming the known ones."""
    preset = CAMERA_ALIASES.get(preset, preset)
    if preset not in CAMERA_PRESETS:
        raise ValueError(f"camera: unknown preset {preset!r} (known: {', '.join(CAMERA_PRESETS)})")
    return preset


def swatch_svg(key: str, width: int = 34, height: int = 12) -> str:
    """A small SVG of planner `key`'s line (colour, dash and outline), visible on white and on dark."""
    color = "rgb({},{},{})".format(*COLORS[key])
    dash = {"dashed": "7,4", "dotted": "2,3"}.get(LINES[key], "none")
    y = height / 2
    under = f"<line x1='1' y1='{y}' x2='{width - 1}' y2='{y}' stroke='rgb(20,20,20)' stroke-width='6'/>"
    line = f"<line x1='1' y1='{y}' x2='{width - 1}' y2='{y}' stroke='{color}' stroke-width='3.5' stroke-dasharray='{dash}'/>"
    return f"<svg width='{width}' height='{height}' style='vertical-align:middle'>{under if LINES[key] == 'outlined' else ''}{line}</svg>"


def dot_html(color: tuple[int, int, int]) -> str:
    return f"<span style='color:rgb{color};-webkit-text-stroke:1px #222;font-size:1.1em'>&#9679;</span>"


def legend_html(low: float | None = None, high: float | None = None, paths: bool = True, scale: float = 1.0) -> str:
    """The colour ramp of the surface (with its potential range), every path's swatch and the
    markers' colours, as HTML (`scale` enlarges it, for a projector)."""
    stops = ", ".join(f"rgb{tuple(int(c) for c in colormap(np.array([t]))[0])} {t * 100:.0f}%" for t in legend_stops())
    span = f"{low:.3g} … {high:.3g}" if low is not None and high is not None else "low … high"
    swatches = "<br>".join(
        f"<span style='white-space:nowrap'>{swatch_svg(k)} {html.escape(LABELS[k])}</span>" for k in DEFAULT_PATHS
    ) if paths else ""
    return (
        f"<div style='font-size:{0.85 * scale:.2f}em;line-height:1.5'>"
        f"<div>potential V<sub>total</sub> ({span}; the top 10% clipped)</div>"
        f"<div style='height:{10 * scale:.0f}px;border-radius:3px;background:linear-gradient(to right, {stops})'></div>"
        "<div style='display:flex;justify-content:space-between;font-size:0.85em'><span>low</span><span>high</span></div>"
        f"<div><span style='color:rgb{CONTOUR_COLOR}'>&#9472;&#9472;</span> equal potential "
        f"<b style='color:rgb{RIM_COLOR}'>&#9473;&#9473;</b> a trap's rim (its basin spills over here)</div>"
        f"<div style='margin-top:4px'>{swatches}</div>"
        f"<div>{dot_html(MINIMUM_COLOR)} local minimum escaped {dot_html(START_COLOR)} start "
        f"{dot_html(GOAL_COLOR)} goal</div></div>"
    )


def replay_legend_html(sources, scale: float = 1.0) -> str:
    """What the replay's symbols mean (`sources`: the descents it shows, "start" and/or "goal")."""
    def cell(rgb):
        return (f"<span style='display:inline-block;width:0.8em;height:0.8em;background:rgb{rgb};"
                "border:1px solid #888;vertical-align:middle'></span>")

    items = [f"{cell(DESCENT_TINTS[s])} cells taken from the {s}" for s in ("start", "goal") if s in sources]
    items += [f"{cell(FRONTIER_COLOR)} frontier", f"{dot_html(ROBOT_COLOR)} current node",
              f"{dot_html(MINIMUM_COLOR)} local minimum", f"{dot_html(SPILL_COLOR)} where its basin spills over",
              f"{dot_html(COLORS['pruned'])} pruning's waypoint"]
    if "goal" in sources:
        items.append(f"<span style='color:rgb{GOAL_RAW_COLOR}'>&#9473;&#9473;</span> the goal's raw path")
    return f"<div style='font-size:{0.85 * scale:.2f}em;line-height:1.5'>" + " &middot; ".join(items) + "</div>"


def controls_css(scale: float) -> str:
    """A style sheet that sets the labels of viser's controls (buttons, button groups, boxes,
    fields, dropdowns) at `scale` times their size, their row labels at up to 1.3 times (wider
    would wrap them in the panel's label column); Mantine's class names."""
    s = f"{scale:.2f}"
    return ("<style>"
            f".mantine-Button-root{{font-size:calc(0.8rem * {s}) !important;height:auto !important;"
            "min-height:2em;padding-top:0.2em;padding-bottom:0.2em}"
            f".mantine-Checkbox-label,.mantine-Input-input,.mantine-Select-option{{font-size:calc(0.75rem * {s}) !important}}"
            f".mantine-Input-input{{height:auto !important;min-height:calc(1.6rem * {s})}}"
            f"label[for]{{font-size:{min(scale, 1.3):.2f}em}}"
            "</style>")


def length_decimals(bounds) -> int:
    """Decimals that show a length to about a thousandth of the scene's diagonal, at least one (a
    map in metres keeps its centimetres, a 750-unit scene its tenths)."""
    diagonal = math.hypot(bounds[2] - bounds[0], bounds[3] - bounds[1])
    return max(1, min(9, 3 - math.floor(math.log10(diagonal)))) if diagonal > 0 else 1


def stats_html(plans, scale: float = 1.0) -> str:
    """The stats box: per planner found, length (in the scenario's own units), ratio to VG and time;
    the local minima escaped, which descent supplied pruned and tight, the parameter values used,
    and why a planner found nothing."""
    vg = plans.vg.length if plans.vg.found else None
    places = length_decimals(plans.space.bounds) if plans.space is not None else 1
    cell = "padding:1px 3px;text-align:right;white-space:nowrap"  # numbers never wrap nor run off the panel
    used = plans.dapf.stats.get("params") or (plans.field.used if plans.field is not None else {})
    radius = float(used.get("robot_radius") or 0.0)
    # The clearance column comes with a disc robot and with the on-request planners (the margin
    # is what they are about); a point robot's default planners all touch corners.
    clearances = radius > 0 or any(k not in DEFAULT_PATHS and k in COLORS for k in plans.results)
    rows = []
    for key in COLORS:
        r = plans.results.get(key)
        if r is None:
            continue
        ratio = f"{r.length / vg:.3f}" if r.found and vg else "-"
        length = f"{r.length:.{places}f}" if r.found else "-"
        clearance = r.stats.get("clearance") if r.found else None
        more = f"<td style='{cell}'>{'-' if clearance is None else f'{clearance:.2f}'}</td>" if clearances else ""
        rows.append(f"<tr><td style='padding:1px 3px'>{swatch_svg(key, 20, 10)} {html.escape(LABELS[key])}</td>"
                    f"<td style='{cell}'>{'yes' if r.found else '<b>no</b>'}</td><td style='{cell}'>{length}</td>"
                    f"<td style='{cell}'>{ratio}</td><td style='{cell}'>{r.seconds * 1000:.1f}</td>{more}</tr>")
    head = "".join(f"<th style='{cell}'>{h}</th>" for h in ("found", "length", "/ VG", "ms", *(("clearance",) if clearances else ())))
    # The table fits the panel's width at any text size: it grows less than the rest in presentation mode.
    lines = [f"<table style='border-collapse:collapse;width:100%;font-size:{0.85 * min(scale, 1.25):.2f}em'>"
             f"<tr><th style='text-align:left;padding:1px 3px'>planner</th>{head}</tr>{''.join(rows)}</table>"]
    notes = [f"local minima escaped: <b>{plans.dapf.stats.get('local_minima', 0)}</b>"]
    label = lambda s: DESCENT_LABELS.get(s, html.escape(str(s)))  # noqa: E731
    pruned_from, tight_from = plans.pruned.stats.get("descent_from"), plans.tight.stats.get("descent_from")
    if pruned_from and tight_from and pruned_from != tight_from:  # tight from the grid's shortest path
        notes.append(f"pruned comes from <b>{label(pruned_from)}</b>, tight from <b>{label(tight_from)}</b> "
                     f"(the descents' tight: {plans.tight.stats.get('descent_length', 0):.{places}f})")
    elif tight_from or pruned_from:
        notes.append(f"pruned and tight come from <b>{label(tight_from or pruned_from)}</b>")
    least = [r.stats["clearance"] for r in plans.results.values() if r.found and r.stats.get("clearance") is not None]
    notes.append(f"robot: a disc of radius <b>{radius:g}</b> (least clearance of the paths {min(least):.3g})"
                 if radius and least else f"robot: a disc of radius <b>{radius:g}</b>" if radius else "robot: a point")
    if used.get("grid"):
        notes.append(
            f"grid {used['grid'][0]} x {used['grid'][1]}, dh {used['dh']:.3g} ({html.escape(str(used.get('dh_rule', '')))}), "
            f"p {used.get('p')}, K_g {used.get('k_g', 0):.3g}, K_o {used.get('k_o', 0):.3g}, K_r {used.get('k_r', 0):.3g}"
        )
    for key in COLORS:
        r = plans.results.get(key)
        if r is not None and not r.found and r.reason:
            notes.append(f"{html.escape(LABELS[key])}: {html.escape(r.reason)}")
    return lines[0] + f"<div style='font-size:{0.8 * scale:.2f}em;line-height:1.45'>" + "<br>".join(notes) + "</div>"


def graph_text(layer) -> str:
    """One line on the visibility graph layer (a GraphLayer): what the search looked at."""
    more = " (the shortest shown)" if layer.truncated else ""
    return (f"VG search: {len(layer.nodes)} nodes inside its ellipse, {len(layer.edges)} visible bitangent "
            f"edges{more}")
