"""What the app looks like, in one place: colours, labels, camera presets, legend and stats text.

Pure functions of plain data (no viser), so the panel, the scene and `dapf shot` agree.
"""

from __future__ import annotations

import html
from collections.abc import Callable

import numpy as np

from dapf_core.params import PRUNING_OPTIONS, Pruning
from dapf_core.planners import PLANNERS

from .surface import colormap, legend_stops

SURFACE_HEIGHT = 2.0  # scene units the potential surface spans, bottom to top
COLORS: dict[str, tuple[int, int, int]] = {p.name: p.color for p in PLANNERS}
LABELS: dict[str, str] = {p.name: p.label for p in PLANNERS}
GREY = (120, 120, 120)
START_COLOR, GOAL_COLOR = (40, 220, 90), (250, 60, 200)
OBSTACLE_COLOR, SELECTED_COLOR = (90, 90, 100), (235, 200, 60)
MINIMUM_COLOR = (255, 230, 0)
ROBOT_COLOR = (255, 255, 255)
PRUNING_LABELS: dict[Pruning, str] = {
    "tight": "prune + tighten", "pruned": "prune (paper, Fig. 4)", "none": "none (raw only)",
}
assert set(PRUNING_LABELS) == set(PRUNING_OPTIONS)
DESCENT_LABELS = {"start": "the start's descent", "goal": "the goal's descent", "both": "both descents, joined"}
LAYERS: tuple[str, ...] = ("surface", *COLORS)

Vec3 = tuple[float, float, float]
#: name -> (scene width, scene height) -> (look_at, camera position)
CAMERA_PRESETS: dict[str, Callable[[float, float], tuple[Vec3, Vec3]]] = {
    "oblique": lambda w, h: ((w / 2, h * 0.47, 0.8), (w / 2, -h * 0.32, max(w, h) * 0.78)),
    "top": lambda w, h: ((w / 2, h / 2, 0.8), (w / 2, h * 0.42, max(w, h) * 0.95)),  # a slight tilt: up stays +z
    "side": lambda w, h: ((w / 2, h / 2, 0.8), (-w * 0.2, -h * 0.25, max(w, h) * 0.42)),
}


def check_camera(preset: str) -> str:
    """`preset` if it names a camera preset, else ValueError naming the known ones."""
    if preset not in CAMERA_PRESETS:
        raise ValueError(f"camera: unknown preset {preset!r} (known: {', '.join(CAMERA_PRESETS)})")
    return preset


def check_layers(names: list[str] | tuple[str, ...]) -> list[str]:
    """`names` if each is a layer, else ValueError naming the unknown and the known ones."""
    unknown = sorted(set(names) - set(LAYERS))
    if unknown:
        raise ValueError(f"layers: unknown {', '.join(unknown)} (known: {', '.join(LAYERS)})")
    return list(names)


def legend_html(low: float | None = None, high: float | None = None, paths: bool = True) -> str:
    """The colour ramp of the surface (with its potential range) and the path colours, as HTML."""
    stops = ", ".join(f"rgb{tuple(int(c) for c in colormap(np.array([t]))[0])} {t * 100:.0f}%" for t in legend_stops())
    span = f"{low:.3g} … {high:.3g}" if low is not None and high is not None else "low … high"
    swatches = " ".join(
        f"<span style='white-space:nowrap'><span style='color:rgb{c};text-shadow:0 0 1px #000'>&#9632;</span> "
        f"{html.escape(LABELS[k])}</span>"
        for k, c in COLORS.items()
    ) if paths else ""
    return (
        "<div style='font-size:0.8em;line-height:1.5'>"
        f"<div>potential V<sub>total</sub> ({span}; the top 10% clipped)</div>"
        f"<div style='height:10px;border-radius:3px;background:linear-gradient(to right, {stops})'></div>"
        f"<div style='margin-top:4px'>{swatches}</div>"
        f"<div><span style='color:rgb{MINIMUM_COLOR}'>&#9679;</span> local minimum escaped "
        f"<span style='color:rgb{START_COLOR}'>&#9679;</span> start "
        f"<span style='color:rgb{GOAL_COLOR}'>&#9679;</span> goal</div></div>"
    )


def stats_markdown(plans) -> str:
    """The stats box: per planner found, length, ratio to VG, time, local minima; the values used."""
    vg = plans.vg.length if plans.vg.found else None
    lines = ["| planner | found | length | / VG | ms |", "|---|---|---|---|---|"]
    for key in COLORS:
        r = plans[key]
        ratio = f"{r.length / vg:.4f}" if r.found and vg else "-"
        length = f"{r.length:.1f}" if r.found else "-"
        lines.append(f"| {LABELS[key]} | {'yes' if r.found else 'no'} | {length} | {ratio} | {r.seconds * 1000:.1f} |")
    minima = plans.dapf.stats.get("local_minima", 0)
    lines.append(f"\nlocal minima escaped: **{minima}**")
    source = plans.tight.stats.get("descent_from") or plans.pruned.stats.get("descent_from")
    if source:
        lines.append(f"\npruned and tight come from **{DESCENT_LABELS.get(source, source)}**")
    used = plans.dapf.stats.get("params") or (plans.field.used if plans.field is not None else {})
    if used.get("grid"):
        lines.append(
            f"\ngrid {used['grid'][0]} x {used['grid'][1]}, dh {used['dh']:.3g} ({used.get('dh_rule', '')}), "
            f"p {used.get('p')}, K_g {used.get('k_g', 0):.3g}, K_o {used.get('k_o', 0):.3g}, K_r {used.get('k_r', 0):.3g}"
        )
    for key in COLORS:
        r = plans[key]
        if not r.found and r.reason:
            lines.append(f"\n{LABELS[key]}: {r.reason}")
    return "\n".join(lines)
