"""Typed experiment configs: what one NBV episode runs with (scene, sensor, planner and its options, episode).

An :class:`Experiment` holds everything a worker process (or a Ray task) needs to rebuild the episode, is JSON
round-trippable (results record it, and a benchmark refuses to resume episodes run with another one), and is
built by :mod:`prednbv.experiments.presets` or by hand:

>>> exp = Experiment(SceneConfig(object_class="rocket", size=10.0), PlannerConfig("frontier"))
"""

from __future__ import annotations

import numbers
import types
import typing
from dataclasses import asdict, dataclass, field, is_dataclass, replace
from pathlib import Path

import numpy as np

from prednbv.errors import ConfigError, InvalidSceneConfig
from prednbv.limits import MAX_OBSTACLES, check_count, check_rays, check_seed, check_size, check_type
from prednbv.planning.episode import EpisodeConfig

DEFAULT_CAMERA = (320, 240)
"""Depth-camera resolution of run, benchmark and demo (90° FOV): fine enough that one view samples every voxel it
sees, and an episode takes seconds on 2 cores."""


@dataclass(frozen=True)
class SceneConfig:
    """The world of an episode: one target (a procedural class or a mesh file) and its obstacles."""

    object_class: str | None = None
    """A procedural class (:data:`prednbv.objects.CLASSES`); exactly one of it and ``mesh``."""
    mesh: str | None = None
    """A mesh file (OBJ, PLY, STL, OFF, GLB/GLTF) or a ShapeNetCore model folder."""
    size: float | None = None
    """Rescale the target so its largest side is this many metres (None: as generated / as in the file)."""
    up: str = "z"
    """Which axis of the mesh file is up ('x', 'y' or 'z')."""
    obstacles: int | str = 0
    """Number of random obstacles around the target, or a preset name ('airport': hangar + control tower)."""
    seed: int = 0
    """Seed of the object instance and the obstacle layout."""
    family: str | None = None
    """A procedural class's family (e.g. 'airliner'; 'classic': the class as before families existed); None: drawn
    from the seed."""
    name: str | None = None
    """The object instance's name in tables (None: ``<class>-<seed>`` or the mesh file's stem)."""
    category: str | None = None
    """The class it counts under in tables (None: ``object_class``, or 'mesh')."""

    def __post_init__(self):
        from prednbv.scene.build import OBSTACLE_PRESETS

        if (self.object_class is None) == (self.mesh is None):
            raise InvalidSceneConfig("give exactly one of an object class and a mesh file")
        if self.up not in ("x", "y", "z"):
            raise InvalidSceneConfig(f"up must be 'x', 'y' or 'z', got {self.up!r}")
        if isinstance(self.obstacles, str) and self.obstacles not in OBSTACLE_PRESETS:
            raise InvalidSceneConfig(f"obstacles must be a number >= 0 or one of {', '.join(OBSTACLE_PRESETS)}, "
                                     f"got {self.obstacles!r}")
        if not isinstance(self.obstacles, str):
            check_count("obstacles", self.obstacles, MAX_OBSTACLES, low=0)
        check_seed("scene seed", self.seed)
        check_size("size", self.size)
        if self.mesh is not None and self.family is not None:
            raise InvalidSceneConfig(f"a family ({self.family!r}) is for a procedural object class, not a mesh "
                                     "file; drop --family")

    @property
    def label(self) -> str:
        """The name tables use."""
        if self.name:
            return self.name
        if self.object_class is not None:
            return f"{self.object_class}-{self.seed}"
        return Path(self.mesh).stem

    @property
    def group(self) -> str:
        """The class tables group it under."""
        return self.category or self.object_class or "mesh"

    def build(self):
        """The :class:`~prednbv.scene.scene.Scene`."""
        from prednbv.scene.build import make_scene

        return make_scene(object_class=self.object_class, mesh=self.mesh, size=self.size, up=self.up,
                          obstacles=self.obstacles, seed=self.seed, name=self.label, family=self.family)


