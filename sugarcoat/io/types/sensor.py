"""sensor_msgs types: images, scans, clouds, joints, IMU and GNSS fixes."""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from sensor_msgs import msg as sen

from sugarcoat.io.msg_dict import MessageConversionError
from sugarcoat.io.supported_types import SupportedType, register_type
from sugarcoat.io.types._codecs import (
    cloud_from_array,
    cloud_to_array,
    image_from_array,
    image_to_array,
)
from sugarcoat.io.types._util import as_array, as_vector, check_number

__all__ = [
    "CompressedData",
    "CompressedImage",
    "Image",
    "Imu",
    "JointState",
    "LaserScan",
    "NavSatFix",
    "PointCloud2",
]


@register_type
class Image(SupportedType):
    """sensor_msgs/Image ⇄ numpy HxW / HxWxC array.

    ``convert(array, encoding=None)``: uint8 HxW → mono8, HxWx3 → rgb8, HxWx4 → rgba8;
    uint16 → mono16/rgb16/rgba16; float32 HxW → 32FC1 (any ``<bits><U|S|F>C<n>`` works);
    pass ``encoding="bgr8"`` etc. to label the channels otherwise. ``decode`` honours
    ``step`` padding and ``is_bigendian``.
    """

    _ros_type = sen.Image
    _python_form = 'ndarray HxW or HxWxC (uint8, uint16, float32...)'

    @classmethod
    def _convert(cls, output: Any, *, encoding: str | None = None, **_: Any) -> Any:
        return image_from_array(output, encoding)

    @classmethod
    def decode(cls, msg: Any, **_: Any) -> np.ndarray:
        return image_to_array(msg)


class CompressedData(NamedTuple):
    """A compressed image as decoded: its raw bytes (uint8 array) and format."""

    data: np.ndarray
    format: str


_MAGIC = ((b"\xff\xd8\xff", "jpeg"), (b"\x89PNG\r\n\x1a\n", "png"), (b"RIFF", "webp"),
          (b"GIF8", "gif"), (b"BM", "bmp"))


@register_type
class CompressedImage(SupportedType):
    """sensor_msgs/CompressedImage ⇄ :class:`CompressedData` (no image codec involved).

    ``convert`` takes ``bytes``/``bytearray``/uint8 array (with ``format=`` or a format
    detected from the magic bytes: jpeg, png, webp, gif, bmp) or a ``(data, format)``
    pair; ``decode`` returns ``CompressedData(data=np.uint8 array, format=str)``.
    """

    _ros_type = sen.CompressedImage
    _python_form = 'CompressedData(data: uint8 ndarray, format: str)'

    @classmethod
    def _convert(cls, output: Any, *, format: str | None = None, **_: Any) -> Any:  # noqa: A002
        if isinstance(output, tuple) and len(output) == 2 and isinstance(output[1], str):
            output, format = output[0], format or output[1]
        if isinstance(output, np.ndarray):
            if output.dtype != np.uint8 or output.ndim != 1:
                raise MessageConversionError("CompressedImage array must be 1-D uint8",
                                             expected="uint8[N]",
                                             got=f"{output.shape} {output.dtype}")
            raw = output.tobytes()
        elif isinstance(output, (bytes, bytearray, memoryview)):
            raw = bytes(output)
        else:
            raise MessageConversionError("CompressedImage needs bytes or a uint8 array",
                                         expected="bytes", got=type(output).__name__)
        if format is None:
            format = next((f for magic, f in _MAGIC if raw.startswith(magic)), None)
            if format is None:
                raise MessageConversionError(
                    "cannot tell the compressed image format", path="format",
                    hint="pass format='jpeg' (or png, ...)",
                )
        if not isinstance(format, str):
            raise MessageConversionError("format must be a string", path="format", got=format)
        msg = sen.CompressedImage(format=format)
        msg.data = as_array(np.frombuffer(raw, dtype=np.uint8), np.uint8)
        return msg

    @classmethod
    def decode(cls, msg: Any, **_: Any) -> CompressedData:
        return CompressedData(np.frombuffer(msg.data, dtype=np.uint8).copy(), msg.format)


