"""rosbag2 in and out (MCAP or sqlite3) with the ``rosbags`` library, streamed message by message.

:class:`EpisodeBag` writes an episode as it flies (an observer of :func:`~prednbv.planning.episode.run_episode`):
every capture as ``PointCloud2`` in the world frame (exact float64 x, y, z and a ``label`` field, 0 on the
target) with the rays that hit nothing on ``/prednbv/misses``, the sensor pose as TF (``world`` ->
``base_link`` -> ``sensor_optical``) and ``PoseStamped``, the flown path as ``nav_msgs/Path``, the prediction as
``PointCloud2`` and the candidate views with the chosen one as ``MarkerArray``; ``/prednbv/session`` holds what a
replay needs to plan as the episode did. :func:`read_captures` reads captures back from any bag with clouds and
poses (``PoseStamped``, ``Odometry`` or TF).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Iterator, NamedTuple

import numpy as np

from prednbv.errors import InputFileError, OutputError
from prednbv.planning.session import Capture
from prednbv.ros import messages as m

CAPTURE, MISSES, POSE, PATH, PREDICTION, VIEWS, SESSION = (
    "/prednbv/capture", "/prednbv/misses", "/prednbv/sensor_pose", "/prednbv/path", "/prednbv/prediction",
    "/prednbv/views", "/prednbv/session")
SENSOR_FRAME = "sensor_optical"
STEP_NS = 10**9
"""Captures are one second apart in a written episode."""
POSE_TYPES = ("geometry_msgs/msg/PoseStamped", "nav_msgs/msg/Odometry")


class BagWriter:
    """A rosbag2 being written: ``write(topic, typename, message, nanoseconds)``; MCAP storage by default."""

    def __init__(self, path, storage: str = "mcap"):
        from rosbags.rosbag2 import StoragePlugin, Writer

        path = Path(path)
        if path.exists():
            raise OutputError(f"{path} exists; a bag is written into a new folder")
        plugin = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}[storage]
        self.path, self.writer, self.connections = path, Writer(path, version=9, storage_plugin=plugin), {}
        self.writer.open()

    def write(self, topic: str, typename: str, message, nanoseconds: int) -> None:
        if topic not in self.connections:
            self.connections[topic] = self.writer.add_connection(topic, typename, typestore=m.typestore())
        data = m.typestore().serialize_cdr(message, typename)
        self.writer.write(self.connections[topic], int(nanoseconds), data)

    def close(self) -> None:
        self.writer.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class EpisodeBag:
    """Writes an episode to a bag as it flies: call with each new step (an observer of ``run_episode``)."""

    def __init__(self, path, storage: str = "mcap"):
        self.bag = BagWriter(path, storage)

    def start(self, runner) -> None:
        """Record what a replay needs: the session settings, the planner and the seed."""
        s = runner.settings()
        settings = {k: (np.asarray(v).tolist() if isinstance(v, np.ndarray) else v) for k, v in s.__dict__.items()}
        text = json.dumps({"settings": settings, "planner": runner.planner.name, "seed": runner.config.seed,
                           "sensor": sensor_json(runner.sensor)})
        self.bag.write(SESSION, "std_msgs/msg/String", m.make("std_msgs/msg/String", data=text), 0)
        self.bag.write("/tf_static", "tf2_msgs/msg/TFMessage", m.tf_message([m.transform_stamped(
            _base_optical(), 0, m.BASE, SENSOR_FRAME)]), 0)

    def __call__(self, runner, frame, decision) -> None:
        """Write the capture just taken (``frame``) and the decision that led there (None for the start)."""
        step = runner.record_.steps[-1]
        t = (step.step + 1) * STEP_NS
        T = step.pose
        self.bag.write("/tf", "tf2_msgs/msg/TFMessage",
                       m.tf_message([m.transform_stamped(T @ np.linalg.inv(_base_optical()), t, m.WORLD, m.BASE)]), t)
        self.bag.write(POSE, "geometry_msgs/msg/PoseStamped", m.pose_stamped(T, t), t)
        self.bag.write(PATH, "nav_msgs/msg/Path", m.path_msg(step.waypoints, t), t)
        self.bag.write(MISSES, "sensor_msgs/msg/PointCloud2", m.point_cloud2(frame.misses, t, exact=True), t)
        self.bag.write(CAPTURE, "sensor_msgs/msg/PointCloud2",  # after its misses: a reader streams in order
                       m.point_cloud2(frame.points, t, exact=True, label=np.asarray(frame.labels, np.int32)), t)
        if decision is not None and decision.prediction is not None:
            self.bag.write(PREDICTION, "sensor_msgs/msg/PointCloud2", m.point_cloud2(decision.prediction, t), t)
        if decision is not None:
            self.bag.write(VIEWS, "visualization_msgs/msg/MarkerArray",
                           m.view_markers(decision.candidates, decision.index, t), t)

    def close(self) -> None:
        self.bag.close()


SENSOR_FIELDS = {"DepthCamera": ("width", "height", "fov_deg", "min_range", "max_range"),
                 "Lidar": ("channels", "vertical_fov_deg", "azimuth_step_deg", "min_range", "max_range",
                           "optical_mount", "level", "tilt_deg")}
"""The constructor arguments that rebuild each sensor model."""


def sensor_json(sensor) -> dict:
    """The sensor model as JSON (``kind`` and its constructor arguments), for :func:`sensor_from_json`."""
    kind = type(sensor).__name__
    return {"kind": kind, **{k: getattr(sensor, k) for k in SENSOR_FIELDS.get(kind, ())}}


def sensor_from_json(data: dict):
    """The sensor model :func:`sensor_json` wrote."""
    from prednbv import sensors

    kind = data.get("kind")
    if kind not in SENSOR_FIELDS:
        raise InputFileError(f"unknown sensor model {kind!r} in the bag's session; known: {', '.join(SENSOR_FIELDS)}")
    return getattr(sensors, kind)(**{k: data[k] for k in SENSOR_FIELDS[kind]})


def _base_optical() -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = m.R_BASE_OPTICAL
    return T


class Recorded(NamedTuple):
    """One capture read from a bag."""

    nanoseconds: int
    capture: Capture
    T_world_sensor: np.ndarray


def topics(path) -> dict[str, str]:
    """Every topic of a bag and its message type."""
    with _reader(path) as reader:
        return {c.topic: c.msgtype for c in reader.connections}


def session_meta(path) -> dict | None:
    """The ``/prednbv/session`` record of a bag prednbv wrote (None for other bags)."""
    with _reader(path) as reader:
        chosen = [c for c in reader.connections if c.topic == SESSION]
        for connection, _, raw in reader.messages(connections=chosen):
            return json.loads(m.typestore().deserialize_cdr(raw, connection.msgtype).data)
    return None


def read_captures(path, cloud_topic: str | None = None, pose_topic: str | None = None,
                  misses_topic: str | None = None, world: str = m.WORLD, sensor_frame: str | None = None,
                  depth_topic: str | None = None, info_topic: str | None = None,
                  progress: bool = False) -> Iterator[Recorded]:
    """Captures of a bag, streamed in time order: each ``PointCloud2`` on ``cloud_topic`` (default: prednbv's
    capture topic, else the bag's only cloud topic), or each depth ``Image`` on ``depth_topic`` (32FC1 metres or
    16UC1 millimetres, unprojected with the latest ``CameraInfo`` on ``info_topic``), in the world frame with the
    sensor pose at its stamp, from ``pose_topic`` (PoseStamped or Odometry; default: prednbv's pose topic, else the
    only pose topic) or else from TF (``sensor_frame``, default the message's frame, to ``world``). A cloud's
    ``label`` field marks the target (0); without one every point is the target."""
    from tqdm import tqdm

    with _reader(path) as reader:
        kinds = {c.topic: c.msgtype for c in reader.connections}
        if depth_topic is None:
            source = _pick(kinds, cloud_topic, CAPTURE, ("sensor_msgs/msg/PointCloud2",), "cloud", path)
        else:
            source = _pick(kinds, depth_topic, "", ("sensor_msgs/msg/Image",), "depth", path)
            info_topic = _pick(kinds, info_topic, "", ("sensor_msgs/msg/CameraInfo",), "info", path)
        pose_topic = _pick(kinds, pose_topic, POSE, POSE_TYPES, "pose", path, required=False)
        misses_topic = misses_topic or (MISSES if MISSES in kinds else None)
        wanted = {source, info_topic, pose_topic, misses_topic, "/tf", "/tf_static"} & set(kinds)
        tf, pose, misses, info = _Transforms(world), None, {}, None
        count = sum(c.msgcount for c in reader.connections if c.topic == source)
        bar = tqdm(total=count, desc="captures", unit="capture", disable=not progress)
        for connection, _, raw in reader.messages(connections=[c for c in reader.connections if c.topic in wanted]):
            message = _decode(raw, connection, path)
            if connection.topic in ("/tf", "/tf_static"):
                tf.add(message)
            elif connection.topic == pose_topic:
                pose = _pose(message)
            elif connection.topic == misses_topic:
                misses[m.nanoseconds(message.header)] = message
            elif connection.topic == info_topic:
                info = message
            elif connection.topic == source:
                bar.update()
                if depth_topic is None:
                    yield _recorded(message, tf, pose, misses, world, sensor_frame)
                else:
                    yield _depth(message, info, tf, pose, world, sensor_frame, path)
        bar.close()


def _depth(message, info, tf, pose, world, sensor_frame, path) -> Recorded:
    """A depth image as a capture, unprojected with the camera's intrinsics."""
    if info is None:
        raise InputFileError(f"{path}: a depth image at {m.nanoseconds(message.header)} ns comes before any "
                             "CameraInfo; need the camera's intrinsics first")
    scale = {"32FC1": ("<f4", 1.0), "16UC1": ("<u2", 1e-3)}.get(message.encoding)
    if scale is None:
        raise InputFileError(f"{path}: depth encoding {message.encoding!r} is not read; need 32FC1 (metres) or "
                             "16UC1 (millimetres)")
    rows = np.asarray(message.data, np.uint8).reshape(message.height, message.step)
    depth = rows[:, :message.width * np.dtype(scale[0]).itemsize].copy().view(scale[0]).astype(np.float64) * scale[1]
    T = pose if pose is not None else tf.lookup(sensor_frame or message.header.frame_id or world)
    capture = Capture.from_depth(depth, np.asarray(info.k, dtype=np.float64).reshape(3, 3), T)
    return Recorded(m.nanoseconds(message.header), capture, T)


def _recorded(message, tf, pose, misses, world, sensor_frame) -> Recorded:
    t = m.nanoseconds(message.header)
    fields = m.cloud_fields(message)
    points = m.cloud_points(message)
    finite = np.isfinite(np.stack([fields[a] for a in "xyz"], axis=1)).all(axis=1)
    labels = fields["label"][finite].astype(np.int32) if "label" in fields else np.zeros(len(points), np.int32)
    frame = message.header.frame_id or world
    if frame != world:
        T = tf.lookup(frame)
        points = points @ T[:3, :3].T + T[:3, 3]
    T_world_sensor = pose if pose is not None else tf.lookup(sensor_frame or frame)
    free = misses.pop(t, None)
    return Recorded(t, Capture(points, labels, T_world_sensor[:3, 3], None if free is None else
                               m.cloud_points(free)), T_world_sensor)


def _pose(message) -> np.ndarray:
    pose = message.pose.pose if hasattr(message, "twist") else message.pose  # Odometry or PoseStamped
    return m.matrix(pose.position, pose.orientation)


class _Transforms:
    """The latest TF transform of every child frame, composed to the world frame on request."""

    def __init__(self, world: str):
        self.world, self.parent = world, {}

    def add(self, message) -> None:
        for t in message.transforms:
            self.parent[t.child_frame_id] = (t.header.frame_id, m.matrix(t.transform.translation,
                                                                         t.transform.rotation))

    def lookup(self, frame: str) -> np.ndarray:
        """(4, 4) T_world_frame; InputFileError naming the frames known when the chain does not reach the world."""
        T, seen = np.eye(4), frame
        while seen != self.world:
            if seen not in self.parent:
                known = ", ".join(sorted(set(self.parent) | {p for p, _ in self.parent.values()})) or "none"
                raise InputFileError(f"no TF from {frame!r} to {self.world!r} at this point of the bag (frames: "
                                     f"{known}); pass --pose-topic or --sensor-frame")
            parent, T_parent_child = self.parent[seen]
            T, seen = T_parent_child @ T, parent
        return T


def _pick(kinds: dict, topic, default: str, types: tuple, what: str, path, required: bool = True):
    """The topic to read ``what`` from: ``topic`` if given, else ``default``, else the only one of ``types``."""
    listing = ", ".join(f"{t} ({k.split('/')[-1]})" for t, k in sorted(kinds.items())) or "none"
    if topic is not None:
        if kinds.get(topic) not in types:
            have = "absent" if topic not in kinds else f"of type {kinds[topic]}"
            raise InputFileError(f"{path}: topic {topic} is {have}; need {' or '.join(types)} (its topics: {listing})")
        return topic
    if default in kinds:
        return default
    matching = [t for t, k in kinds.items() if k in types]
    if len(matching) == 1:
        return matching[0]
    if not required and not matching:
        return None
    raise InputFileError(f"{path}: {'no' if not matching else 'several'} {what} topics ({' or '.join(types)}); "
                         f"choose one with --{what}-topic (its topics: {listing})")


def _decode(raw, connection, path):
    if connection.ext.serialization_format != "cdr":
        raise InputFileError(f"{path}: topic {connection.topic} is encoded as "
                             f"{connection.ext.serialization_format!r}; only CDR (ROS 2) is read")
    try:
        return m.typestore().deserialize_cdr(raw, connection.msgtype)
    except Exception as exc:  # a corrupt message: name it, not the decoder's internals
        raise InputFileError(f"{path}: a {connection.msgtype} message on {connection.topic} does not decode "
                             f"({type(exc).__name__})") from None


def _reader(path):
    from rosbags.rosbag2 import Reader

    path = Path(path)
    if not path.exists():
        raise InputFileError(f"{path}: no such bag (a rosbag2 folder, or an .mcap file)")
    try:
        reader = Reader(path)
        reader.open()
    except Exception as exc:  # rosbags raises its own errors for missing metadata, unknown storage, ...
        raise InputFileError(f"{path}: not a readable rosbag2 ({exc})") from None
    return _Opened(reader)


class _Opened:
    def __init__(self, reader):
        self.reader = reader

    def __enter__(self):
        return self.reader

    def __exit__(self, *exc):
        self.reader.close()
