"""Numeric helpers shared by the built-in types (pure numpy, no rclpy)."""

from __future__ import annotations

import array
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from geometry_msgs.msg import Pose, Quaternion

from sugarcoat.io.msg_dict import MessageConversionError

__all__ = [
    "as_array",
    "as_matrix",
    "as_vector",
    "check_number",
    "pose_from_values",
    "pose_to_values",
    "quat_from_yaw",
    "yaw_from_quat",
]


_CODES = {"int8": "b", "int16": "h", "int32": "i", "int64": "q", "uint8": "B", "uint16": "H",
          "uint32": "I", "uint64": "Q", "float32": "f", "float64": "d"}


def as_array(values: np.ndarray, dtype: Any) -> array.array:
    """A numpy array as the ``array.array`` rosidl stores sequences in (one copy)."""
    arr = np.ascontiguousarray(values, dtype=dtype).ravel()
    out = array.array(_CODES[arr.dtype.name])
    out.frombytes(memoryview(arr).cast("B"))
    return out


def check_number(value: Any, what: str) -> float:
    """A real number (not bool) as float, or MessageConversionError."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(
        value, (int, float, np.integer, np.floating)
    ):
        raise MessageConversionError(f"{what} must be a number", expected="float", got=value)
    return float(value)


def as_vector(output: Any, sizes: Sequence[int], what: str) -> np.ndarray:
    """A flat float64 vector whose length is one of ``sizes``."""
    try:
        arr = np.asarray(output, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise MessageConversionError(
            f"{what} must be numbers", expected=f"{'|'.join(map(str, sizes))} numbers",
            got=output,
        ) from exc
    if arr.ndim != 1 or arr.shape[0] not in sizes or np.asarray(output).dtype.kind == "b":
        raise MessageConversionError(
            f"{what} needs a flat vector of {' or '.join(map(str, sizes))} numbers",
            expected=f"length {'|'.join(map(str, sizes))}",
            got=output,
        )
    return arr


def as_matrix(output: Any, widths: Sequence[int], what: str) -> np.ndarray:
    """An (N, k) float64 matrix with k in ``widths`` (N may be 0)."""
    try:
        arr = np.asarray(output, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise MessageConversionError(f"{what} must be numbers", got=output) from exc
    if arr.ndim == 1 and arr.size == 0:
        arr = arr.reshape(0, widths[0])
    if arr.ndim != 2 or arr.shape[1] not in widths:
        raise MessageConversionError(
            f"{what} needs an N x ({'|'.join(map(str, widths))}) array",
            expected=f"shape (N, {'|'.join(map(str, widths))})",
            got=getattr(arr, "shape", output),
        )
    return arr


def yaw_from_quat(x: float, y: float, z: float, w: float) -> float:
    """Heading (rotation about z) of a quaternion, in (-pi, pi]."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def quat_from_yaw(yaw: float) -> Quaternion:
    """The quaternion of a pure rotation about z."""
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2.0), w=math.cos(yaw / 2.0))


def pose_from_values(values: np.ndarray, pose: Pose | None = None) -> Pose:
    """Fill a Pose from 2 (x, y), 3 (x, y, z), 4 (x, y, z, yaw) or 7 values.

    7 values are ``x, y, z, qx, qy, qz, qw`` (the ROS quaternion order).
    """
    pose = Pose() if pose is None else pose
    v = [float(a) for a in values]
    n = len(v)
    pose.position.x, pose.position.y = v[0], v[1]
    pose.position.z = v[2] if n >= 3 else 0.0
    if n == 4:
        pose.orientation = quat_from_yaw(v[3])
    elif n == 7:
        q = pose.orientation
        q.x, q.y, q.z, q.w = v[3], v[4], v[5], v[6]
    return pose


def pose_to_values(pose: Pose) -> list[float]:
    """``[x, y, z, heading]`` of a Pose."""
    p, q = pose.position, pose.orientation
    return [p.x, p.y, p.z, yaw_from_quat(q.x, q.y, q.z, q.w)]
