"""Where the floating windows lie over the canvas, as the page measures them, and the part they leave free.

viser reports its canvas in rendering pixels: CSS pixels times the device pixel ratio, times the
factor (0.75 to 1) by which viser lowers it on slow frames. The control panel, the overview and
the caption are laid out in CSS pixels, their heights by the text they hold; only the page knows
both. `measure` has the page write its canvas's CSS size and every floating window's rectangle to
its localStorage under a one-off key and reads them back, so the framing works in CSS pixels.
"""

from __future__ import annotations

import json
import time
import uuid
from dataclasses import dataclass

import viser

from .vhook import run_javascript

Rect = tuple[float, float, float, float]  # (left, top, right, bottom) in CSS pixels from the canvas's top left
STORAGE_PREFIX = "viser-user:"  # viser's namespace for the keys its local_storage API reads (MessageHandler.tsx)

MEASURE_JS = """
const key = %(key)s;
setTimeout(() => {  // after the messages applied with this one: the windows they placed are laid out
  const canvas = document.querySelector('canvas[data-engine]');
  if (canvas === null) return;
  const c = canvas.getBoundingClientRect();
  const covers = [];
  for (const win of document.querySelectorAll('[data-floating-window]')) {
    const r = win.getBoundingClientRect();
    if (r.width >= 1 && r.height >= 1 && getComputedStyle(win).visibility !== 'hidden')
      covers.push([r.left - c.left, r.top - c.top, r.right - c.left, r.bottom - c.top]);
  }
  try {
    for (const old of Object.keys(localStorage)) {  // answers nobody read (their server gave up) go after a minute
      if (!old.startsWith(%(family)s)) continue;
      let time = 0;
      try { time = JSON.parse(localStorage.getItem(old)).time || 0; } catch (e) {}
      if (Date.now() - time > 60000) localStorage.removeItem(old);
    }
    localStorage.setItem(key, JSON.stringify({width: c.width, height: c.height, covers: covers, time: Date.now()}));
  } catch (e) {}
}, 0);
"""


@dataclass(frozen=True)
class Layout:
    """The canvas's CSS size and the rectangles the floating windows cover on it."""

    width: float
    height: float
    covers: tuple[Rect, ...]


def measure(client: viser.ClientHandle, timeout: float = 3.0) -> Layout | None:
    """The page's layout as it stands once the messages sent so far are applied; None when the page
    does not answer within `timeout` seconds (a page that is gone or stalled). The page applies
    messages at its next frame: this takes two of its frames (the request; the answer)."""
    key = f"dapf-layout-{uuid.uuid4().hex}"
    run_javascript(client, MEASURE_JS % {"key": json.dumps(STORAGE_PREFIX + key),
                                         "family": json.dumps(STORAGE_PREFIX + "dapf-layout-")})
    deadline = time.monotonic() + timeout
    try:
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                return None
            value = client.local_storage.get_item(key, timeout=left)
            if value is not None:
                client.local_storage.remove_item(key)
                return parse_layout(value)
    except (RuntimeError, TimeoutError):  # gone, or localStorage refused
        return None


def parse_layout(text: str) -> Layout | None:
    """The page's JSON answer as a Layout (None when it is not one)."""
    try:
        data = json.loads(text)
        width, height = float(data["width"]), float(data["height"])
        covers = tuple(tuple(float(v) for v in r[:4]) for r in data["covers"])
    except (ValueError, KeyError, TypeError):
        return None
    return Layout(width, height, covers) if width >= 1 and height >= 1 else None  # type: ignore[arg-type]


def free_area(width: float, height: float, covers, aspect: float) -> Rect:
    """The rectangle of a `width` x `height` canvas clear of every cover in which a picture of
    width / height `aspect` can be drawn largest (the whole canvas when nothing is clear)."""
    clipped = [(max(0.0, a), max(0.0, b), min(width, c), min(height, d)) for a, b, c, d in covers]
    clipped = [r for r in clipped if r[2] > r[0] and r[3] > r[1]]
    xs = sorted({0.0, width, *(v for r in clipped for v in (r[0], r[2]))})
    ys = sorted({0.0, height, *(v for r in clipped for v in (r[1], r[3]))})
    best, best_scale = (0.0, 0.0, width, height), 0.0
    for i, x0 in enumerate(xs):
        for x1 in xs[i + 1:]:
            for j, y0 in enumerate(ys):
                for y1 in ys[j + 1:]:
                    scale = min((x1 - x0) / aspect, y1 - y0)
                    if scale <= best_scale:
                        continue
                    if any(a < x1 and c > x0 and b < y1 and d > y0 for a, b, c, d in clipped):
                        continue
                    best, best_scale = (x0, y0, x1, y1), scale
    return best
