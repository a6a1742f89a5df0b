"""Pictures of image-like messages as PNG bytes (a small zlib encoder; no rclpy import).

``sensor_msgs/Image`` (mono8, mono16, rgb8, bgr8, rgba8, bgra8, 8UC1/3/4) and
``nav_msgs/OccupancyGrid`` (free white, occupied black, unknown grey) become PNG;
``sensor_msgs/CompressedImage`` keeps its bytes (JPEG or PNG, which browsers show as they
are). Large pictures are shrunk by striding to at most :data:`MAX_SIDE` pixels a side.
"""

from __future__ import annotations

import struct
import zlib
from typing import Any

import numpy as np

__all__ = ["MAX_SIDE", "MAX_BYTES", "encode_png", "image_png", "grid_png", "compressed_image"]

#: longest side of a picture sent to the page (larger ones are strided down)
MAX_SIDE = 640
#: largest message data accepted for a picture (bytes)
MAX_BYTES = 32 * 1024 * 1024

_CHANNELS = {"mono8": 1, "8uc1": 1, "rgb8": 3, "bgr8": 3, "8uc3": 3, "rgba8": 4,
             "bgra8": 4, "8uc4": 4}


def _chunk(kind: bytes, data: bytes) -> bytes:
    return (struct.pack(">I", len(data)) + kind + data
            + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))


def encode_png(pixels: np.ndarray) -> bytes:
    """PNG bytes of an ``uint8`` array of shape (h, w) (grey), (h, w, 3) RGB or (h, w, 4)."""
    arr = np.ascontiguousarray(pixels, dtype=np.uint8)
    if arr.ndim == 2:
        arr = arr[:, :, None]
    h, w, c = arr.shape
    if c not in (1, 3, 4) or h == 0 or w == 0:
        raise ValueError(f"cannot encode a {h}x{w}x{c} picture")
    color = {1: 0, 3: 2, 4: 6}[c]
    raw = np.concatenate([np.zeros((h, 1), np.uint8), arr.reshape(h, w * c)], axis=1)
    header = struct.pack(">IIBBBBB", w, h, 8, color, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", header)
            + _chunk(b"IDAT", zlib.compress(raw.tobytes(), 3)) + _chunk(b"IEND", b""))


def _shrink(arr: np.ndarray) -> np.ndarray:
    step = max(1, -(-max(arr.shape[0], arr.shape[1]) // MAX_SIDE))
    return arr[::step, ::step] if step > 1 else arr


def image_png(msg: Any) -> bytes:
    """PNG of a ``sensor_msgs/Image``.

    Raises:
        ValueError: an encoding this does not draw, or data that does not fit the size.
    """
    h, w, step = int(msg.height), int(msg.width), int(msg.step)
    enc = str(msg.encoding).lower()
    data = bytes(msg.data)
    if len(data) > MAX_BYTES or h <= 0 or w <= 0 or step <= 0 or len(data) < h * step:
        raise ValueError(f"image {w}x{h} (step {step}) with {len(data)} bytes")
    rows = np.frombuffer(data, np.uint8, count=h * step).reshape(h, step)
    if enc in ("mono16", "16uc1"):
        px = rows[:, : w * 2].copy().view("<u2" if not msg.is_bigendian else ">u2")
        px = px.reshape(h, w)
        top = int(px.max()) or 1
        return encode_png(_shrink((px.astype(np.float32) * (255.0 / top)).astype(np.uint8)))
    if enc not in _CHANNELS:
        raise ValueError(f"image encoding {msg.encoding!r} is not drawn")
    c = _CHANNELS[enc]
    px = rows[:, : w * c].reshape(h, w, c)
    if enc in ("bgr8", "bgra8"):
        px = px[:, :, [2, 1, 0, 3][:c]]
    return encode_png(_shrink(px))


def grid_png(msg: Any) -> bytes:
    """PNG of a ``nav_msgs/OccupancyGrid`` (row 0 at the bottom, as maps are drawn).

    Raises:
        ValueError: the data does not fit the size.
    """
    w, h = int(msg.info.width), int(msg.info.height)
    cells = np.asarray(msg.data, dtype=np.int16)
    if w <= 0 or h <= 0 or cells.size != w * h or cells.size > MAX_BYTES:
        raise ValueError(f"grid {w}x{h} with {cells.size} cells")
    grid = cells.reshape(h, w)[::-1]
    px = np.where(grid < 0, 160, 255 - np.clip(grid, 0, 100) * 255 // 100).astype(np.uint8)
    return encode_png(_shrink(px))


def compressed_image(msg: Any) -> tuple[str, bytes]:
    """``(media type, bytes)`` of a ``sensor_msgs/CompressedImage``.

    Raises:
        ValueError: a format browsers do not show, or too many bytes.
    """
    fmt = str(msg.format).lower()
    data = bytes(msg.data)
    if len(data) > MAX_BYTES:
        raise ValueError(f"compressed image of {len(data)} bytes")
    if "png" in fmt:
        return "image/png", data
    if "jpeg" in fmt or "jpg" in fmt:
        return "image/jpeg", data
    raise ValueError(f"compressed image format {msg.format!r} is not drawn")
