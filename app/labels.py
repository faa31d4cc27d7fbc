"""Where labels go on screen: each beside its point, clear of the labels placed before it and of
every key point (a marker), so coinciding points (a minimum's spill and the goal's descent's
spill at one node) still get readable labels. Pure functions on pixel coordinates.

A label's box is estimated from its text the way viser lays out a screen-size label: a 12 CSS px
em at font_screen_scale 1, one line, padded by a fifth of the line height.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

EM_PIXELS = 12.0  # viser's screen-mode label em at font_screen_scale 1 (CSS pixels, any canvas size)
CHAR_EMS = 0.62  # a character's advance, generously (the sans-serif's widest average)
LINE_EMS = 1.5  # the line with its background's padding
GAP = 4.0  # pixels kept between two labels, and between a label and a key point's disc
KEY_RADIUS = 10.0  # pixels round a key point that no label covers
RINGS = 12  # distances tried outwards before a label takes its first place anyway
#: Directions (x right, y down) a label may sit in from its point, in the order tried by default.
DIRECTIONS = ((1, -1), (-1, -1), (1, 1), (-1, 1), (0, -1), (0, 1), (1, 0), (-1, 0))


def label_size(text: str, scale: float) -> tuple[float, float]:
    """(width, height) in pixels of a one-line label of `text` at font_screen_scale `scale`."""
    em = EM_PIXELS * scale
    return len(text) * CHAR_EMS * em + 0.3 * em, LINE_EMS * em


def boxes_overlap(a, b, gap: float = 0.0) -> bool:
    """Two (x0, y0, x1, y1) boxes overlap (or come nearer than `gap`)."""
    return a[0] < b[2] + gap and b[0] < a[2] + gap and a[1] < b[3] + gap and b[1] < a[3] + gap


def box_distance(box, point) -> float:
    """Pixels from `point` to the nearest point of `box` (0 inside it)."""
    dx = max(box[0] - point[0], 0.0, point[0] - box[2])
    dy = max(box[1] - point[1], 0.0, point[1] - box[3])
    return float(np.hypot(dx, dy))


def _candidate(point, size, direction, distance: float) -> tuple[float, float, float, float]:
    """The box of `size` beside `point`: its nearest edge or corner `distance` away in `direction`."""
    (x, y), (w, h), (dx, dy) = point, size, direction
    cx = x + dx * (w / 2 + distance) if dx else x
    cy = y + dy * (h / 2 + distance) if dy else y
    if dx and dy:  # a corner: the nearest corner is `distance` away along each axis
        cx, cy = x + dx * (w / 2 + distance * 0.7071), y + dy * (h / 2 + distance * 0.7071)
    return cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2


def place_labels(points, sizes, keys=(), fixed: Sequence = (), preferred: Sequence[int] | None = None,
                 key_radius: float = KEY_RADIUS, gap: float = GAP) -> list[tuple[float, float, float, float]]:
    """A box (x0, y0, x1, y1) per label, placed in order: label i beside points[i] (pixels), of
    sizes[i] (width, height), overlapping no box placed before it nor the `fixed` boxes (other
    labels already on screen), and more than `key_radius` from every key point (`keys`, its own
    point among them). `preferred[i]` indexes DIRECTIONS: where label i is tried first. Rings
    further out are tried until one fits; after RINGS the first place is taken."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    keys = np.asarray(keys, dtype=float).reshape(-1, 2)
    every_key = np.vstack([keys, points])
    placed: list[tuple[float, float, float, float]] = [tuple(map(float, b)) for b in fixed]  # type: ignore[misc]
    out = []
    for i, (p, size) in enumerate(zip(points, sizes)):
        first = preferred[i] if preferred is not None else 0
        order = [DIRECTIONS[(first + k) % len(DIRECTIONS)] for k in range(len(DIRECTIONS))]
        step = max(float(size[1]) * 0.6, 4.0)
        chosen = None
        for ring in range(RINGS):
            distance = key_radius + gap + ring * step
            for direction in order:
                box = _candidate(p, size, direction, distance)
                if any(boxes_overlap(box, other, gap) for other in placed):
                    continue
                if any(box_distance(box, k) <= key_radius for k in every_key):
                    continue
                chosen = box
                break
            if chosen is not None:
                break
        if chosen is None:
            chosen = _candidate(p, size, order[0], key_radius + gap)
        placed.append(chosen)
        out.append(chosen)
    return out
