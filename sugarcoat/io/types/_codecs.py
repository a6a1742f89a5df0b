"""Image and PointCloud2 codecs: numpy arrays ⇄ raw message buffers (pure numpy, no cv2)."""

from __future__ import annotations

import re
import sys
from collections.abc import Sequence
from typing import Any

import numpy as np
from sensor_msgs.msg import Image, PointCloud2, PointField

from sugarcoat.io.msg_dict import MessageConversionError
from sugarcoat.io.types._util import as_array

__all__ = [
    "cloud_from_array",
    "cloud_to_array",
    "image_encoding_info",
    "image_from_array",
    "image_to_array",
]

_BIG = sys.byteorder == "big"

# encoding -> (numpy dtype, channels)
_NAMED: dict[str, tuple[Any, int]] = {
    "mono8": (np.uint8, 1), "mono16": (np.uint16, 1),
    "rgb8": (np.uint8, 3), "bgr8": (np.uint8, 3), "rgba8": (np.uint8, 4), "bgra8": (np.uint8, 4),
    "rgb16": (np.uint16, 3), "bgr16": (np.uint16, 3),
    "rgba16": (np.uint16, 4), "bgra16": (np.uint16, 4),
    "yuv422": (np.uint8, 2), "uyvy": (np.uint8, 2), "yuyv": (np.uint8, 2),
    "yuv422_yuy2": (np.uint8, 2),
}
for _pattern in ("rggb", "bggr", "gbrg", "grbg"):
    _NAMED[f"bayer_{_pattern}8"] = (np.uint8, 1)
    _NAMED[f"bayer_{_pattern}16"] = (np.uint16, 1)

_GENERIC_RE = re.compile(r"^(8|16|32|64)(U|S|F)C(\d+)$")
_KIND = {"U": "u", "S": "i", "F": "f"}


def image_encoding_info(encoding: str) -> tuple[np.dtype, int]:
    """(dtype, channels) of a sensor_msgs/Image encoding.

    Raises:
        MessageConversionError: unknown encoding.
    """
    if encoding in _NAMED:
        dtype, channels = _NAMED[encoding]
        return np.dtype(dtype), channels
    m = _GENERIC_RE.match(encoding.upper()) if isinstance(encoding, str) else None
    if m is None or (m[2] == "F" and m[1] not in ("32", "64")) or not 1 <= int(m[3]) <= 512:
        raise MessageConversionError(
            f"unsupported image encoding {encoding!r}", path="encoding",
            expected=f"one of {', '.join(sorted(_NAMED))} or e.g. 32FC1, 16UC3", got=encoding,
        )
    return np.dtype(f"{_KIND[m[2]]}{int(m[1]) // 8}"), int(m[3])


def _default_encoding(dtype: np.dtype, channels: int) -> str:
    if dtype == np.uint8 and channels in (1, 3, 4):
        return {1: "mono8", 3: "rgb8", 4: "rgba8"}[channels]
    if dtype == np.uint16 and channels in (1, 3, 4):
        return {1: "mono16", 3: "rgb16", 4: "rgba16"}[channels]
    kind = {"u": "U", "i": "S", "f": "F"}.get(dtype.kind)
    if kind is None or (kind == "F" and dtype.itemsize not in (4, 8)):
        raise MessageConversionError("unsupported image dtype", expected="uint8, uint16, "
                                     "int8/16/32, float32/64", got=str(dtype))
    return f"{dtype.itemsize * 8}{kind}C{channels}"


def image_from_array(data: Any, encoding: str | None = None) -> Image:
    """An HxW or HxWxC numpy array → sensor_msgs/Image.

    Without ``encoding``: uint8 → mono8/rgb8/rgba8, uint16 → mono16/rgb16/rgba16, other
    dtypes → ``<bits><U|S|F>C<channels>`` (float32 mono → ``32FC1``).
    """
    if not isinstance(data, np.ndarray):
        raise MessageConversionError("Image needs a numpy array", expected="ndarray HxW[xC]",
                                     got=type(data).__name__)
    if data.ndim not in (2, 3) or data.size == 0:
        raise MessageConversionError("Image needs a non-empty HxW or HxWxC array",
                                     expected="2 or 3 dimensions", got=data.shape)
    channels = 1 if data.ndim == 2 else data.shape[2]
    if encoding is None:
        encoding = _default_encoding(data.dtype, channels)
    dtype, enc_channels = image_encoding_info(encoding)
    if enc_channels != channels or dtype.kind != data.dtype.kind or (
        dtype.itemsize != data.dtype.itemsize
    ):
        raise MessageConversionError(
            f"array does not fit encoding {encoding!r}", path="encoding",
            expected=f"{enc_channels} channel(s) of {dtype}",
            got=f"{channels} channel(s) of {data.dtype}",
        )
    arr = np.ascontiguousarray(data, dtype=dtype.newbyteorder("="))
    height, width = arr.shape[:2]
    msg = Image(height=int(height), width=int(width), encoding=encoding,
                is_bigendian=int(_BIG), step=int(width * channels * dtype.itemsize))
    msg.data = as_array(arr.view(np.uint8), np.uint8)
    return msg


