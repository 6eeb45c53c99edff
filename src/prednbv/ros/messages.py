"""ROS 2 messages to and from numpy, with the ``rosbags`` library's typestore (no ROS install).

Frames follow REP-103/105: ``world`` (Z up), ``base_link`` (x forward, z up) and the sensor's ``*_optical`` frame
(x right, y down, z forward). Clouds are ``sensor_msgs/PointCloud2`` with x, y, z fields (float32 as pcl writes
them, or float64 where a replay must be exact) and optional per-point fields.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from prednbv.errors import InputFileError

WORLD, BASE = "world", "base_link"
R_BASE_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
"""Rotation of an optical frame (x right, y down, z forward) in its body frame (x forward, y left, z up)."""
_DTYPES = {1: "i1", 2: "u1", 3: "i2", 4: "u2", 5: "i4", 6: "u4", 7: "f4", 8: "f8"}
"""PointField datatype -> numpy dtype."""


def typestore():
    """The ROS 2 Humble typestore (cached)."""
    global _STORE
    if _STORE is None:
        from rosbags.typesys import Stores, get_typestore

        _STORE = get_typestore(Stores.ROS2_HUMBLE)
    return _STORE


_STORE = None


def make(typename: str, **values):
    """A message of ``typename`` ('sensor_msgs/msg/PointCloud2') with ``values``; every other field zero."""
    store = typestore()
    _, fields = store.fielddefs[typename]
    kwargs = {}
    for name, (node, detail) in fields:
        if name in values:
            kwargs[name] = values[name]
        elif node == 2:  # a nested message
            kwargs[name] = make(detail)
        elif node == 1:
            kwargs[name] = "" if detail[0] == "string" else (False if detail[0] == "bool" else 0)
        else:  # an array or a sequence
            base = detail[0]
            kwargs[name] = np.zeros(detail[1] if node == 3 else 0, dtype=_numpy_base(base)) \
                if base[0] == 1 and base[1][0] != "string" else []
    return store.types[typename](**kwargs)


def _numpy_base(base) -> str:
    return {"bool": "bool", "float32": "f4", "float64": "f8", "int8": "i1", "uint8": "u1", "int16": "i2",
            "uint16": "u2", "int32": "i4", "uint32": "u4", "int64": "i8", "uint64": "u8"}.get(base[1][0], "f8")


def stamp(nanoseconds: int):
    """A ``builtin_interfaces/Time`` of ``nanoseconds``."""
    return make("builtin_interfaces/msg/Time", sec=int(nanoseconds // 10**9), nanosec=int(nanoseconds % 10**9))


def header(nanoseconds: int, frame: str = WORLD):
    return make("std_msgs/msg/Header", stamp=stamp(nanoseconds), frame_id=frame)


def nanoseconds(message_header) -> int:
    """The stamp of a header in nanoseconds."""
    return int(message_header.stamp.sec) * 10**9 + int(message_header.stamp.nanosec)


def point_cloud2(points: np.ndarray, nanoseconds_: int, frame: str = WORLD, exact: bool = False, **fields):
    """A PointCloud2 of (N, 3) ``points`` (x, y, z float32, or float64 with ``exact``) and per-point ``fields``
    (name -> (N,) array, e.g. ``intensity=`` float32, ``ring=`` uint16, ``label=`` int32)."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    columns = [(axis, points[:, i].astype("f8" if exact else "f4")) for i, axis in enumerate("xyz")]
    columns += [(name, np.asarray(values).reshape(-1)) for name, values in fields.items()]
    dtype = np.dtype([(name, values.dtype.newbyteorder("<")) for name, values in columns])
    table = np.zeros(len(points), dtype=dtype)
    for name, values in columns:
        table[name] = values
    code = {v: k for k, v in _DTYPES.items()}
    point_fields = [make("sensor_msgs/msg/PointField", name=name, offset=dtype.fields[name][1],
                         datatype=code[dtype.fields[name][0].str[1:]], count=1) for name, _ in columns]
    return make("sensor_msgs/msg/PointCloud2", header=header(nanoseconds_, frame), height=1, width=len(points),
                fields=point_fields, is_bigendian=False, point_step=dtype.itemsize,
                row_step=dtype.itemsize * len(points), data=table.view(np.uint8).copy(), is_dense=True)


