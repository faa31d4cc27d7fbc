"""Scenario <-> scene coordinates and pointer rays, as pure functions.

The scene draws a scenario in scene units: the bounds' lower-left corner at the origin and the
longer side 10 units long, so every scenario, whatever its units, fills the same view.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

Bounds = tuple[float, float, float, float]


def world_scale(bounds: Bounds) -> float:
    """Scene units per scenario unit: the longer side of the bounds becomes 10 scene units."""
    return 10.0 / max(bounds[2] - bounds[0], bounds[3] - bounds[1])


def scene_size(bounds: Bounds) -> tuple[float, float]:
    """(width, height) of the bounds in scene units."""
    s = world_scale(bounds)
    return (bounds[2] - bounds[0]) * s, (bounds[3] - bounds[1]) * s


def to_scene(bounds: Bounds, points) -> np.ndarray:
    """(n, 2) scenario points -> (n, 2) scene x, y."""
    return (np.asarray(points, dtype=float).reshape(-1, 2) - [bounds[0], bounds[1]]) * world_scale(bounds)


def to_scenario(bounds: Bounds, scene_xy) -> np.ndarray:
    """A scene point (x, y[, z]) -> its scenario (x, y)."""
    return np.asarray(scene_xy, dtype=float)[:2] / world_scale(bounds) + [bounds[0], bounds[1]]


def ray_plane(origin, direction, z: float) -> np.ndarray | None:
    """Where the ray origin + t direction (t > 0) meets the horizontal plane at height z, if it does."""
    origin, direction = np.asarray(origin, dtype=float), np.asarray(direction, dtype=float)
    if abs(direction[2]) < 1e-12:
        return None
    t = (z - origin[2]) / direction[2]
    return origin + t * direction if t > 0 else None


def bilinear(xs: np.ndarray, ys: np.ndarray, z: np.ndarray, points) -> np.ndarray:
    """Heights z[i, j] over nodes (xs[j], ys[i]) interpolated bilinearly at (n, 2) points, clamped to
    the grid; one node along an axis (or none) gives its single height (0 without any)."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(xs) < 2 or len(ys) < 2:
        return np.full(len(points), float(z.flat[0]) if z.size else 0.0)
    j = np.clip(np.searchsorted(xs, points[:, 0]) - 1, 0, len(xs) - 2)
    i = np.clip(np.searchsorted(ys, points[:, 1]) - 1, 0, len(ys) - 2)
    fx = np.clip((points[:, 0] - xs[j]) / (xs[j + 1] - xs[j]), 0, 1)
    fy = np.clip((points[:, 1] - ys[i]) / (ys[i + 1] - ys[i]), 0, 1)
    top = z[i, j] * (1 - fx) + z[i, j + 1] * fx
    bottom = z[i + 1, j] * (1 - fx) + z[i + 1, j + 1] * fx
    return top * (1 - fy) + bottom * fy


def ray_heightfield(origin, direction, xs: np.ndarray, ys: np.ndarray, z: np.ndarray) -> np.ndarray | None:
    """The first point where a ray meets the height field z[i, j] over scene (xs[j], ys[i]) (bilinear
    between nodes), or None when it misses. The ray is marched at a quarter of the grid spacing and
    the crossing refined by bisection, so the hit lies on the surface the user sees."""
    origin, direction = np.asarray(origin, dtype=float), np.asarray(direction, dtype=float)
    if not np.any(direction):
        return None
    direction = direction / np.linalg.norm(direction)
    # The part of the ray above the grid's footprint (slab test on x and y).
    t0, t1 = 0.0, np.inf
    for axis, (lo, hi) in enumerate(((xs[0], xs[-1]), (ys[0], ys[-1]))):
        if abs(direction[axis]) < 1e-15:
            if not lo <= origin[axis] <= hi:
                return None
            continue
        ta, tb = sorted(((lo - origin[axis]) / direction[axis], (hi - origin[axis]) / direction[axis]))
        t0, t1 = max(t0, ta), min(t1, tb)
    # ... and above the sheet's lowest point: beyond it the ray cannot meet the sheet.
    if direction[2] < 0:
        t1 = min(t1, (origin[2] - float(z.min())) / -direction[2] + 1e-9)
    elif origin[2] > float(z.max()):
        return None
    if not t0 <= t1 or not np.isfinite(t1):
        return None

    def height(t: np.ndarray) -> np.ndarray:
        p = origin[None, :] + np.asarray(t, dtype=float).reshape(-1)[:, None] * direction[None, :]
        return p[:, 2] - bilinear(xs, ys, z, p[:, :2])  # > 0: the ray is above the surface

    step = min(float(np.diff(xs).min()), float(np.diff(ys).min())) / 4
    ts = np.arange(t0, t1 + step, step)
    ts[-1] = min(ts[-1], t1)
    gap = height(ts)
    below = np.flatnonzero(gap <= 0)
    if not len(below):
        return None
    k = int(below[0])
    if k == 0:
        return origin + ts[0] * direction if gap[0] == 0 or t0 > 0 else None  # starts under the sheet
    lo_t, hi_t = float(ts[k - 1]), float(ts[k])
    for _ in range(40):
        mid = (lo_t + hi_t) / 2
        if height(np.array([mid]))[0] > 0:
            lo_t = mid
        else:
            hi_t = mid
    return origin + hi_t * direction


