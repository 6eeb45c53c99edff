"""The episode loop: start with a view of the object, then plan, fly, capture, until the stop rule.

``run_episode(scene, planner, sensor, config)`` runs a whole episode; :class:`EpisodeRunner` is the same loop one
step at a time (``reset()``, ``step(decision)`` or ``step_to(index)``) for the Gymnasium environment. Every flown
segment is checked against the true meshes and collisions are counted.
"""

from __future__ import annotations

import json
import numbers
import time
from dataclasses import MISSING, asdict, dataclass, field, fields
from pathlib import Path

import numpy as np

from prednbv.errors import ConfigError, PlanningError, RecordError
from prednbv.geometry import look_at
from prednbv.observation import ObservedCloud, coverage, new_surface
from prednbv.planning.base import STAGES, Planner, PlannerState, ViewDecision
from prednbv.planning.occupancy import OccupancyMap
from prednbv.planning.paths import path_length
from prednbv.provenance import machine
from prednbv.scene.scene import Scene, segments_collide

START_POLICIES = ("random", "fixed")


@dataclass
class EpisodeConfig:
    """How an episode runs. Lengths in metres; None means "derived from the target" as stated per field."""

    max_steps: int = 20
    """Views after the first before the episode stops."""
    stop_ratio: float = 0.95
    """Stop when points seen before / after a step >= this (the paper's rule; a planner may ask more before it
    stops, :meth:`~prednbv.planning.base.Planner.stop_reason`)."""
    voxel_size: float | None = None
    """Voxel of the points-seen metric; None: the target's largest extent / 100."""
    coverage_radius: float | None = None
    """Radius of the coverage metric; None: 2 × voxel_size."""
    surface_samples: int = 20000
    """Ground-truth surface samples for coverage."""
    map_resolution: float | None = None
    """OctoMap voxel edge; None: the target's largest extent / 50."""
    safety_radius: float | None = None
    """Distance paths keep from occupied voxels and target points; None: 2.5 × map_resolution."""
    collision_clearance: float | None = None
    """A flown segment nearer than this to a true mesh counts as a collision (the UAV's radius);
    None: safety_radius / 2."""
    unknown_traversable: bool = True
    """Whether paths may cross space never observed (MoveIt's default). The paper plans "through the observed
    space" (False), but with a 90° camera the space observed from one view is a cone that holds none of the
    neighbouring ring candidates, so most episodes would never leave the start view. Paths always keep the
    safety radius from observed and predicted target points and from occupied voxels, and inside the
    inspection box (below) fly observed-free space only, even when this is True."""
    inspection_box: bool = True
    """Give planners the target's bounding box as the inspection volume (an operator draws one around the object;
    the flight box is grown from it too): inside it, grown by the safety radius, paths fly only space observed
    free. False: unknown space is flown everywhere, and a path may cut through an unseen part of the target."""
    max_free_range: float | None = None
    """Rays that hit nothing clear free space up to this range; None: 3 × the target's bounding radius."""
    plan_time: float = 0.6
    """Seconds of RRT-Connect for all candidates of one decision."""
    start: str = "random"
    """Start pose policy: 'random' azimuth (from the seed) or 'fixed' (+x side), on a ring of radius
    ``start_distance`` × the target's bounding radius at its centre height, aimed at its centre."""
    start_distance: float = 1.5
    start_pose: np.ndarray | None = None
    """Explicit (4, 4) T_world_sensor start; overrides ``start``."""
    seed: int = 0
    """The episode's one seed (sensor noise, start pose, planner choices), a whole number >= 0."""

    def __post_init__(self):
        for name in ("max_steps", "seed"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 0:
                raise ConfigError(f"{name} must be a whole number >= 0, got {value!r}")
        if not 0 < self.stop_ratio <= 1:
            raise ConfigError(f"stop_ratio must be in (0, 1], got {self.stop_ratio}")
        for name in ("voxel_size", "coverage_radius", "map_resolution", "safety_radius", "collision_clearance",
                     "max_free_range"):
            value = getattr(self, name)
            if value is not None and not (np.isfinite(value) and value > 0):
                raise ConfigError(f"{name} must be positive metres or None, got {value}")
        if self.start not in START_POLICIES:
            raise ConfigError(f"start must be one of {START_POLICIES}, got {self.start!r}")
        if not (self.start_distance > 1.0 and self.plan_time > 0 and self.surface_samples > 0):
            raise ConfigError("need start_distance > 1 (× bounding radius), plan_time > 0 and surface_samples > 0")
        if self.start_pose is not None and np.shape(self.start_pose) != (4, 4):
            raise ConfigError(f"start_pose must be a (4, 4) transform, got shape {np.shape(self.start_pose)}")

    def resolved(self, scene: Scene) -> EpisodeConfig:
        """A copy with every None length derived from ``scene``'s target."""
        extent = float(np.ptp(scene.target.bounds, axis=0).max())
        c = EpisodeConfig(**{**asdict(self), "start_pose": self.start_pose})
        c.voxel_size = c.voxel_size or extent / 100
        c.coverage_radius = c.coverage_radius or 2 * c.voxel_size
        c.map_resolution = c.map_resolution or extent / 50
        c.safety_radius = c.safety_radius or 2.5 * c.map_resolution
        c.collision_clearance = c.collision_clearance or c.safety_radius / 2
        c.max_free_range = c.max_free_range or 3 * scene.target_radius
        return c

    def to_json(self) -> dict:
        d = asdict(self)
        d["start_pose"] = None if self.start_pose is None else np.asarray(self.start_pose).tolist()
        return d

    @classmethod
    def from_json(cls, data: dict) -> EpisodeConfig:
        """The config :meth:`to_json` wrote (unknown fields are a ConfigError)."""
        return cls(**_known_fields(cls, data, "EpisodeConfig"))


@dataclass
class StepRecord:
    """One view of an episode (step 0 is the start view, flown to by no path)."""

    step: int
    pose: np.ndarray
    waypoints: np.ndarray
    path_length: float
    distance: float
    points_seen: int
    new_points: int
    coverage: float
    index: int | None
    gain: float | None
    max_gain: float | None
    candidates: int
    reachable: int
    collisions: int
    timings: dict
    wall_s: float
    diagnostics: dict = field(default_factory=dict)
    """The decision's planner-specific figures (:attr:`ViewDecision.diagnostics`), e.g. Pred-NBV's trust."""
    new_surface: int | None = None
    """Of the capture's new points, those farther than the coverage radius from every point seen before: the new
    surface it added (None in records written before it was recorded)."""

    def to_json(self) -> dict:
        d = asdict(self)
        d["pose"], d["waypoints"] = self.pose.tolist(), self.waypoints.tolist()
        for key in ("gain", "max_gain"):
            d[key] = None if d[key] is None else float(d[key])
        return d

    @classmethod
    def from_json(cls, data: dict) -> StepRecord:
        d = _known_fields(cls, data, "step record")
        d["pose"] = np.asarray(d["pose"], np.float64).reshape(4, 4)
        d["waypoints"] = np.asarray(d["waypoints"], np.float64).reshape(-1, 3)
        return cls(**d)

    @property
    def position(self) -> np.ndarray:
        """(3,) where the view was taken, world frame."""
        return self.pose[:3, 3]


RECORD_SCHEMA = 2
"""Version of the episode-record JSON :meth:`EpisodeRecord.to_json` writes (``"schema"``)."""

ARRAY_FIELDS = ("observed_points", "last_prediction", "last_candidates", "trajectory")


@dataclass
class EpisodeRecord:
    """A whole episode: totals, per-step records, what it ran with and the arrays reports draw.

    The one owner of the episode schema: :meth:`to_json` / :meth:`from_json` (versioned by
    :data:`RECORD_SCHEMA`) are what ``prednbv run``, the benchmark, the reports and the Gymnasium env read and write.
    """

    planner: str
    """The planner's label in tables (its name, or a preset's name)."""
    scene: str
    """The scene's name."""
    seed: int
    points_seen: int = 0
    coverage: float = 0.0
    distance: float = 0.0
    views: int = 0
    collisions: int = 0
    wall_s: float = 0.0
    stop_reason: str = ""
    steps: list[StepRecord] = field(default_factory=list)
    config: dict = field(default_factory=dict)
    """The resolved :class:`EpisodeConfig` (``to_json``)."""
    object_name: str = ""
    """The name of the object instance in tables (default: the scene's name)."""
    object_class: str = ""
    """The class the object instance counts under in tables ('mesh' for a user's mesh)."""
    completer: str = ""
    """What predicted for the planner ('PoinTr-C (pointr_c_small.pth)', 'true surface', 'none', ...)."""
    experiment: dict = field(default_factory=dict)
    """The :class:`prednbv.experiments.Experiment` that produced it (``to_json``), when run through one."""
    observed_points: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    """(V, 3) the observed target cloud at the end, world frame."""
    last_prediction: np.ndarray | None = None
    """(P, 3) the last cloud views were scored against (None for planners without one)."""
    last_candidates: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    """(K, 3) positions of the last decision's candidates."""
    trajectory: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    """(T, 3) every flown waypoint in order, world frame."""
    machine: dict = field(default_factory=dict)
    """Where it ran (:func:`prednbv.provenance.machine`: CPU, Python and library versions; empty in older
    records): the same seed gives the same episode on one machine, not always across machines."""

    def __post_init__(self):
        self.object_name = self.object_name or self.scene

    def to_json(self, arrays: bool = False) -> dict:
        """JSON-serialisable record: ``schema``, totals, config and ``steps``; the point arrays too if ``arrays``."""
        d = {"schema": RECORD_SCHEMA, **{f.name: getattr(self, f.name) for f in fields(self)
                                         if f.name not in ARRAY_FIELDS and f.name != "steps"}}
        d["steps"] = [s.to_json() for s in self.steps]
        if arrays:
            d.update({k: None if getattr(self, k) is None else np.asarray(getattr(self, k)).tolist()
                      for k in ARRAY_FIELDS})
        return d

    @classmethod
    def from_json(cls, data: dict) -> EpisodeRecord:
        """The record :meth:`to_json` wrote; RecordError for another schema or missing fields."""
        if not isinstance(data, dict) or data.get("schema") != RECORD_SCHEMA:
            found = data.get("schema") if isinstance(data, dict) else type(data).__name__
            raise RecordError(f"not an episode record of schema {RECORD_SCHEMA} (found schema {found!r}); "
                              "rerun the episode with this prednbv")
        d = _known_fields(cls, {k: v for k, v in data.items() if k != "schema"}, "episode record")
        d["steps"] = [StepRecord.from_json(s) for s in d.get("steps", [])]
        for key in ARRAY_FIELDS:
            if d.get(key) is not None:
                d[key] = np.asarray(d[key], np.float64).reshape(-1, 3)
        return cls(**d)

    def save(self, path, arrays: bool = False) -> None:
        """Write :meth:`to_json` to ``path`` atomically (a reader never sees half a file)."""
        from prednbv.io import atomic_write_text

        atomic_write_text(path, json.dumps(self.to_json(arrays), indent=1))

    @classmethod
    def load(cls, path) -> EpisodeRecord:
        """Read a record :meth:`save` wrote; RecordError naming the file if it is truncated or not a record."""
        path = Path(path)
        try:
            return cls.from_json(json.loads(path.read_text()))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise RecordError(f"{path}: unreadable episode record ({exc}); delete it to rerun that episode") from None
        except RecordError as exc:
            raise RecordError(f"{path}: {exc}") from None


def _known_fields(cls, data: dict, what: str) -> dict:
    """``data`` restricted to the dataclass fields of ``cls``; RecordError naming unknown or missing ones."""
    if not isinstance(data, dict):
        raise RecordError(f"a {what} must be a JSON object, got {type(data).__name__}")
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(data) - known)
    if unknown:
        raise RecordError(f"unknown {what} field(s) {', '.join(unknown)}")
    required = {f.name for f in fields(cls) if f.default is MISSING and f.default_factory is MISSING}
    missing = sorted(required - set(data))
    if missing:
        raise RecordError(f"{what} lacks field(s) {', '.join(missing)}")
    return dict(data)