SENSOR_KINDS = ("camera", "lidar")


@dataclass(frozen=True)
class SensorConfig:
    """The robot's sensor: a depth camera (a pinhole, z-depth, optical frame) or a LiDAR held level as on a UAV
    (a Velodyne VLP-16 by default), with optional range noise, dropout and pose error (none by default)."""

    camera: tuple[int, int] = DEFAULT_CAMERA
    """Depth-camera resolution (width, height) in pixels."""
    fov: float = 90.0
    """Depth-camera horizontal field of view in degrees."""
    kind: str = "camera"
    """'camera' (a depth camera aimed at each view's target) or 'lidar' (a rotating LiDAR, level, facing it)."""
    lidar_channels: int = 16
    """LiDAR lasers, spread evenly over ``lidar_fov`` (VLP-16: 16)."""
    lidar_fov: float = 30.0
    """LiDAR vertical field of view in degrees, centred on its level plane (VLP-16: ±15°)."""
    lidar_step: float = 0.2
    """LiDAR azimuth step in degrees over a 360° sweep (VLP-16 at 10 Hz: 0.2)."""
    lidar_tilt: float = 0.0
    """LiDAR mount pitch in degrees, forward axis down (0: level)."""
    range_noise: float = 0.0
    """Standard deviation of each measured range, as a fraction of it (0.01: 1 %)."""
    dropout: float = 0.0
    """Probability that a ray returns nothing."""
    pose_error: tuple[float, float] = (0.0, 0.0)
    """Per-capture pose error: the standard deviation of the position (metres, each axis) and of the rotation
    angle (degrees); the map and the observed cloud see it, the flown path does not."""

    def __post_init__(self):
        if len(self.camera) != 2:
            raise ConfigError(f"camera must be (width, height) in pixels, got {self.camera!r}")
        object.__setattr__(self, "camera", check_rays("camera", *self.camera))
        if not (np.isfinite(self.fov) and 0 < self.fov < 180):
            raise ConfigError(f"fov must be in (0, 180) degrees, got {self.fov!r}")
        from prednbv.errors import check_choice

        check_choice("sensor kind", self.kind, SENSOR_KINDS)
        if len(tuple(self.pose_error)) != 2:
            raise ConfigError(f"pose_error must be (metres, degrees), got {self.pose_error!r}")
        object.__setattr__(self, "pose_error", tuple(float(v) for v in self.pose_error))
        self.build()  # the sensor's, noise's and pose error's own checks, in one line each
        self.pose_error_model()

    def noise(self):
        """The :class:`~prednbv.sensors.Noise` of every capture."""
        from prednbv.sensors import Noise

        return Noise(dropout=self.dropout, range_fraction=self.range_noise)

    def pose_error_model(self):
        """The :class:`~prednbv.sensors.PoseError` of every capture."""
        from prednbv.sensors import PoseError

        return PoseError(*self.pose_error)

    def build(self):
        from prednbv.sensors import DepthCamera, Lidar

        if self.kind == "lidar":
            return Lidar(self.lidar_channels, self.lidar_fov, self.lidar_step, noise=self.noise(), level=True,
                         tilt_deg=self.lidar_tilt)
        return DepthCamera(*self.camera, fov_deg=self.fov, noise=self.noise())

    @property
    def label(self) -> str:
        """The sensor in a line: 'camera 320x240', 'lidar 16ch 30° 0.2°', with its noise and pose error if any."""
        name = f"camera {self.camera[0]}x{self.camera[1]}" if self.kind == "camera" else \
            f"lidar {self.lidar_channels}ch {self.lidar_fov:g}° {self.lidar_step:g}°" + \
            (f" tilt {self.lidar_tilt:g}°" if self.lidar_tilt else "")
        extras = [f"noise {self.range_noise:.0%}" if self.range_noise else "",
                  f"dropout {self.dropout:.0%}" if self.dropout else "",
                  "pose error {:g} m {:g}°".format(*self.pose_error) if any(self.pose_error) else ""]
        return ", ".join([name] + [e for e in extras if e])

    def to_json(self) -> dict:
        return {**asdict(self), "camera": list(self.camera), "pose_error": list(self.pose_error)}

    @classmethod
    def from_json(cls, data: dict) -> SensorConfig:
        """The config :meth:`to_json` wrote (a result saved before LiDARs and noise: a noise-free camera)."""
        from prednbv.planning.episode.record import known_fields

        data = known_fields(cls, data, "SensorConfig")
        return cls(**{**data, "camera": tuple(data.get("camera", DEFAULT_CAMERA)),
                      "pose_error": tuple(data.get("pose_error", (0.0, 0.0)))})


