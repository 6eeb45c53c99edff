"""A planning session: captures in, the next view out. The one path for simulated and real data: the episode loop
feeds it its simulator's captures; a robot, another simulator or a recorded bag feeds it theirs.

>>> session = PlanningSession.for_box(make_planner("frontier"), DepthCamera(320, 240), box)   # doctest: +SKIP
>>> session.add(Capture.from_cloud(points_world, T_world_sensor))                            # doctest: +SKIP
>>> view = session.next_view()   # view.pose, view.path, view.gain, view.stop, view.reason     # doctest: +SKIP
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from prednbv.errors import ConfigError, InvalidPointCloud
from prednbv.geometry import validate_pose
from prednbv.io import validate_points
from prednbv.observation import ObservedCloud
from prednbv.planning.base import Planner, PlannerState, ViewDecision
from prednbv.planning.mapping.occupancy import OccupancyMap
from prednbv.scene.scene import TARGET


class Capture:
    """One capture as the map and the observed cloud take it: the target's points and the rest, from a sensor pose.

    points : (N, 3) float64 world frame, every return. labels : (N,) int, 0 where the point is on the target.
    origin : (3,) the sensor position, world frame. misses : (M, 3) world-frame points at max range of rays that
    hit nothing (free space up to there; may be empty). A :class:`prednbv.sensors.Frame` is a capture too.
    """

    def __init__(self, points, labels, origin, misses=None):
        self.points = validate_points(points, "capture points", allow_empty=True)
        self.labels = np.asarray(labels, dtype=np.int32).reshape(-1)
        if len(self.labels) != len(self.points):
            raise InvalidPointCloud(f"need one label per point, got {len(self.labels)} for {len(self.points)}")
        self.origin = np.asarray(origin, dtype=np.float64).reshape(3)
        self.misses = np.zeros((0, 3)) if misses is None else validate_points(misses, "misses", allow_empty=True)

    @property
    def target_points(self) -> np.ndarray:
        """(T, 3) the points on the target."""
        return self.points[self.labels == TARGET]

    @classmethod
    def from_cloud(cls, points, T_world_sensor, target=None) -> Capture:
        """A world-frame cloud (N, 3) taken from ``T_world_sensor`` (4, 4); ``target``: (N,) bool, the points on
        the object (None: all of them)."""
        points = validate_points(points, "capture points", allow_empty=True)
        pose = validate_pose(np.asarray(T_world_sensor, dtype=np.float64))
        target = np.ones(len(points), bool) if target is None else np.asarray(target, bool).reshape(-1)
        return cls(points, np.where(target, TARGET, 1), pose[:3, 3])

    @classmethod
    def from_depth(cls, depth, K, T_world_sensor, target_mask=None) -> Capture:
        """A z-depth image (H, W) in metres (NaN or 0: no return) with pinhole intrinsics ``K`` (3, 3), taken from
        the optical frame ``T_world_sensor``; ``target_mask``: (H, W) bool, the object's pixels (None: all)."""
        depth = np.asarray(depth, dtype=np.float64)
        if depth.ndim != 2:
            raise InvalidPointCloud(f"need a (H, W) depth image, got shape {depth.shape}")
        v, u = np.indices(depth.shape)
        valid = np.isfinite(depth) & (depth > 0)
        z = depth[valid]
        K = np.asarray(K, dtype=np.float64)
        camera = np.stack([(u[valid] - K[0, 2]) * z / K[0, 0], (v[valid] - K[1, 2]) * z / K[1, 1], z], axis=1)
        pose = validate_pose(np.asarray(T_world_sensor, dtype=np.float64))
        target = None if target_mask is None else np.asarray(target_mask, bool)[valid]
        return cls.from_cloud(camera @ pose[:3, :3].T + pose[:3, 3], pose, target)


