"""A lesson step's caption, large on the canvas: a floating panel along its bottom edge."""

from __future__ import annotations

import html

import viser

CAPTION_WIDTH = 720  # CSS pixels at normal text size (wider in presentation mode)
CAPTION_EM = 1.35  # its text size relative to the page's, at normal text size


class Caption:
    """The caption panel of one tab, hidden until a lesson shows a step."""

    def __init__(self, gui: viser.GuiApi):
        self.panel = gui.add_panel(visible=False)
        with self.panel.add_tab("Lesson"):
            self.text = gui.add_html("")
        self.scale = 1.0  # presentation mode's text scale
        self.shown: str | None = None  # the caption on screen (None: hidden)
        self._counter = ""
        self.max_width: int | None = None  # CSS pixels it may take (clear of the control panel; None: any)
        self._placed_at: tuple[float, int] | None = None  # the text scale and width it was last placed at

    def show(self, caption: str | None, counter: str = "") -> None:
        """Show `caption` with its step counter ("3 / 8"); None hides the panel."""
        self.shown, self._counter = caption, counter
        if caption is None:
            self.panel.visible = False
            self.text.content = ""
            return
        self.text.content = (
            f"<div data-dapf-caption='{html.escape(counter)}' style='font-size:{CAPTION_EM * self.scale:.2f}em;"
            f"line-height:1.35'>{html.escape(caption)}"
            f"<span style='float:right;opacity:0.6;font-size:0.75em'>{html.escape(counter)}</span></div>")
        width = int(CAPTION_WIDTH * min(self.scale, 1.5))
        if self.max_width is not None:
            width = min(width, self.max_width)
        if self._placed_at != (self.scale, width):  # placed once per size: placing it again re-measures it
            self._placed_at = (self.scale, width)   # mid-update (a collapsed strip)
            self.panel.float(x=12, y=-12, width=width)
        self.panel.visible = True

    def rescale(self, scale: float) -> None:
        """Presentation mode on or off: the caption on screen at the new size."""
        self.scale = scale
        if self.shown is not None:
            self.show(self.shown, self._counter)
