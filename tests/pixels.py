"""Reading screenshots: decode, match a layer's colour by hue, distances to a projected polyline."""

import io

import numpy as np

HUE_TOLERANCE = 12.0  # degrees


def pixels(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def shot(page, session, view, layers, camera="top"):
    """A figure shot of `layers` from `camera`, panel and overlays hidden, as an RGB array."""
    from dapf.screenshot import decorate, settled_screenshot, wait_planned

    view.show_layers(layers)
    view.scene.show_handles(False)
    view.scene.camera.keep_clear(0)  # the figure hides the panel and the overview: the scene may use the whole canvas
    view.scene.frame_camera(camera)
    wait_planned(session)
    decorate(page, session, view, panel=False, right=False)  # the scene uses the whole canvas: legend top left
    img = pixels(settled_screenshot(page))
    # Blank the legend overlay: its colour swatches are not the scene.
    x, y, w, h = page.evaluate("() => { const r = document.getElementById('dapf-overlay').getBoundingClientRect();"
                               " return [r.x, r.y, r.width, r.height]; }")
    img[int(y): int(y + h) + 2, int(x): int(x + w) + 2] = 255
    img[-80:, :80] = 255  # and viser's orientation axes in the corner
    return img


def hue_sat_val(img):
    """HSV of an RGB image (hue in degrees)."""
    rgb = img.astype(float) / 255.0
    mx, mn = rgb.max(axis=2), rgb.min(axis=2)
    delta = np.where(mx > mn, mx - mn, 1.0)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    hue = np.where(mx == r, (g - b) / delta % 6, np.where(mx == g, (b - r) / delta + 2, (r - g) / delta + 4)) * 60
    sat = np.where(mx > 0, (mx - mn) / np.maximum(mx, 1e-9), 0)
    return hue, sat, mx


def colour_mask(img, rgb, hue_tolerance=HUE_TOLERANCE):
    """Pixels of a layer's colour: tone mapping lightens it but keeps its hue, so match by hue."""
    hue, sat, val = hue_sat_val(img)
    want, _, _ = hue_sat_val(np.array([[rgb]]))
    diff = np.abs((hue - want[0, 0] + 180) % 360 - 180)
    return (diff < hue_tolerance) & (sat > 0.35) & (val > 0.35)


def distance_to_polyline(points, poly):
    """Distance (pixels) of each point to a polyline."""
    a, b = poly[:-1], poly[1:]
    ab = b - a
    ap = points[:, None, :] - a[None]
    t = np.clip((ap * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-12), 0, 1)
    closest = a[None] + t[..., None] * ab[None]
    return np.linalg.norm(points[:, None, :] - closest, axis=2).min(axis=1)


def project_to_pixels(camera, points, width: int, height: int):
    """Pixel coordinates of world points as the client's perspective camera sees them.

    `camera` is a viser CameraHandle (position, look_at, up_direction, fov = vertical field of
    view in radians); the canvas fills the page. Points behind the camera come back as NaN.
    """
    from dapf.world import project

    return project(points, camera.position, camera.look_at, camera.up_direction, float(camera.fov), width, height)