def camera_basis(position, look_at, up) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(position, forward, right, up) unit axes of a camera at `position` looking at `look_at`."""
    pos = np.asarray(position, dtype=float)
    forward = np.asarray(look_at, dtype=float) - pos
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, np.asarray(up, dtype=float))
    right /= np.linalg.norm(right)
    true_up = np.cross(right, forward)
    return pos, forward, right, true_up


def project(points, position, look_at, up, fov: float, width: float, height: float) -> np.ndarray:
    """Pixel coordinates of scene points seen by a perspective camera (vertical field of view
    `fov` in radians, the canvas `width` x `height`); points behind the camera are NaN."""
    pos, forward, right, true_up = camera_basis(position, look_at, up)
    d = np.asarray(points, dtype=float).reshape(-1, 3) - pos
    depth = d @ forward
    t = np.tan(fov / 2)
    with np.errstate(divide="ignore", invalid="ignore"):
        nx = (d @ right) / (depth * t * width / height)
        ny = (d @ true_up) / (depth * t)
    px = np.column_stack([(nx + 1) / 2 * width, (1 - ny) / 2 * height])
    px[depth <= 0] = np.nan
    return px


@dataclass(frozen=True)
class CameraView:
    """A perspective camera as sent to a canvas of `width` x `height` pixels (vertical `fov` in radians)."""

    position: tuple[float, float, float]
    look_at: tuple[float, float, float]
    up: tuple[float, float, float]
    fov: float
    width: int
    height: int

    def project(self, points) -> np.ndarray:
        """(n, 2) pixel coordinates of scene points (NaN behind the camera)."""
        return project(points, self.position, self.look_at, self.up, self.fov, self.width, self.height)

    def shifted(self, point, pixels) -> np.ndarray:
        """The scene point seen `pixels` (dx right, dy down) from `point`, at the same depth."""
        pos, forward, right, true_up = camera_basis(self.position, self.look_at, self.up)
        point = np.asarray(point, dtype=float)
        per_pixel = 2 * float((point - pos) @ forward) * np.tan(self.fov / 2) / self.height
        return point + (right * pixels[0] - true_up * pixels[1]) * per_pixel


def fit_camera(corners, view_from, fov: float, width: float, height: float, area=None, margin: float = 0.06,
               up=(0.0, 0.0, 1.0)) -> tuple[np.ndarray, np.ndarray]:
    """(look_at, position) of a camera looking from direction `view_from` (towards the camera) that
    shows every corner, centred, inside `area` (left, top, right, bottom) of the `width` x `height`
    canvas (default: all of it; the part no window covers), with `margin` (a fraction of the area's
    size) around it. Any pixel unit will do, as long as the canvas and the area share it."""
    corners = np.asarray(corners, dtype=float).reshape(-1, 3)
    x0, y0, x1, y1 = area if area is not None else (0.0, 0.0, width, height)
    visible_w, visible_h = max(16.0, x1 - x0), max(16.0, y1 - y0)
    back = np.asarray(view_from, dtype=float)
    back /= np.linalg.norm(back)
    target = corners.mean(axis=0)
    size = float(np.linalg.norm(corners.max(axis=0) - corners.min(axis=0))) or 1.0

    forward = -back
    right = np.cross(forward, np.asarray(up, dtype=float))
    right /= np.linalg.norm(right)
    true_up = np.cross(right, forward)
    t = np.tan(fov / 2)

    def bbox(look: np.ndarray, distance: float) -> tuple[np.ndarray, np.ndarray]:
        """`project` of the corners from look + back * distance, with the one basis all these share."""
        d = corners - (look + back * distance)
        depth = d @ forward
        if not (depth > 0).all():  # a corner behind the camera: nothing fits
            return np.full(2, -np.inf), np.full(2, np.inf)
        px = np.column_stack([((d @ right) / (depth * t * width / height) + 1) / 2 * width,
                              (1 - (d @ true_up) / (depth * t)) / 2 * height])
        return px.min(axis=0), px.max(axis=0)
    look, distance = target.copy(), size
    for _ in range(4):  # fit the distance, then centre; the shift changes the perspective a little: again
        lo_d, hi_d = size * 0.05, size * 200.0
        for _ in range(50):  # the nearest distance whose view of the corners fits the visible area
            d = (lo_d * hi_d) ** 0.5
            low, high = bbox(look, d)
            fits = high[0] - low[0] <= visible_w * (1 - 2 * margin) and high[1] - low[1] <= visible_h * (1 - 2 * margin)
            lo_d, hi_d = (lo_d, d) if fits else (d, hi_d)
        distance = hi_d
        for _ in range(3):  # shift sideways and up or down so the corners are centred in the visible area
            low, high = bbox(look, distance)
            centre = (low + high) / 2
            per_pixel = 2 * np.tan(fov / 2) * distance / height  # scene units per pixel at the target's depth
            look = look + right * (centre[0] - (x0 + x1) / 2) * per_pixel - true_up * (centre[1] - (y0 + y1) / 2) * per_pixel
    return look, look + back * distance


def screen_ray(position, look_at, up, fov: float, aspect: float, u: float, v: float) -> np.ndarray:
    """The direction of the ray through the canvas point (u, v) (0 to 1, from the top left), the
    inverse of `project` for a camera at `position` (vertical field of view `fov`, width / height `aspect`)."""
    pos, forward, right, true_up = camera_basis(position, look_at, up)
    t = np.tan(fov / 2)
    return forward + (2 * u - 1) * t * aspect * right + (1 - 2 * v) * t * true_up
