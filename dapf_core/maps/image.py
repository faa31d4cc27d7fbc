"""PGM (P5, P2) and PNG images read and written by hand, and plain images as occupancy grids.

Parsing is here rather than through Pillow so that reading a map needs no optional extra: PGM
is a text header and a raster; PNG is zlib-compressed rows with a per-row filter (undone by
`_unfilter`, compiled). Every problem is one MapError line naming the file.
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np
from numba import njit

from .grid import MapError, OccupancyGrid, check_size, read_bytes

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_CHANNELS = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}  # PNG colour type -> samples per pixel


def read_pgm_bytes(data: bytes, source: str) -> tuple[np.ndarray, int]:
    """(pixels uint16 (H, W), maxval) of a P5 or P2 PGM; row 0 is the top of the image."""
    if data[:2] not in (b"P5", b"P2"):
        raise MapError(source, f"not a PGM image (magic {data[:2]!r}, expected b'P5' or b'P2')")
    fields: list[int] = []
    pos = 2
    while len(fields) < 3:
        while pos < len(data) and (data[pos:pos + 1].isspace() or data[pos:pos + 1] == b"#"):
            if data[pos:pos + 1] == b"#":
                end = data.find(b"\n", pos)
                pos = len(data) if end < 0 else end
            pos += 1
        start = pos
        while pos < len(data) and data[pos:pos + 1].isdigit():
            pos += 1
        if start == pos:
            raise MapError(source, "truncated or malformed PGM header (expected width, height and maxval)")
        if pos - start > 9:
            raise MapError(source, f"PGM header number {data[start:start + 12]!r}... is too large")
        fields.append(int(data[start:pos]))
    width, height, maxval = fields
    check_size(source, width, height)
    if not 0 < maxval < 65536:
        raise MapError(source, f"PGM maxval must be 1..65535, got {maxval}")
    if pos >= len(data) or not data[pos:pos + 1].isspace():
        raise MapError(source, "truncated PGM: no raster after the header")
    raster = data[pos + 1:]
    count = width * height
    if data[:2] == b"P2":
        try:
            values = np.array(raster.split(), dtype=np.int64)
        except (ValueError, OverflowError):
            raise MapError(source, "P2 raster holds something that is not a number") from None
        if len(values) != count:
            raise MapError(source, f"{'truncated PGM: ' if len(values) < count else ''}{width} x {height} = {count} "
                                   f"pixels but the raster has {len(values)}")
        if len(values) and (values.min() < 0 or values.max() > maxval):
            raise MapError(source, f"a pixel value lies outside 0..{maxval}")
        return values.reshape(height, width).astype(np.uint16), maxval
    size = 2 if maxval > 255 else 1
    if len(raster) != count * size:
        raise MapError(source, f"{'truncated PGM: ' if len(raster) < count * size else ''}{width} x {height} = {count} "
                               f"pixels need {count * size} bytes but the raster has {len(raster)}")
    pixels = np.frombuffer(raster, dtype=">u2" if size == 2 else np.uint8).reshape(height, width)
    if pixels.max(initial=0) > maxval:
        raise MapError(source, f"a pixel value lies outside 0..{maxval}")
    return pixels.astype(np.uint16), maxval


def write_pgm(path, pixels: np.ndarray, ascii: bool = False) -> None:
    """Write 8-bit pixels (H, W) as a P5 (or P2) PGM; row 0 is the top."""
    pixels = np.asarray(pixels, np.uint8)
    h, w = pixels.shape
    if ascii:
        rows = "\n".join(" ".join(map(str, row)) for row in pixels.tolist())
        Path(path).write_bytes(f"P2\n{w} {h}\n255\n{rows}\n".encode())
    else:
        Path(path).write_bytes(f"P5\n{w} {h}\n255\n".encode() + pixels.tobytes())


@njit(cache=True, nogil=True)
def _unfilter(raw, height, stride, bpp):
    """PNG rows (filter byte + stride bytes each) to the (height, stride) unfiltered bytes."""
    out = np.zeros((height, stride), np.uint8)
    for r in range(height):
        ftype = raw[r * (stride + 1)]
        base = r * (stride + 1) + 1
        for c in range(stride):
            x = np.int32(raw[base + c])
            a = np.int32(out[r, c - bpp]) if c >= bpp else 0
            b = np.int32(out[r - 1, c]) if r > 0 else 0
            cc = np.int32(out[r - 1, c - bpp]) if (r > 0 and c >= bpp) else 0
            if ftype == 1:
                x += a
            elif ftype == 2:
                x += b
            elif ftype == 3:
                x += (a + b) // 2
            elif ftype == 4:
                p = a + b - cc
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - cc)
                x += a if (pa <= pb and pa <= pc) else (b if pb <= pc else cc)
            elif ftype != 0:
                return out, r + 1
            out[r, c] = x & 255
    return out, 0


def read_png_bytes(data: bytes, source: str) -> tuple[np.ndarray, np.ndarray | None, int]:
    """(grey levels (H, W), alpha (H, W) or None, maxval) of a PNG; colour is averaged."""
    if data[:8] != PNG_SIGNATURE:
        raise MapError(source, "not a PNG image (wrong signature)")
    pos, header, palette, idat = 8, None, None, []
    while True:
        if pos + 8 > len(data):
            raise MapError(source, "truncated PNG (no IEND chunk)")
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if len(body) < length or pos + 12 + length > len(data):
            raise MapError(source, f"truncated PNG ({kind.decode('latin-1')} chunk cut short)")
        if zlib.crc32(kind + body) != struct.unpack(">I", data[pos + 8 + length:pos + 12 + length])[0]:
            raise MapError(source, f"corrupt PNG ({kind.decode('latin-1')} chunk fails its CRC)")
        pos += 12 + length
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body[:13])
            check_size(source, header[0], header[1])
        elif kind == b"PLTE":
            palette = np.frombuffer(body, np.uint8).reshape(-1, 3)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    if header is None:
        raise MapError(source, "PNG without an IHDR chunk")
    width, height, depth, ctype, _, _, interlace = header
    if ctype not in _CHANNELS or depth not in (1, 2, 4, 8, 16) or (depth < 8 and ctype not in (0, 3)):
        raise MapError(source, f"unsupported PNG colour type {ctype} at bit depth {depth}")
    if interlace:
        raise MapError(source, "interlaced PNG is not supported (save it without interlacing)")
    channels = _CHANNELS[ctype]
    stride = (width * channels * depth + 7) // 8
    try:
        raw = zlib.decompressobj().decompress(b"".join(idat), height * (stride + 1) + 1)
    except zlib.error as exc:
        raise MapError(source, f"corrupt PNG image data ({exc})") from None
    if len(raw) != height * (stride + 1):
        raise MapError(source, f"PNG image data holds {len(raw)} bytes, {width} x {height} needs {height * (stride + 1)}")
    rows, bad = _unfilter(np.frombuffer(raw, np.uint8), height, stride, max(1, channels * depth // 8))
    if bad:
        raise MapError(source, f"corrupt PNG: unknown filter type in row {bad - 1}")
    if depth < 8:
        bits = np.unpackbits(rows, axis=1).reshape(height, -1, depth)[:, :width]
        samples = (bits * (1 << np.arange(depth - 1, -1, -1))).sum(axis=2)[:, :, None]
    elif depth == 16:
        samples = rows.view(">u2").reshape(height, width, channels)
    else:
        samples = rows.reshape(height, width, channels)
    maxval = (1 << depth) - 1
    alpha = None
    if ctype == 3:
        if palette is None or samples.max(initial=0) >= len(palette):
            raise MapError(source, "PNG palette missing or too short for its pixels")
        return palette[samples[:, :, 0]].mean(axis=2), None, 255
    if ctype in (4, 6):
        alpha = samples[:, :, -1].astype(float)
        samples = samples[:, :, :-1]
    return samples.astype(float).mean(axis=2), alpha, maxval


def write_png(path, pixels: np.ndarray) -> None:
    """Write 8-bit grey pixels (H, W) as a PNG (no filtering); row 0 is the top."""
    pixels = np.asarray(pixels, np.uint8)
    h, w = pixels.shape
    raw = np.concatenate([np.zeros((h, 1), np.uint8), pixels], axis=1).tobytes()

    def chunk(kind: bytes, body: bytes) -> bytes:
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))

    Path(path).write_bytes(PNG_SIGNATURE + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0))
                           + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))


def read_levels(path, source: str | None = None) -> tuple[np.ndarray, np.ndarray | None, int]:
    """(grey levels (H, W), alpha or None, maxval) of a PGM or PNG file, by its content."""
    source = source or str(path)
    return levels_of(read_bytes(source, path), source)


def levels_of(data: bytes, source: str) -> tuple[np.ndarray, np.ndarray | None, int]:
    """(grey levels (H, W), alpha or None, maxval) of a PGM's or PNG's bytes, by their magic."""
    if data[:8] == PNG_SIGNATURE:
        return read_png_bytes(data, source)
    if data[:1] == b"P":
        levels, maxval = read_pgm_bytes(data, source)
        return levels.astype(float), None, maxval
    raise MapError(source, "not a PGM (P5/P2) or PNG image")


def read_image(path, threshold: float = 0.5, resolution: float = 1.0, source: str | None = None) -> OccupancyGrid:
    """A plain image as a grid: a pixel darker than `threshold` (0..1 of white) is occupied;
    cells of side `resolution`, the image's bottom-left corner at (0, 0), y up."""
    source = source or str(path)
    check_image_options(source, threshold, resolution)
    return image_grid(read_bytes(source, path), source, threshold, resolution, Path(path).stem)


def check_image_options(source: str, threshold: float, resolution: float) -> None:
    """Refuse a threshold outside (0, 1] or a resolution that is not a positive number."""
    if not 0.0 < threshold <= 1.0:
        raise MapError(source, f"must be in (0, 1], got {threshold:g}", "threshold")
    if not (resolution > 0 and np.isfinite(resolution)):
        raise MapError(source, f"must be a positive number, got {resolution:g}", "resolution")


def image_grid(data: bytes, source: str, threshold: float = 0.5, resolution: float = 1.0,
               name: str = "map") -> OccupancyGrid:
    """An image's bytes (PGM or PNG) as a grid, as `read_image` reads a file."""
    check_image_options(source, threshold, resolution)
    levels, _, maxval = levels_of(data, source)
    occupied = levels / maxval < threshold
    return OccupancyGrid(np.flipud(occupied).copy(), float(resolution), (0.0, 0.0), 0.0, name)


def write_image(path, grid: OccupancyGrid) -> None:
    """Write a grid as a black-on-white image (PNG by the suffix, else PGM) `read_image` reads back."""
    pixels = np.where(np.flipud(grid.occupied), 0, 255).astype(np.uint8)
    (write_png if str(path).lower().endswith(".png") else write_pgm)(path, pixels)