class EpisodeRunner:
    """The episode loop one step at a time.

    ``reset()`` takes the start view and returns the :class:`PlannerState`; ``step(decision)`` flies a
    planner's decision and captures; ``step_to(index)`` plans a path to ``candidates()[index]`` and steps.
    ``done`` and ``stop_reason`` tell when and why the episode ended; ``record()`` is the
    :class:`EpisodeRecord` so far.
    """

    def __init__(self, scene: Scene, planner: Planner, sensor, config: EpisodeConfig | None = None):
        if not isinstance(planner, Planner):
            raise ConfigError(f"planner must be a prednbv.planning.Planner, got {type(planner).__name__}")
        self.scene, self.planner, self.sensor = scene, planner, sensor
        self.config = (config or EpisodeConfig()).resolved(scene)
        self.state: PlannerState | None = None

    # ----------------------------------------------------------------- episode
    def reset(self) -> PlannerState:
        """Start a new episode from the configured start pose; PlanningError if it does not see the target."""
        c = self.config
        sensor_seed, planner_seed, start_seed = episode_seeds(c.seed)
        self._sensor_rng = np.random.default_rng(sensor_seed)
        self.planner.reset(np.random.default_rng(planner_seed))
        self._surface = self.scene.surface_samples(c.surface_samples, seed=c.seed)
        occupancy = OccupancyMap(c.map_resolution, c.max_free_range)
        self.state = PlannerState(ObservedCloud(c.voxel_size), occupancy, np.eye(4), np.zeros((0, 3)), 0,
                                  self.flight_bounds(), self.sensor, np.random.default_rng(planner_seed.spawn(1)[0]),
                                  c.safety_radius, c.unknown_traversable, c.plan_time,
                                  self.scene.target.bounds.copy() if c.inspection_box else None)
        self.record_ = EpisodeRecord(self.planner.name, self.scene.name, c.seed, config=c.to_json())
        self.done, self.stop_reason, self._decision = False, "", None
        self._wall0 = time.perf_counter()
        pose = self._start_pose(np.random.default_rng(start_seed))
        self._capture_and_record(pose, np.stack([pose[:3, 3]] * 2), None, {})
        return self.state

    def candidates(self) -> np.ndarray:
        """(K, 4, 4) the current planner's candidate poses (the Gymnasium action space)."""
        return self.planner.candidates(self.state)

    def step_to(self, index: int) -> StepRecord:
        """Plan a path to ``candidates()[index]`` and take that view (unreachable: the episode stops)."""
        t0 = time.perf_counter()
        poses = self.candidates()
        if not 0 <= int(index) < len(poses):
            raise ConfigError(f"candidate index must be in [0, {len(poses)}), got {index}")
        planner = self.state.path_planner(self.state.observed.points)
        path = planner.plan(self.state.position, poses[index, :3, 3], time_limit=self.state.plan_time)
        reachable = np.zeros(len(poses), dtype=bool)
        reachable[index] = path is not None
        timings = {"path_planning": time.perf_counter() - t0}
        if path is None:
            decision = ViewDecision(None, None, None, None, poses, np.zeros(len(poses)), reachable,
                                    reason=f"candidate {index} is unreachable", timings=timings)
        else:
            decision = ViewDecision(int(index), poses[index], None, path, poses, np.zeros(len(poses)), reachable,
                                    timings=timings)
        return self.step(decision)

    def step(self, decision: ViewDecision) -> StepRecord | None:
        """Fly ``decision``'s path, capture at its pose and update; None (and ``done``) if it has no view."""
        if self.done:
            raise PlanningError("the episode has ended; call reset() first")
        self._decision = decision
        if decision.index is None:
            self._stop(decision.reason or "no reachable candidate")
            return None
        return self._capture_and_record(decision.pose, decision.path.waypoints, decision, dict(decision.timings))

    def record(self) -> EpisodeRecord:
        """The :class:`EpisodeRecord` so far."""
        r = self.record_
        r.wall_s = time.perf_counter() - self._wall0
        r.observed_points = self.state.observed.points.copy()
        if self._decision is not None:
            r.last_candidates = self._decision.candidates[:, :3, 3].copy()
            if self._decision.prediction is not None:
                r.last_prediction = np.asarray(self._decision.prediction).copy()
        r.trajectory = np.concatenate([s.waypoints if i == 0 else s.waypoints[1:] for i, s in enumerate(r.steps)])
        r.stop_reason, r.machine = self.stop_reason, machine()
        return r

    # ----------------------------------------------------------------- internals
    def flight_bounds(self) -> np.ndarray:
        """(2, 3) flight box: the target's box grown by 3 bounding radii, floor at the ground + safety radius."""
        margin = 3 * self.scene.target_radius
        lo, hi = self.scene.target.bounds[0] - margin, self.scene.target.bounds[1] + margin
        lo[2] = self.scene.bounds[0, 2] + self.config.safety_radius
        return np.stack([lo, hi])

    def _start_pose(self, rng: np.random.Generator) -> np.ndarray:
        c = self.config
        if c.start_pose is not None:
            return np.asarray(c.start_pose, dtype=np.float64)
        radius = c.start_distance * self.scene.target_radius
        first = rng.uniform(0, 2 * np.pi) if c.start == "random" else 0.0
        for azimuth in first + np.radians(np.arange(0, 360, 30)):
            eye = self.scene.target_center + radius * np.array([np.cos(azimuth), np.sin(azimuth), 0.0])
            eye[2] = max(eye[2], self.flight_bounds()[0, 2])
            if not self.scene.segment_collides(eye, eye, c.safety_radius):
                return look_at(eye, self.scene.target_center)
        raise PlanningError(f"no collision-free start pose on the ring of radius {radius:.2f} m around the target; "
                            "pass EpisodeConfig(start_pose=...)")

    def _capture_and_record(self, pose, waypoints, decision, timings) -> StepRecord:
        c, s, r = self.config, self.state, self.record_
        t0 = time.perf_counter()
        collisions = int(segments_collide(self.scene, waypoints[:-1], waypoints[1:], c.collision_clearance).sum())
        frame = self.sensor.capture(self.scene, pose, self._sensor_rng)
        t1 = time.perf_counter()
        if decision is None and len(frame.target_points) == 0:
            raise PlanningError(f"the sensor does not see the target from the start pose at "
                                f"{pose[:3, 3].round(3).tolist()}; start where the object is in view")
        before = len(s.observed)
        new = s.observed.add(frame.target_points)
        s.occupancy.insert(frame)
        t2 = time.perf_counter()
        timings = {**dict.fromkeys(STAGES, 0.0), **timings, "capture": t1 - t0, "map_update": t2 - t1}
        s.pose, s.visited = np.asarray(pose, np.float64), np.concatenate([s.visited, pose[None, :3, 3]])
        length = path_length(waypoints)
        gains = None if decision is None else decision.gains
        record = StepRecord(
            step=len(r.steps), pose=s.pose.copy(), waypoints=np.asarray(waypoints, np.float64), path_length=length,
            distance=r.distance + length, points_seen=len(s.observed), new_points=new,
            new_surface=new_surface(s.observed, before, c.coverage_radius),
            coverage=coverage(s.observed.points, self._surface, c.coverage_radius),
            index=None if decision is None else decision.index,
            gain=None if decision is None else decision.gain,
            max_gain=None if gains is None or len(gains) == 0 else float(np.max(gains)),
            candidates=0 if decision is None else len(decision.candidates),
            reachable=0 if decision is None else int(np.sum(decision.reachable)),
            collisions=collisions, timings=timings, wall_s=sum(timings.values()),
            diagnostics={} if decision is None else dict(decision.diagnostics))
        r.steps.append(record)
        r.points_seen, r.coverage, r.distance = record.points_seen, record.coverage, record.distance
        r.views, r.collisions = len(r.steps), r.collisions + collisions
        s.step = len(r.steps) - 1
        if decision is not None:
            self._check_stop(before)
        return record

    def _check_stop(self, before: int) -> None:
        reason = self.planner.stop_reason(self.state, before, self.config.stop_ratio)
        if reason:
            self._stop(reason)
        elif self.state.step >= self.config.max_steps:
            self._stop(f"max_steps ({self.config.max_steps}) reached")

    def _stop(self, reason: str) -> None:
        self.done, self.stop_reason = True, reason


def episode_seeds(seed: int) -> tuple[np.random.SeedSequence, np.random.SeedSequence, np.random.SeedSequence]:
    """The (sensor, planner, start pose) streams of an episode with ``seed``: children of ``SeedSequence(seed)``.
    A capture depends only on its pose and the sensor's stream, so a record's clouds can be rebuilt from its poses."""
    sensor, planner, start = np.random.SeedSequence(seed).spawn(3)
    return sensor, planner, start


def run_episode(scene: Scene, planner: Planner, sensor, config: EpisodeConfig | None = None) -> EpisodeRecord:
    """Run one episode of ``planner`` in ``scene`` with ``sensor``; see :class:`EpisodeConfig`."""
    runner = EpisodeRunner(scene, planner, sensor, config)
    runner.reset()
    if runner.config.max_steps == 0:
        runner._stop("max_steps (0) reached")
    while not runner.done:
        runner.step(planner.select(runner.state))
    return runner.record()