@dataclass(frozen=True)
class SessionSettings:
    """What a session plans with. Lengths in metres; :meth:`for_box` derives them from an inspection box."""

    voxel_size: float
    """Voxel of the observed target cloud (the points-seen metric)."""
    map_resolution: float
    """OctoMap voxel edge."""
    safety_radius: float
    """Distance paths keep from occupied voxels and target points."""
    bounds: np.ndarray
    """(2, 3) flight box [min, max]; its lower z is the lowest altitude allowed."""
    inspection_box: np.ndarray | None = None
    """(2, 3) box the target lies in; inside it paths fly observed-free space only (None: nowhere)."""
    max_free_range: float | None = None
    """Rays that hit nothing clear free space up to this range (None: their full length)."""
    unknown_traversable: bool = True
    """Whether paths may cross space never observed (outside the inspection box)."""
    plan_time: float = 0.6
    """Seconds of RRT-Connect for all candidates of one decision."""
    stop_ratio: float = 0.95
    """The paper's stop rule: points seen before / after a capture >= this."""

    @classmethod
    def for_box(cls, inspection_box, ground: float | None = None, **changes) -> SessionSettings:
        """Settings derived from an inspection box (2, 3) as an episode derives them from its target: voxel = the
        largest side / 100, map voxel = / 50, safety radius 2.5 map voxels, free range 3 bounding radii, flight
        box the inspection box grown by 3 bounding radii, floor at ``ground`` (default: the box's floor) plus the
        safety radius."""
        box = np.asarray(inspection_box, dtype=np.float64).reshape(2, 3)
        if not (np.all(np.isfinite(box)) and np.all(box[1] > box[0])):
            raise ConfigError(f"an inspection box needs min < max on every axis, got {box.tolist()}")
        extent, radius = float(np.ptp(box, axis=0).max()), float(np.linalg.norm(box[1] - box[0]) / 2)
        resolution = changes.pop("map_resolution", extent / 50)
        safety = changes.pop("safety_radius", 2.5 * resolution)
        bounds = np.stack([box[0] - 3 * radius, box[1] + 3 * radius])
        bounds[0, 2] = (box[0, 2] if ground is None else ground) + safety
        return cls(changes.pop("voxel_size", extent / 100), resolution, safety, changes.pop("bounds", bounds),
                   box, changes.pop("max_free_range", 3 * radius), **changes)


class Added(NamedTuple):
    """What a capture added."""

    new_points: int
    """Points the observed target cloud gained."""
    points_seen: int
    """Points the observed target cloud holds now."""
    stop_reason: str
    """Why the planner would stop after it ('' to go on; the first capture never stops)."""


class NextView(NamedTuple):
    """Where to fly next."""

    pose: np.ndarray | None
    """(4, 4) T_world_sensor of the next view (None: none to fly to)."""
    path: np.ndarray | None
    """(W, 3) waypoints from the current pose to it, world frame."""
    gain: float | None
    """Its information gain (planner-specific units)."""
    stop: bool
    """Whether the inspection is done (no view, or the stop rule fired after the last capture)."""
    reason: str
    """Why it stops ('' otherwise)."""
    decision: ViewDecision | None
    """The planner's whole decision (candidates, gains, paths, timings, diagnostics)."""