@dataclass(frozen=True)
class PlannerConfig:
    """Which planner, its options and its completer."""

    name: str = "prednbv"
    """A registered planner (:data:`prednbv.planning.PLANNERS`)."""
    options: tuple[tuple[str, object], ...] = ()
    """Fields of the planner's options (:class:`prednbv.planning.PlannerSpec` ``options``) set on its defaults as
    (name, value) pairs; a dotted name sets a field of a nested layer's options ('consensus.remaining'), a layer's
    own name takes None (off) or True (on, its defaults); ('release', True) starts from the planner's 'release'
    preset instead."""
    checkpoint: str | None = None
    """A PoinTr checkpoint for the planners that predict with a completer (None: the shipped PoinTr-C)."""
    label: str | None = None
    """The planner's name in tables and episode files (None: ``name``), e.g. an ablation's variant."""

    def __post_init__(self):
        from prednbv.planning import planner_spec

        spec = planner_spec(self.name)
        object.__setattr__(self, "options", tuple((str(k), v) for k, v in self.options))
        object.__setattr__(self, "label", self.label or self.name)
        if self.checkpoint is not None and spec.needs != "completer":
            raise ConfigError(f"planner {self.name} predicts with no completer and reads no checkpoint; drop "
                              "--checkpoint or choose a planner that predicts (prednbv, prednbv-paper)")
        self.built_options()

    def built_options(self):
        """The options dataclass instance (None for planners without options); ConfigError for a bad field."""
        return build_options(self.name, self.options)


def planner_takes(planner: str, key: str) -> bool:
    """Whether planner ``planner`` takes option ``key`` (a field, a dotted layer field, or 'release')."""
    from prednbv.planning import planner_spec

    spec = planner_spec(planner)
    if key == "release":
        return "release" in spec.presets
    cls = spec.options
    for part in key.split("."):
        hints = typing.get_type_hints(cls) if cls is not None and is_dataclass(cls) else {}
        if part not in hints:
            return False
        cls = _nested(hints[part])
    return True


def build_options(planner: str, pairs):
    """The options planner ``planner`` runs with: its defaults (or its 'release' preset, for a ``('release',
    True)`` pair) with the (name, value) ``pairs`` set, each value type-checked against the field's annotation."""
    from prednbv.planning import planner_spec

    spec = planner_spec(planner)
    values = dict(pairs)
    release = values.pop("release", False)
    if spec.options is None:
        if values or release:
            raise ConfigError(f"planner {planner} takes no options, got {', '.join(k for k, _ in pairs)}")
        return None
    options = spec.preset("release") if release is True else spec.default_options()
    for key, value in values.items():
        options = _set(options, key.split("."), value, key)
    return options


def _set(options, path: list[str], value, key: str):
    """``options`` with the field at ``path`` set to ``value`` (a nested layer that is off starts from its
    defaults)."""
    cls = type(options)
    hints = typing.get_type_hints(cls)
    if path[0] not in hints:
        known = ", ".join(sorted(hints))
        raise ConfigError(f"unknown planner option {key!r}; {cls.__name__} has: {known}")
    nested = _nested(hints[path[0]])
    if len(path) == 1:
        return replace(options, **{path[0]: _typed(cls.__name__, path[0], value, hints[path[0]], nested)})
    if nested is None:
        raise ConfigError(f"planner option {key!r}: {cls.__name__}.{path[0]} has no fields")
    inner = getattr(options, path[0]) or nested()
    return replace(options, **{path[0]: _set(inner, path[1:], value, key)})


