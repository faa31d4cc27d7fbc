"""The scene's layers, one module each, and the registry the rest of the app reads them from.

Adding a layer is one module here (a class following `base.Layer`, most simply a `base.Nodes`)
and one line in REGISTRY: the scene draws, shows, hides, greys and clears it with the others,
the panel gives it a box (if it has a label), `dapf shot --layers` accepts its name, the overview
lists its legend row and a replay hides it if it steps aside.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial

from dapf_core import ON_REQUEST, PLANNERS, planners_problem

from .base import Canvas, Layer
from .drawing import DrawingLayer
from .graph import GraphLayer
from .markers import MarkersLayer
from .minima import MinimaLayer
from .obstacles import ObstaclesLayer
from .path import PathLayer
from .replay import ReplayLayer
from .roadmap import RoadmapLayer
from .space import SpaceLayer
from .surface import SurfaceLayer


@dataclass(frozen=True)
class LayerKind:
    """A registered layer: its name, how a scene makes one, and its box in the panel."""

    name: str
    make: Callable[[Canvas], Layer]
    label: str = ""  # the panel box's text ("": no box, shown whenever it has something drawn)
    default: bool = True  # its box is ticked until the user says otherwise
    planner: str | None = None  # the on-request planner it shows: run only while a layer of it is shown


#: Every layer, in drawing order (the panel lists the boxes in this order too).
REGISTRY: list[LayerKind] = [
    LayerKind("obstacles", ObstaclesLayer),
    LayerKind("markers", MarkersLayer),
    LayerKind("drawing", DrawingLayer),
    LayerKind("surface", SurfaceLayer, "potential surface"),
    *(LayerKind(p.name, partial(PathLayer, key=p.name), p.label) for p in PLANNERS),
    LayerKind("space", SpaceLayer, "configuration space (obstacles grown by the robot radius)"),
    LayerKind("minima", MinimaLayer),
    *(LayerKind(p.name, partial(PathLayer, key=p.name), p.label, False, p.name) for p in ON_REQUEST),
    *(LayerKind(key, partial(RoadmapLayer, key=key, planner=name, title=f"{label} {what}"), f"{label} {what}", False, name)
      for key, name, label, what in (("prm_star_graph", "prm_star", "PRM*", "roadmap"),
                                     ("rrt_star_graph", "rrt_star", "RRT*", "tree"),
                                     ("informed_rrt_star_graph", "informed_rrt_star", "Informed RRT*", "tree"),
                                     ("voronoi_roadmap", "voronoi", "Voronoi", "roadmap"))),
    LayerKind("graph", GraphLayer, "visibility graph: nodes, bitangent edges, search ellipse", default=False),
    LayerKind("replay", ReplayLayer),
]


def toggles() -> tuple[str, ...]:
    """The names of the layers the user can show or hide, in the panel's order."""
    return tuple(kind.name for kind in REGISTRY if kind.label)


def default_toggles() -> tuple[str, ...]:
    return tuple(kind.name for kind in REGISTRY if kind.label and kind.default)


def labels() -> dict[str, str]:
    """Each registered layer's box text, by name."""
    return {kind.name: kind.label for kind in REGISTRY if kind.label}


def planners_of(names: Sequence[str]) -> tuple[str, ...]:
    """The on-request planners the layers `names` show (each runs while one of its layers is shown)."""
    return tuple(dict.fromkeys(kind.planner for kind in REGISTRY if kind.planner and kind.name in names))


def unavailable() -> dict[str, str]:
    """The layers that cannot be shown here, by name: why (their planner's extra is missing, and how to install it)."""
    problems = {name: planners_problem((name,)) for name in dict.fromkeys(k.planner for k in REGISTRY if k.planner)}
    return {kind.name: problem for kind in REGISTRY if kind.planner and (problem := problems[kind.planner])}


def check(names: Sequence[str]) -> list[str]:
    """`names` if each is a layer the user can show, else ValueError naming the unknown and the known
    ones, or the first whose planner's extra is missing and how to install it."""
    known = toggles()
    unknown = sorted(set(names) - set(known))
    if unknown:
        raise ValueError(f"layers: unknown {', '.join(unknown)} (known: {', '.join(known)})")
    missing = unavailable()
    for name in names:
        if name in missing:  # e.g. "layers: rrt_star_graph: rrt_star: this needs the sampling extra ..."
            raise ValueError(f"layers: {name}: {missing[name]}")
    return list(names)