class PlanningSession:
    """A planner fed captures from outside.

    planner : any :class:`~prednbv.planning.base.Planner`. sensor : the sensor model views are scored with.
    settings : :class:`SessionSettings`. seed : an int or a ``numpy.random.SeedSequence`` (the planner's stream).
    """

    def __init__(self, planner: Planner, sensor, settings: SessionSettings, seed=0):
        if not isinstance(planner, Planner):
            raise ConfigError(f"planner must be a prednbv.planning.Planner, got {type(planner).__name__}")
        if not isinstance(settings, SessionSettings):
            raise ConfigError(f"settings must be SessionSettings, got {type(settings).__name__}")
        seed = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
        self.planner, self.settings = planner, settings
        planner.reset(np.random.default_rng(seed))
        s = settings
        box = None if s.inspection_box is None else np.asarray(s.inspection_box, dtype=np.float64).copy()
        self.state = PlannerState(ObservedCloud(s.voxel_size), OccupancyMap(s.map_resolution, s.max_free_range),
                                  np.eye(4), np.zeros((0, 3)), 0, np.asarray(s.bounds, dtype=np.float64), sensor,
                                  np.random.default_rng(seed.spawn(1)[0]), s.safety_radius, s.unknown_traversable,
                                  s.plan_time, box)
        self.captures, self.stop_reason = 0, ""

    @classmethod
    def for_box(cls, planner: Planner, sensor, inspection_box, seed=0, **settings) -> PlanningSession:
        """A session whose settings are derived from an inspection box (:meth:`SessionSettings.for_box`)."""
        return cls(planner, sensor, SessionSettings.for_box(inspection_box, **settings), seed)

    def add(self, capture, T_world_sensor, judge: bool = True) -> Added:
        """Take one capture (a :class:`Capture` or a sensor Frame) from ``T_world_sensor`` (4, 4); ``judge``
        False: leave the stop rule to :meth:`judge` (a team judges a whole round of captures at once)."""
        s = self.state
        pose = validate_pose(np.asarray(T_world_sensor, dtype=np.float64))
        before = len(s.observed)
        new = s.observed.add(capture.target_points)
        s.occupancy.insert(capture)
        s.pose, s.visited = pose, np.concatenate([s.visited, pose[None, :3, 3]])
        s.step, self.captures = self.captures, self.captures + 1
        if judge and self.captures > 1:
            self.judge(before)
        return Added(new, len(s.observed), self.stop_reason)

    def judge(self, before: int) -> str:
        """The planner's stop rule on the captures taken since ``before`` points were seen (its reason, '' to go
        on), remembered as ``stop_reason``."""
        self.stop_reason = self.planner.stop_reason(self.state, before, self.settings.stop_ratio)
        return self.stop_reason

    def next_views(self, poses, separation: float | None = None, selection: str = "rate") -> list[NextView]:
        """The next view of each agent of a team at (A, 4, 4) T_world_sensor ``poses`` on this session's shared
        map and prediction (:func:`~prednbv.planning.team.assign.assign_views`: ``selection`` as
        :attr:`~prednbv.planning.episode.config.EpisodeConfig.selection`; legs kept ``separation`` metres apart,
        None: 2 × the safety radius). An agent without a view stays where it is (its ``pose`` None, ``reason``
        why); ``stop`` is set when no agent has one. Feed a round's captures with ``add(capture, pose,
        judge=False)``, then ``judge(before)`` once."""
        from prednbv.errors import check_choice
        from prednbv.planning.episode.config import TEAM_SELECTIONS
        from prednbv.planning.team.assign import assign_views

        poses = np.asarray(poses, dtype=np.float64)
        if poses.ndim != 3 or poses.shape[1:] != (4, 4):
            raise ConfigError(f"need (A, 4, 4) agent poses, got shape {poses.shape}")
        check_choice("selection", selection, TEAM_SELECTIONS)
        if self.captures == 0 or len(self.state.observed) == 0:
            raise ConfigError("the session has seen no target point yet: add a capture that sees the object first")
        if self.stop_reason:
            return [NextView(None, None, None, True, self.stop_reason, None)] * len(poses)
        views = assign_views(self.planner, self.state, poses, separation or 2 * self.settings.safety_radius,
                             selection)
        stop, why = not views.flying, iter(views.reasons)
        return [NextView(None, None, None, stop, next(why, "its leg would break the separation"), None)
                if d is None else NextView(d.pose, d.path.waypoints, d.gain, False, "", d)
                for d in views.decisions]

    def next_view_of(self, agent: int, pose, claimed=(), selection: str = "rate", effort: float = 1.0) -> NextView:
        """One agent's event-driven decision (a team's ``schedule='events'``): the next view of ``agent`` at
        (4, 4) T_world_sensor ``pose`` on the shared map, its teammates' targets in flight ``claimed`` ((C, 4, 4)
        or a list) left out of its targets (``selection`` 'rate': ranked by gain per metre, 'joint', or 'greedy'
        with ``effort``: MAP-NBV's gain less effort; 'independent': nothing claimed). Feed each capture as it
        lands with ``add`` (``judge=False`` and ``judge(before)`` for a stop judged per round). Keeping the leg
        apart from the teammates' motions is the caller's (:class:`~prednbv.planning.team.airspace.Airspace` does
        it in the team episode)."""
        from prednbv.errors import check_choice
        from prednbv.planning.episode.config import TEAM_SELECTIONS
        from prednbv.planning.team.assign import team_state

        check_choice("selection", selection, TEAM_SELECTIONS)
        if isinstance(agent, bool) or not isinstance(agent, (int, np.integer)) or agent < 0:
            raise ConfigError(f"agent must be an agent's index, an integer >= 0, got {agent!r}")
        if isinstance(effort, bool) or not isinstance(effort, (int, float)) or not (
                np.isfinite(effort) and effort >= 0):
            raise ConfigError(f"effort must be a weight >= 0, got {effort!r}")
        claimed = np.asarray(claimed, dtype=np.float64).reshape(-1, 4, 4)
        return self._view(team_state(self.state, validate_pose(np.asarray(pose, dtype=np.float64)), agent,
                                     claimed, selection, effort))

    def next_view(self) -> NextView:
        """The planner's next view (or why there is none)."""
        return self._view(self.state)

    def _view(self, state: PlannerState) -> NextView:
        """The planner's view for ``state`` (or why there is none)."""
        if self.captures == 0 or len(self.state.observed) == 0:
            raise ConfigError("the session has seen no target point yet: add a capture that sees the object first")
        if self.stop_reason:
            return NextView(None, None, None, True, self.stop_reason, None)
        decision = self.planner.select(state)
        if decision.index is None:
            return NextView(None, None, None, True, decision.reason or "no reachable candidate", decision)
        return NextView(decision.pose, decision.path.waypoints, decision.gain, False, "", decision)