def image_to_array(msg: Image) -> np.ndarray:
    """sensor_msgs/Image → HxW (one channel) or HxWxC numpy array (native byte order)."""
    dtype, channels = image_encoding_info(msg.encoding)
    dtype = dtype.newbyteorder(">" if msg.is_bigendian else "<")
    row = msg.width * channels * dtype.itemsize
    step = msg.step or row
    buf = np.frombuffer(msg.data, dtype=np.uint8)
    if step < row or buf.size < msg.height * step:
        raise MessageConversionError(
            "Image data is shorter than height x step", path="data",
            expected=msg.height * step, got=buf.size,
        )
    rows = buf[: msg.height * step].reshape(msg.height, step)[:, :row]
    img = np.ascontiguousarray(rows).view(dtype)
    shape = (msg.height, msg.width) if channels == 1 else (msg.height, msg.width, channels)
    return img.reshape(shape).astype(dtype.newbyteorder("="), copy=False).copy()


# ---------------------------------------------------------------------------------------
# PointCloud2
# ---------------------------------------------------------------------------------------

_PF_TO_NP = {
    PointField.INT8: np.int8, PointField.UINT8: np.uint8, PointField.INT16: np.int16,
    PointField.UINT16: np.uint16, PointField.INT32: np.int32, PointField.UINT32: np.uint32,
    PointField.FLOAT32: np.float32, PointField.FLOAT64: np.float64,
}
_NP_TO_PF = {np.dtype(v): k for k, v in _PF_TO_NP.items()}
_DEFAULT_NAMES = ("x", "y", "z", "intensity")


def cloud_from_array(
    points: Any, *, fields: Sequence[str] | None = None, dtype: Any = None
) -> PointCloud2:
    """Points → sensor_msgs/PointCloud2 with a proper PointField layout.

    Args:
        points: a structured array (N or HxW, numeric fields), or a plain N×k / H×W×k
            numeric array whose columns are named by ``fields`` (default x, y, z,
            intensity, then f4, f5 ...).
        fields: column names for a plain array.
        dtype: element type for a plain array (default float32 for floats).
    """
    if not isinstance(points, np.ndarray):
        points = np.asarray(points)
    if points.dtype.names is None:
        points = _structure(points, fields, dtype)
    if points.ndim not in (1, 2):
        raise MessageConversionError("PointCloud2 needs N or HxW points", got=points.shape)
    msg_fields = []
    formats = []
    for name in points.dtype.names:
        base, offset = points.dtype.fields[name][:2]
        sub, shape = (base.subdtype if base.subdtype else (base, ()))
        native = sub.newbyteorder("=")
        if native not in _NP_TO_PF:
            raise MessageConversionError(f"point field {name!r} has unsupported type",
                                         path=f"fields.{name}", got=str(sub))
        count = int(np.prod(shape)) if shape else 1
        msg_fields.append(PointField(name=name, offset=int(offset), datatype=_NP_TO_PF[native],
                                     count=count))
        formats.append((native, shape) if shape else native)
    native_dtype = np.dtype({"names": list(points.dtype.names), "formats": formats,
                             "offsets": [f.offset for f in msg_fields],
                             "itemsize": points.dtype.itemsize})
    arr = np.ascontiguousarray(points.astype(native_dtype, copy=False))
    height, width = (1, arr.shape[0]) if arr.ndim == 1 else arr.shape
    dense = True
    for name in ("x", "y", "z"):
        if name in arr.dtype.names and arr.dtype[name].kind == "f":
            dense = dense and bool(np.isfinite(arr[name]).all())
    msg = PointCloud2(height=int(height), width=int(width), fields=msg_fields,
                      is_bigendian=_BIG, point_step=int(arr.dtype.itemsize),
                      row_step=int(arr.dtype.itemsize * width), is_dense=dense)
    msg.data = as_array(arr.view(np.uint8), np.uint8)
    return msg