def cloud_fields(message) -> dict[str, np.ndarray]:
    """Every numeric field of a PointCloud2 by name, as (N,) arrays (invalid rows of an unorganised cloud kept)."""
    if message.is_bigendian:
        raise InputFileError("big-endian PointCloud2 data is not supported; convert the bag to little-endian")
    dtype = {}
    for field in message.fields:
        if field.datatype not in _DTYPES:
            raise InputFileError(f"PointCloud2 field {field.name!r} has unknown datatype {field.datatype}")
        dtype[field.name] = (np.dtype(_DTYPES[field.datatype]).newbyteorder("<"), field.offset)
    table = np.ndarray(message.height * message.width, np.dtype({"names": list(dtype),
                                                                 "formats": [d for d, _ in dtype.values()],
                                                                 "offsets": [o for _, o in dtype.values()],
                                                                 "itemsize": message.point_step}),
                       np.asarray(message.data, dtype=np.uint8).tobytes())
    return {name: table[name] for name in dtype}


def cloud_points(message) -> np.ndarray:
    """(N, 3) float64 x, y, z of a PointCloud2 (rows with a non-finite coordinate dropped); InputFileError naming
    the fields it has when x, y or z is missing."""
    fields = cloud_fields(message)
    missing = [axis for axis in "xyz" if axis not in fields]
    if missing:
        raise InputFileError(f"PointCloud2 on frame {message.header.frame_id!r} has no {', '.join(missing)} field "
                             f"(its fields: {', '.join(fields) or 'none'}); need x, y and z")
    points = np.stack([fields[axis].astype(np.float64) for axis in "xyz"], axis=1)
    return points[np.isfinite(points).all(axis=1)]


def pose_msg(T: np.ndarray):
    """A ``geometry_msgs/Pose`` of a (4, 4) transform."""
    x, y, z, w = Rotation.from_matrix(T[:3, :3]).as_quat()
    return make("geometry_msgs/msg/Pose", position=make("geometry_msgs/msg/Point", x=T[0, 3], y=T[1, 3], z=T[2, 3]),
                orientation=make("geometry_msgs/msg/Quaternion", x=x, y=y, z=z, w=w))


def matrix(position, orientation) -> np.ndarray:
    """(4, 4) transform of a position (x, y, z) and a quaternion (x, y, z, w) message pair."""
    T = np.eye(4)
    T[:3, :3] = Rotation.from_quat([orientation.x, orientation.y, orientation.z, orientation.w]).as_matrix()
    T[:3, 3] = [position.x, position.y, position.z]
    return T


def pose_stamped(T: np.ndarray, nanoseconds_: int, frame: str = WORLD):
    return make("geometry_msgs/msg/PoseStamped", header=header(nanoseconds_, frame), pose=pose_msg(T))


def transform_stamped(T: np.ndarray, nanoseconds_: int, parent: str, child: str):
    x, y, z, w = Rotation.from_matrix(T[:3, :3]).as_quat()
    transform = make("geometry_msgs/msg/Transform",
                     translation=make("geometry_msgs/msg/Vector3", x=T[0, 3], y=T[1, 3], z=T[2, 3]),
                     rotation=make("geometry_msgs/msg/Quaternion", x=x, y=y, z=z, w=w))
    return make("geometry_msgs/msg/TransformStamped", header=header(nanoseconds_, parent), child_frame_id=child,
                transform=transform)


def tf_message(transforms: list):
    return make("tf2_msgs/msg/TFMessage", transforms=transforms)


def path_msg(waypoints: np.ndarray, nanoseconds_: int):
    """A ``nav_msgs/Path`` through (W, 3) world-frame waypoints."""
    poses = []
    for p in np.asarray(waypoints, dtype=np.float64).reshape(-1, 3):
        T = np.eye(4)
        T[:3, 3] = p
        poses.append(pose_stamped(T, nanoseconds_))
    return make("nav_msgs/msg/Path", header=header(nanoseconds_), poses=poses)


def view_markers(candidates: np.ndarray, chosen: int | None, nanoseconds_: int):
    """A ``visualization_msgs/MarkerArray``: one arrow per (K, 4, 4) candidate pose along its optical axis, the
    chosen one green and larger, the others grey."""
    markers = []
    for i, T in enumerate(np.asarray(candidates, dtype=np.float64).reshape(-1, 4, 4)):
        arrow = T.copy()
        arrow[:3, :3] = T[:3, :3] @ R_BASE_OPTICAL.T  # a marker arrow points along its x axis
        big = i == chosen
        color = make("std_msgs/msg/ColorRGBA", r=0.1 if big else 0.6, g=0.8 if big else 0.6, b=0.1 if big else 0.6,
                     a=1.0 if big else 0.6)
        scale = make("geometry_msgs/msg/Vector3", x=1.5 if big else 1.0, y=0.15 if big else 0.08,
                     z=0.15 if big else 0.08)
        markers.append(make("visualization_msgs/msg/Marker", header=header(nanoseconds_), ns="candidates", id=i,
                            type=0, action=0, pose=pose_msg(arrow), scale=scale, color=color))
    return make("visualization_msgs/msg/MarkerArray", markers=markers)
