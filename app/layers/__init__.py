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

from dapf_core import PLANNERS

from .base import Canvas, Layer
from .drawing import DrawingLayer
from .graph import GraphLayer
from .markers import MarkersLayer
from .minima import MinimaLayer
from .obstacles import ObstaclesLayer
from .path import PathLayer
from .replay import ReplayLayer
from .surface import SurfaceLayer


@dataclass(frozen=True)
class LayerKind:
    """A registered layer: its name, how a scene makes one, and its box in the panel."""

    name: str
    make: Callable[[Canvas], Layer]
    label: str = ""  # the panel box's text ("": no box, shown whenever it has something drawn)
    default: bool = True  # its box is ticked until the user says otherwise


#: Every layer, in drawing order (the panel lists the boxes in this order too).
REGISTRY: list[LayerKind] = [
    LayerKind("obstacles", ObstaclesLayer),
    LayerKind("markers", MarkersLayer),
    LayerKind("drawing", DrawingLayer),
    LayerKind("surface", SurfaceLayer, "potential surface"),
    *(LayerKind(p.name, partial(PathLayer, key=p.name), p.label) for p in PLANNERS),
    LayerKind("minima", MinimaLayer),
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


def check(names: Sequence[str]) -> list[str]:
    """`names` if each is a layer the user can show, else ValueError naming the unknown and the known ones."""
    known = toggles()
    unknown = sorted(set(names) - set(known))
    if unknown:
        raise ValueError(f"layers: unknown {', '.join(unknown)} (known: {', '.join(known)})")
    return list(names)