def _structure(points: np.ndarray, fields: Sequence[str] | None, dtype: Any) -> np.ndarray:
    if points.dtype.kind not in "iuf" or points.ndim not in (2, 3) or points.shape[-1] < 1:
        raise MessageConversionError(
            "PointCloud2 needs an N×k (or H×W×k) numeric array or a structured array",
            expected="e.g. N×3 float32", got=f"{points.shape} {points.dtype}",
        )
    k = points.shape[-1]
    names = list(fields) if fields is not None else [
        _DEFAULT_NAMES[i] if i < len(_DEFAULT_NAMES) else f"f{i}" for i in range(k)
    ]
    if len(names) != k or len(set(names)) != k:
        raise MessageConversionError("one distinct field name per column needed",
                                     path="fields", expected=k, got=names)
    if dtype is None:
        dtype = np.float32 if points.dtype.kind == "f" else points.dtype
    dtype = np.dtype(dtype)
    flat = np.ascontiguousarray(points, dtype=dtype)
    struct = np.dtype([(n, dtype) for n in names])
    return flat.view(struct).reshape(points.shape[:-1])


def _cloud_dtype(msg: PointCloud2) -> np.dtype:
    order = ">" if msg.is_bigendian else "<"
    names, formats, offsets = [], [], []
    for f in msg.fields:
        if f.datatype not in _PF_TO_NP:
            raise MessageConversionError(f"point field {f.name!r} has unknown datatype",
                                         path=f"fields.{f.name}", got=f.datatype)
        base = np.dtype(_PF_TO_NP[f.datatype]).newbyteorder(order)
        names.append(f.name)
        formats.append((base, (f.count,)) if f.count > 1 else base)
        offsets.append(f.offset)
    return np.dtype({"names": names, "formats": formats, "offsets": offsets,
                     "itemsize": msg.point_step})


def cloud_to_array(
    msg: PointCloud2,
    *,
    structured: bool = False,
    fields: Sequence[str] = ("x", "y", "z"),
    skip_nans: bool | None = None,
) -> np.ndarray:
    """sensor_msgs/PointCloud2 → numpy.

    Args:
        msg: the cloud.
        structured: return the full structured array (N, or HxW when organised)
            instead of an N×len(fields) array.
        fields: the columns of the plain array.
        skip_nans: drop points with a NaN in x/y/z (plain) / in the selected fields;
            default True for the plain array, False for the structured one.
    """
    if msg.point_step == 0 or msg.width * msg.height == 0:
        if structured:
            return np.zeros(0, dtype=_cloud_dtype(msg) if msg.point_step else np.float32)
        return np.zeros((0, len(fields)), dtype=np.float32)
    dtype = _cloud_dtype(msg)
    buf = np.frombuffer(msg.data, dtype=np.uint8)
    row = msg.width * msg.point_step
    row_step = msg.row_step or row
    if row_step < row or buf.size < msg.height * row_step:
        raise MessageConversionError("PointCloud2 data is shorter than height x row_step",
                                     path="data", expected=msg.height * row_step, got=buf.size)
    rows = buf[: msg.height * row_step].reshape(msg.height, row_step)[:, :row]
    cloud = np.ascontiguousarray(rows).view(dtype).reshape(msg.height, msg.width)
    if msg.height == 1:
        cloud = cloud.reshape(msg.width)
    if structured:
        native = cloud.astype(dtype.newbyteorder("="))
        if skip_nans:
            native = native.reshape(-1)
            native = native[_finite_mask(native, [n for n in ("x", "y", "z")
                                                  if n in native.dtype.names])]
        return native
    missing = [f for f in fields if f not in dtype.names]
    if missing:
        raise MessageConversionError(f"point cloud has no field {missing[0]!r}",
                                     path="fields", expected=list(dtype.names), got=missing)
    flat = cloud.reshape(-1)
    columns = []
    for f in fields:
        col = flat[f]
        if col.ndim != 1:
            raise MessageConversionError(f"field {f!r} has count > 1; use structured=True",
                                         path=f"fields.{f}")
        columns.append(col.astype(col.dtype.newbyteorder("=")))
    common = np.result_type(*columns) if columns else np.float32
    out = np.stack(columns, axis=1).astype(common, copy=False) if columns else np.empty(
        (flat.size, 0), dtype=common)
    if skip_nans is None or skip_nans:
        if out.dtype.kind == "f" and out.size:
            out = out[~np.isnan(out).any(axis=1)]
    return out


def _finite_mask(arr: np.ndarray, names: list[str]) -> np.ndarray:
    mask = np.ones(arr.shape[0], dtype=bool)
    for n in names:
        if arr.dtype[n].kind == "f":
            mask &= ~np.isnan(arr[n])
    return mask