def _nested(hint):
    """The options dataclass a field's annotation holds (None if it holds plain values)."""
    kinds = typing.get_args(hint) if typing.get_origin(hint) in (typing.Union, types.UnionType) else (hint,)
    return next((k for k in kinds if is_dataclass(k)), None)


def _typed(owner: str, name: str, value, hint, nested=None):
    """``value`` if it fits the annotation ``hint`` (ints pass for floats; a layer takes None/False for off and
    True for its defaults); ConfigError otherwise."""
    if nested is not None:
        if value is None or value is False:
            return None
        if value is True:
            return nested()
        raise ConfigError(f"{owner}.{name} is a layer: give true (on), none (off) or one of its fields as "
                          f"{name}.FIELD=VALUE, got {value!r}")
    allowed = typing.get_args(hint) if typing.get_origin(hint) in (typing.Union, types.UnionType) else (hint,)
    for kind in allowed:
        if kind is type(None) and value is None:
            return None
        if kind is bool and isinstance(value, bool):
            return value
        if kind is int and isinstance(value, numbers.Integral) and not isinstance(value, bool):
            return int(value)
        if kind is float and isinstance(value, numbers.Real) and not isinstance(value, bool):
            return float(value)
        if kind is str and isinstance(value, str):
            return value
    names = " or ".join("none" if k is type(None) else k.__name__ for k in allowed)
    raise ConfigError(f"{owner}.{name} must be {names}, got {value!r}")


@dataclass(frozen=True)
class Experiment:
    """One NBV episode, fully described."""

    scene: SceneConfig
    """The world."""
    planner: PlannerConfig = PlannerConfig()
    """Who picks the views."""
    sensor: SensorConfig = SensorConfig()
    """What captures them."""
    episode: EpisodeConfig = field(default_factory=EpisodeConfig)
    """How the episode runs (view budget, stop rule, map resolution, seed, ...)."""

    def __post_init__(self):
        for name, kind in (("scene", SceneConfig), ("planner", PlannerConfig), ("sensor", SensorConfig),
                           ("episode", EpisodeConfig)):
            check_type(f"Experiment.{name}", getattr(self, name), kind, f"pass a {kind.__name__}(...)")

    @property
    def seed(self) -> int:
        return self.episode.seed

    def to_json(self) -> dict:
        """JSON of every field; the planner's entry also holds ``resolved``, every option it runs with (so a
        result says exactly what ran, and a benchmark notices when a default changed under saved episodes)."""
        built = self.planner.built_options()
        planner = {**asdict(self.planner), "options": dict(self.planner.options),
                   "resolved": None if built is None else asdict(built)}
        return {"scene": asdict(self.scene), "planner": planner,
                "sensor": self.sensor.to_json(),
                "episode": self.episode.to_json()}

    @classmethod
    def from_json(cls, data: dict) -> Experiment:
        planner = {k: v for k, v in data["planner"].items() if k != "resolved"}
        planner["options"] = tuple(planner.get("options", {}).items())
        return cls(SceneConfig(**data["scene"]), PlannerConfig(**planner),
                   SensorConfig.from_json(data["sensor"]),
                   EpisodeConfig.from_json(data["episode"]))

    def with_episode(self, **changes) -> Experiment:
        """A copy whose :class:`EpisodeConfig` has ``changes``."""
        return replace(self, episode=replace(self.episode, **changes))


def json_equal(a: dict, b: dict) -> bool:
    """Whether two ``to_json`` dicts describe the same experiment (floats compared exactly, arrays by value)."""
    return _canon(a) == _canon(b)


def _canon(value):
    if isinstance(value, dict):
        return {k: _canon(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_canon(v) for v in value]
    return value
