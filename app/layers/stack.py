"""A scene's layers: one of each registered kind, and what the scene does to them all alike."""

from __future__ import annotations

from collections.abc import Collection, Sequence
from typing import Any, TypeVar

from dapf_core import Plans, Scenario

from . import LayerKind
from .base import Canvas, Layer, Source

T = TypeVar("T")


class LayerStack:
    """The layers of one scene, made from `registry` (its kinds, in drawing order) on `canvas`."""

    def __init__(self, canvas: Canvas, registry: Sequence[LayerKind]):
        self.kinds = list(registry)
        self.layers: dict[str, Layer] = {kind.name: kind.make(canvas) for kind in self.kinds}

    def __getitem__(self, name: str) -> Layer:
        return self.layers[name]

    def get(self, name: str, kind: type[T]) -> T:
        """Layer `name`, which must be a `kind` (for the calls only that kind of layer has)."""
        layer = self.layers[name]
        if not isinstance(layer, kind):
            raise TypeError(f"layer {name!r} is a {type(layer).__name__}, not a {kind.__name__}")
        return layer

    def of(self, source: Source) -> list[tuple[LayerKind, Layer]]:
        return [(kind, self.layers[kind.name]) for kind in self.kinds if self.layers[kind.name].source == source]

    def visible(self, kind: LayerKind, shown: Collection[str], replaying: bool) -> bool:
        """A layer is on screen if its box is ticked (or it has none), unless it steps aside for a replay."""
        return (not kind.label or kind.name in shown) and not (replaying and self.layers[kind.name].steps_aside)

    def redraw(self, source: Source, scenario: Scenario, plans: Plans | None, shown: Collection[str]) -> list[Any]:
        """Draw every layer of `source` afresh; the nodes they had, for the caller to remove after."""
        old: list[Any] = []
        for kind, layer in self.of(source):
            old += layer.take()
            if not layer.only_when_shown or kind.name in shown:
                layer.draw(scenario, plans)
        return old

    def reheight(self, source: Source, scenario: Scenario, plans: Plans | None, shown: Collection[str]) -> list[Any]:
        """The heights changed: each layer of `source` follows in place or is drawn afresh; the
        nodes of those drawn afresh, for the caller to remove after."""
        old: list[Any] = []
        for kind, layer in self.of(source):
            if not layer.reheight():
                old += layer.take()
                if not layer.only_when_shown or kind.name in shown:
                    layer.draw(scenario, plans)
        return old

    def apply(self, shown: Collection[str], replaying: bool) -> None:
        for kind in self.kinds:
            self.layers[kind.name].set_visible(self.visible(kind, shown, replaying))

    def hide(self, source: Source) -> None:
        for _, layer in self.of(source):
            layer.set_visible(False)

    def grey(self) -> None:
        for layer in self.layers.values():
            layer.grey()

    def drawn_on_demand(self, before: Collection[str], after: Collection[str]) -> bool:
        """Whether a layer drawn only while shown was ticked or unticked between `before` and `after`."""
        return any(layer.only_when_shown and ((kind.name in before) != (kind.name in after))
                   for kind, layer in ((k, self.layers[k.name]) for k in self.kinds))

    def legend(self, plans: Plans, shown: Collection[str], figure: bool = False) -> list[str]:
        """The legend rows of the layers on screen, in the registry's order."""
        rows = []
        for kind in self.kinds:
            if self.visible(kind, shown, False):
                row = self.layers[kind.name].legend(plans, figure)
                if row is not None:
                    rows.append(row)
        return rows
