"""geometry_msgs types: points, poses and twists as numpy vectors."""

from __future__ import annotations

from typing import Any

import numpy as np
from geometry_msgs import msg as geo

from sugarcoat.io.supported_types import SupportedType, register_type
from sugarcoat.io.types._util import as_matrix, as_vector, pose_from_values, pose_to_values

__all__ = ["Point", "PointStamped", "Pose", "PoseArray", "PoseStamped", "Twist", "TwistStamped"]

POSE_SIZES = (2, 3, 4, 7)


@register_type
class Point(SupportedType):
    """geometry_msgs/Point ⇄ ``[x, y, z]`` (``[x, y]`` in: z = 0)."""

    _ros_type = geo.Point
    _python_form = '[x, y, z]'

    @classmethod
    def _convert(cls, output: Any, **_: Any) -> Any:
        v = as_vector(output, (2, 3), "Point")
        return geo.Point(x=float(v[0]), y=float(v[1]), z=float(v[2]) if v.size == 3 else 0.0)

    @classmethod
    def decode(cls, msg: Any, **_: Any) -> np.ndarray:
        return np.array([msg.x, msg.y, msg.z])


@register_type
class PointStamped(SupportedType):
    """geometry_msgs/PointStamped ⇄ ``[x, y, z]``."""

    _ros_type = geo.PointStamped
    _python_form = '[x, y, z]'

    @classmethod
    def _convert(cls, output: Any, **_: Any) -> Any:
        return geo.PointStamped(point=Point._convert(output))

    @classmethod
    def decode(cls, msg: Any, **_: Any) -> np.ndarray:
        return Point.decode(msg.point)


@register_type
class Pose(SupportedType):
    """geometry_msgs/Pose ⇄ ``[x, y, z, heading]``.

    ``convert`` takes 2 (x, y), 3 (x, y, z), 4 (x, y, z, heading) or 7 values
    (x, y, z, qx, qy, qz, qw); ``decode`` gives ``[x, y, z, heading]`` (rad) or, with
    ``full=True``, ``[x, y, z, qx, qy, qz, qw]``.
    """

    _ros_type = geo.Pose
    _python_form = '[x, y, z, heading]'

    @classmethod
    def _convert(cls, output: Any, **_: Any) -> Any:
        return pose_from_values(as_vector(output, POSE_SIZES, "Pose"))

    @classmethod
    def decode(cls, msg: Any, *, full: bool = False, **_: Any) -> np.ndarray:
        if full:
            p, q = msg.position, msg.orientation
            return np.array([p.x, p.y, p.z, q.x, q.y, q.z, q.w])
        return np.array(pose_to_values(msg))


@register_type
class PoseStamped(SupportedType):
    """geometry_msgs/PoseStamped ⇄ ``[x, y, z, heading]`` (as Pose)."""

    _ros_type = geo.PoseStamped
    _python_form = '[x, y, z, heading]'

    @classmethod
    def _convert(cls, output: Any, **_: Any) -> Any:
        return geo.PoseStamped(pose=Pose._convert(output))

    @classmethod
    def decode(cls, msg: Any, *, full: bool = False, **_: Any) -> np.ndarray:
        return Pose.decode(msg.pose, full=full)


@register_type
class PoseArray(SupportedType):
    """geometry_msgs/PoseArray ⇄ N×4 ``[x, y, z, heading]`` rows (N×2|3|4|7 in)."""

    _ros_type = geo.PoseArray
    _python_form = 'N x 4 ndarray [x, y, z, heading]'

    @classmethod
    def _convert(cls, output: Any, **_: Any) -> Any:
        rows = as_matrix(output, POSE_SIZES, "PoseArray")
        return geo.PoseArray(poses=[pose_from_values(r) for r in rows])

    @classmethod
    def decode(cls, msg: Any, **_: Any) -> np.ndarray:
        return np.array([pose_to_values(p) for p in msg.poses], dtype=np.float64).reshape(-1, 4)


@register_type
class Twist(SupportedType):
    """geometry_msgs/Twist ⇄ ``[vx, vy, wz]``.

    ``convert`` takes ``[vx, vy, wz]`` (planar) or ``[vx, vy, vz, wx, wy, wz]``;
    ``decode`` gives ``[vx, vy, wz]``, or all six with ``full=True``.
    """

    _ros_type = geo.Twist
    _python_form = '[vx, vy, wz] (or 6 with full=True)'

    @classmethod
    def _convert(cls, output: Any, **_: Any) -> Any:
        v = as_vector(output, (3, 6), "Twist")
        msg = geo.Twist()
        if v.size == 3:
            msg.linear.x, msg.linear.y, msg.angular.z = float(v[0]), float(v[1]), float(v[2])
        else:
            msg.linear.x, msg.linear.y, msg.linear.z = (float(a) for a in v[:3])
            msg.angular.x, msg.angular.y, msg.angular.z = (float(a) for a in v[3:])
        return msg

    @classmethod
    def decode(cls, msg: Any, *, full: bool = False, **_: Any) -> np.ndarray:
        lin, ang = msg.linear, msg.angular
        if full:
            return np.array([lin.x, lin.y, lin.z, ang.x, ang.y, ang.z])
        return np.array([lin.x, lin.y, ang.z])


@register_type
class TwistStamped(SupportedType):
    """geometry_msgs/TwistStamped ⇄ as Twist."""

    _ros_type = geo.TwistStamped
    _python_form = '[vx, vy, wz] (or 6 with full=True)'

    @classmethod
    def _convert(cls, output: Any, **_: Any) -> Any:
        return geo.TwistStamped(twist=Twist._convert(output))

    @classmethod
    def decode(cls, msg: Any, *, full: bool = False, **_: Any) -> np.ndarray:
        return Twist.decode(msg.twist, full=full)