@register_type
class LaserScan(SupportedType):
    """sensor_msgs/LaserScan ⇄ float32 ranges.

    ``convert(ranges, angle_min=-pi, angle_max=None, angle_increment=None,
    range_min=0.0, range_max=None, intensities=None, time_increment=0.0, scan_time=0.0)``:
    without angles the scan covers the full circle from ``angle_min``; ``range_max``
    defaults to the largest finite range. ``decode`` returns the ranges with NaN/inf
    replaced by ``range_max``; ``with_angles=True`` returns ``(ranges, angles)``.
    """

    _ros_type = sen.LaserScan
    _python_form = 'float32 ranges (NaN/inf -> range_max)'

    @classmethod
    def _convert(
        cls,
        output: Any,
        *,
        angle_min: float = -math.pi,
        angle_max: float | None = None,
        angle_increment: float | None = None,
        range_min: float = 0.0,
        range_max: float | None = None,
        intensities: Any = None,
        time_increment: float = 0.0,
        scan_time: float = 0.0,
        **_: Any,
    ) -> Any:
        try:
            ranges = None if isinstance(output, str) else np.asarray(output, dtype=np.float32)
        except (TypeError, ValueError):
            ranges = None
        if ranges is None or ranges.ndim != 1:
            raise MessageConversionError("LaserScan needs a 1-D array of ranges",
                                         expected="float[N]", got=output)
        n = ranges.size
        angle_min = check_number(angle_min, "angle_min")
        if angle_increment is None:
            if angle_max is None:
                angle_increment = 2 * math.pi / n if n else 0.0
            else:
                angle_increment = (check_number(angle_max, "angle_max") - angle_min) / max(
                    n - 1, 1)
        angle_increment = check_number(angle_increment, "angle_increment")
        if angle_max is None:
            angle_max = angle_min + angle_increment * max(n - 1, 0)
        finite = ranges[np.isfinite(ranges)]
        if range_max is None:
            range_max = float(finite.max()) if finite.size else 0.0
        msg = sen.LaserScan(
            angle_min=angle_min, angle_max=check_number(angle_max, "angle_max"),
            angle_increment=angle_increment, range_min=check_number(range_min, "range_min"),
            range_max=check_number(range_max, "range_max"),
            time_increment=check_number(time_increment, "time_increment"),
            scan_time=check_number(scan_time, "scan_time"),
        )
        msg.ranges = as_array(ranges, np.float32)
        if intensities is not None:
            inten = np.asarray(intensities, dtype=np.float32)
            if inten.shape != ranges.shape:
                raise MessageConversionError("intensities must match ranges",
                                             path="intensities", expected=ranges.shape,
                                             got=inten.shape)
            msg.intensities = as_array(inten, np.float32)
        return msg

    @classmethod
    def decode(cls, msg: Any, *, with_angles: bool = False, **_: Any) -> Any:
        ranges = np.array(msg.ranges, dtype=np.float32)
        ranges[~np.isfinite(ranges)] = msg.range_max
        if with_angles:
            angles = msg.angle_min + msg.angle_increment * np.arange(ranges.size)
            return ranges, angles
        return ranges


