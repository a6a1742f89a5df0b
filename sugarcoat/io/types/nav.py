"""nav_msgs types: odometry, paths, occupancy grids and their metadata."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from geometry_msgs.msg import PoseStamped as RosPoseStamped
from nav_msgs import msg as nav

from sugarcoat.io.msg_dict import MessageConversionError, msg_from_dict
from sugarcoat.io.supported_types import SupportedType, register_type, set_frame_id
from sugarcoat.io.types._util import (
    as_array,
    as_matrix,
    as_vector,
    check_number,
    pose_from_values,
    pose_to_values,
)

__all__ = ["MapMetaData", "OccupancyGrid", "Odometry", "Path"]


def _origin_pose(origin: Any) -> Any:
    if origin is None or isinstance(origin, Mapping) or hasattr(origin, "position"):
        return origin
    return pose_from_values(as_vector(origin, (2, 3, 4, 7), "origin"))


@register_type
class MapMetaData(SupportedType):
    """nav_msgs/MapMetaData ⇄ ``{"resolution", "width", "height", "origin"}``.

    ``origin`` is ``[x, y, z, heading]`` when decoded; on the way in it may also be 2, 3
    or 7 values, a Pose or a dict of Pose fields. Other message fields (``map_load_time``)
    may be given in the dict too.
    """

    _ros_type = nav.MapMetaData
    _python_form = 'dict resolution/width/height/origin'

    @classmethod
    def _from_mapping(cls, output: Mapping[str, Any], **_: Any) -> Any:
        data = dict(output)
        origin = _origin_pose(data.pop("origin", None))
        msg = msg_from_dict(nav.MapMetaData, data)
        if origin is not None:
            msg.origin = msg_from_dict(type(msg.origin), origin, path="origin")
        return msg

    @classmethod
    def decode(cls, msg: Any, **_: Any) -> dict[str, Any]:
        return {
            "resolution": float(msg.resolution),
            "width": int(msg.width),
            "height": int(msg.height),
            "origin": np.array(pose_to_values(msg.origin)),
        }


@register_type
class Odometry(SupportedType):
    """nav_msgs/Odometry ⇄ ``[x, y, z, heading, speed]``.

    ``convert`` takes 4 (``speed`` 0) or 5 values and ``child_frame_id=``; the speed goes
    to ``twist.twist.linear.x``. ``decode`` gives ``speed = hypot(vx, vy)``.
    """

    _ros_type = nav.Odometry
    _python_form = '[x, y, z, heading, speed]'

    @classmethod
    def _convert(cls, output: Any, *, child_frame_id: str | None = None, **_: Any) -> Any:
        v = as_vector(output, (4, 5), "Odometry")
        msg = nav.Odometry()
        pose_from_values(v[:4], msg.pose.pose)
        msg.twist.twist.linear.x = float(v[4]) if v.size == 5 else 0.0
        if child_frame_id is not None:
            if not isinstance(child_frame_id, str):
                raise MessageConversionError("child_frame_id must be a string",
                                             path="child_frame_id", got=child_frame_id)
            msg.child_frame_id = child_frame_id
        return msg

    @classmethod
    def decode(cls, msg: Any, **_: Any) -> np.ndarray:
        lin = msg.twist.twist.linear
        return np.array(pose_to_values(msg.pose.pose) + [math.hypot(lin.x, lin.y)])


@register_type
class Path(SupportedType):
    """nav_msgs/Path ⇄ N×4 ``[x, y, z, heading]`` (N×2|3|4|7 in).

    A ``frame_id`` given to ``convert``/``publish`` goes to the path and every pose.
    """

    _ros_type = nav.Path
    _python_form = 'N x 4 ndarray [x, y, z, heading]'

    @classmethod
    def _convert(cls, output: Any, **_: Any) -> Any:
        rows = as_matrix(output, (2, 3, 4, 7), "Path")
        return nav.Path(poses=[RosPoseStamped(pose=pose_from_values(r)) for r in rows])

    @classmethod
    def _apply_frame_id(cls, msg: Any, frame_id: str) -> None:
        set_frame_id(msg, frame_id)
        for pose in msg.poses:
            set_frame_id(pose, frame_id)

    @classmethod
    def decode(cls, msg: Any, **_: Any) -> np.ndarray:
        rows = [pose_to_values(p.pose) for p in msg.poses]
        return np.array(rows, dtype=np.float64).reshape(-1, 4)


@register_type
class OccupancyGrid(SupportedType):
    """nav_msgs/OccupancyGrid ⇄ HxW int8 grid (``grid[row, col]``, row = y, col = x).

    ``convert(grid, resolution=1.0, origin=None)``: values -1 (unknown) or 0..100;
    ``origin`` as for MapMetaData. ``decode`` returns the grid, or with
    ``get_metadata=True`` the MapMetaData dict.
    """

    _ros_type = nav.OccupancyGrid
    _python_form = 'HxW int8 grid (-1 unknown, 0..100)'

    @classmethod
    def _convert(
        cls, output: Any, *, resolution: float = 1.0, origin: Any = None, **_: Any
    ) -> Any:
        grid = np.asarray(output)
        if grid.ndim != 2 or grid.dtype.kind not in "iuf":
            raise MessageConversionError("OccupancyGrid needs a 2-D numeric array",
                                         expected="HxW int array", got=getattr(grid, "shape", 0))
        if grid.size and (
            (grid.dtype.kind == "f" and not np.all(np.mod(grid, 1) == 0))
            or grid.min() < -1 or grid.max() > 100
        ):
            raise MessageConversionError("occupancy values must be integers in -1..100",
                                         expected="-1..100", got=(grid.min(), grid.max()))
        res = check_number(resolution, "resolution")
        if res <= 0:
            raise MessageConversionError("resolution must be > 0", path="resolution", got=res)
        msg = nav.OccupancyGrid()
        msg.info = MapMetaData.convert({"resolution": res, "width": int(grid.shape[1]),
                                        "height": int(grid.shape[0]), "origin": origin})
        msg.data = as_array(grid.astype(np.int8), np.int8)
        return msg

    @classmethod
    def decode(cls, msg: Any, *, get_metadata: bool = False, **_: Any) -> Any:
        if get_metadata:
            return MapMetaData.decode(msg.info)
        data = np.array(msg.data, dtype=np.int8)
        h, w = int(msg.info.height), int(msg.info.width)
        if data.size != h * w:
            raise MessageConversionError("OccupancyGrid data does not match width x height",
                                         path="data", expected=h * w, got=data.size)
        return data.reshape(h, w)