@register_type
class PointCloud2(SupportedType):
    """sensor_msgs/PointCloud2 ⇄ numpy points.

    ``convert`` takes N×k / H×W×k numeric arrays (columns x, y, z, intensity, ...; or
    ``fields=[...]``; floats become float32 unless ``dtype=``) or structured arrays.
    ``decode`` returns N×3 x, y, z (NaN points dropped); ``fields=(...)`` picks other
    columns, ``structured=True`` returns every field as a structured array.
    """

    _ros_type = sen.PointCloud2
    _python_form = 'N x 3 float32 xyz (or structured array)'

    @classmethod
    def _convert(cls, output: Any, *, fields: Any = None, dtype: Any = None, **_: Any) -> Any:
        return cloud_from_array(output, fields=fields, dtype=dtype)

    @classmethod
    def decode(cls, msg: Any, **kwargs: Any) -> np.ndarray:
        allowed = {k: kwargs[k] for k in ("structured", "fields", "skip_nans") if k in kwargs}
        return cloud_to_array(msg, **allowed)


@register_type
class JointState(SupportedType):
    """sensor_msgs/JointState ⇄ ``{"name", "position", "velocity", "effort"}``.

    ``convert(positions, names=None, velocities=None, efforts=None)`` or a dict of the
    message fields (arrays accepted); ``decode`` returns that dict with float64 arrays.
    """

    _ros_type = sen.JointState
    _python_form = 'dict name/position/velocity/effort'

    @classmethod
    def _convert(
        cls, output: Any, *, names: Any = None, velocities: Any = None, efforts: Any = None,
        **_: Any,
    ) -> Any:
        data: dict[str, Any] = {"position": output}
        if names is not None:
            data["name"] = list(names)
        if velocities is not None:
            data["velocity"] = velocities
        if efforts is not None:
            data["effort"] = efforts
        return cls._from_mapping(data)

    @classmethod
    def decode(cls, msg: Any, **_: Any) -> dict[str, Any]:
        return {
            "name": list(msg.name),
            "position": np.array(msg.position, dtype=np.float64),
            "velocity": np.array(msg.velocity, dtype=np.float64),
            "effort": np.array(msg.effort, dtype=np.float64),
        }


@register_type
class Imu(SupportedType):
    """sensor_msgs/Imu ⇄ 10-vector ``[qx, qy, qz, qw, wx, wy, wz, ax, ay, az]``.

    Orientation quaternion, angular velocity (rad/s), linear acceleration (m/s²).
    """

    _ros_type = sen.Imu
    _python_form = '[qx, qy, qz, qw, wx, wy, wz, ax, ay, az]'

    @classmethod
    def _convert(cls, output: Any, **_: Any) -> Any:
        v = [float(a) for a in as_vector(output, (10,), "Imu")]
        msg = sen.Imu()
        o, w, a = msg.orientation, msg.angular_velocity, msg.linear_acceleration
        o.x, o.y, o.z, o.w = v[0:4]
        w.x, w.y, w.z = v[4:7]
        a.x, a.y, a.z = v[7:10]
        return msg

    @classmethod
    def decode(cls, msg: Any, **_: Any) -> np.ndarray:
        o, w, a = msg.orientation, msg.angular_velocity, msg.linear_acceleration
        return np.array([o.x, o.y, o.z, o.w, w.x, w.y, w.z, a.x, a.y, a.z])


@register_type
class NavSatFix(SupportedType):
    """sensor_msgs/NavSatFix ⇄ ``[latitude, longitude, altitude]`` (deg, deg, m)."""

    _ros_type = sen.NavSatFix
    _python_form = '[latitude, longitude, altitude]'

    @classmethod
    def _convert(cls, output: Any, **_: Any) -> Any:
        v = as_vector(output, (2, 3), "NavSatFix")
        if not (-90.0 <= v[0] <= 90.0 and -180.0 <= v[1] <= 180.0):
            raise MessageConversionError("latitude/longitude out of range",
                                         expected="lat in [-90, 90], lon in [-180, 180]",
                                         got=v[:2].tolist())
        return sen.NavSatFix(latitude=float(v[0]), longitude=float(v[1]),
                             altitude=float(v[2]) if v.size == 3 else 0.0)

    @classmethod
    def decode(cls, msg: Any, **_: Any) -> np.ndarray:
        return np.array([msg.latitude, msg.longitude, msg.altitude])
