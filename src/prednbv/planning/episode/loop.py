"""The episode loop: start with a view of the object, then plan, fly, capture, until the stop rule.

``run_episode(scene, planner, sensor, config)`` runs a whole episode; :class:`EpisodeRunner` is the same loop one
step at a time (``reset()``, ``step(decision)`` or ``step_to(index)``) for the Gymnasium environment. Every flown
segment is checked against the true meshes and collisions are counted.

With a :class:`~prednbv.sensors.PoseError`, each capture is taken from the commanded pose moved by an error drawn
for it and registered as if taken from the commanded pose: the map and the observed cloud see the error, the
collision check (the path flown) does not. A capture that sees no target point after the start view adds nothing
and the episode goes on (the stop rule decides).

With ``EpisodeConfig.look_ahead`` a leg is not flown blind: before each piece of it the sensor, turned along the
direction of flight, captures into the map, and the rest of the leg is checked and re-planned in it
(:meth:`EpisodeRunner.watched_leg`).
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from prednbv.errors import ConfigError, PlanningError
from prednbv.geometry import invert, look_at
from prednbv.observation import coverage, new_surface, surface_errors
from prednbv.planning.base import STAGES, Planner, PlannerState, ViewDecision
from prednbv.planning.episode.config import EpisodeConfig
from prednbv.planning.episode.record import EpisodeRecord, StepRecord
from prednbv.planning.mapping.paths import path_length
from prednbv.planning.session import PlanningSession, SessionSettings
from prednbv.provenance import machine
from prednbv.scene.scene import Scene, segments_collide


class EpisodeRunner:
    """The episode loop one step at a time.

    ``reset()`` takes the start view and returns the :class:`PlannerState`; ``step(decision)`` flies a
    planner's decision and captures; ``step_to(index)`` plans a path to ``candidates()[index]`` and steps.
    ``done`` and ``stop_reason`` tell when and why the episode ended; ``record()`` is the
    :class:`EpisodeRecord` so far.
    """

    def __init__(self, scene: Scene, planner: Planner, sensor, config: EpisodeConfig | None = None,
                 pose_error=None):
        from prednbv.sensors.base import PoseError, Sensor

        for name, value, kind in (("scene", scene, Scene), ("planner", planner, Planner), ("sensor", sensor, Sensor)):
            if not isinstance(value, kind):
                raise ConfigError(f"{name} must be a {kind.__module__}.{kind.__name__}, got {type(value).__name__}")
        if config is not None and not isinstance(config, EpisodeConfig):
            raise ConfigError(f"config must be an EpisodeConfig (None: the defaults), got {type(config).__name__}")
        if pose_error is not None and not isinstance(pose_error, PoseError):
            raise ConfigError(f"pose_error must be a prednbv.sensors.PoseError or None, got "
                              f"{type(pose_error).__name__}")
        self.scene, self.planner, self.sensor = scene, planner, sensor
        self.pose_error = pose_error if pose_error is not None and pose_error.active else None
        self.config = (config or EpisodeConfig()).resolved(scene)
        self.session: PlanningSession | None = None

    # ----------------------------------------------------------------- episode
    def reset(self) -> PlannerState:
        """Start a new episode from the configured start pose; PlanningError if it does not see the target."""
        c = self.config
        sensor_seed, planner_seed, start_seed = episode_seeds(c.seed)
        self._sensor_rng = np.random.default_rng(sensor_seed)
        self._pose_rng = None if self.pose_error is None else np.random.default_rng(pose_error_seed(sensor_seed))
        self._surface = self.scene.surface_samples(c.surface_samples, seed=c.seed)
        self.session = PlanningSession(self.planner, self.sensor, self.settings(), planner_seed)
        self.record_ = EpisodeRecord(self.planner.name, self.scene.name, c.seed, config=c.to_json())
        self.done, self.stop_reason, self._decision = False, "", None
        self._wall0 = time.perf_counter()
        self._start_views(self._start_pose(np.random.default_rng(start_seed)))
        return self.state

    @property
    def state(self) -> PlannerState | None:
        """What the planner knows now (None before :meth:`reset`)."""
        return None if self.session is None else self.session.state

    def settings(self) -> SessionSettings:
        """The session settings of this episode: the resolved config's lengths, the target's box."""
        c = self.config
        return SessionSettings(c.voxel_size, c.map_resolution, c.safety_radius, self.flight_bounds(),
                               self.scene.target.bounds.copy() if c.inspection_box else None, c.max_free_range,
                               c.unknown_traversable, c.plan_time, c.stop_ratio)

    def candidates(self) -> np.ndarray:
        """(K, 4, 4) the current planner's candidate poses (the Gymnasium action space)."""
        return self.planner.candidates(self.state)

    def step_to(self, index: int) -> StepRecord:
        """Plan a path to ``candidates()[index]`` and take that view (unreachable: the episode stops)."""
        poses = self.candidates()
        if not 0 <= int(index) < len(poses):
            raise ConfigError(f"candidate index must be in [0, {len(poses)}), got {index}")
        return self.step(decision_to(self.state, poses, int(index)))

    def step(self, decision: ViewDecision) -> StepRecord | None:
        """Fly ``decision``'s path, capture at its pose and update; None (and ``done``) if it has no view."""
        if self.done:
            raise PlanningError("the episode has ended; call reset() first")
        self._decision = decision
        if decision.index is None:
            self._stop(decision.reason or "no reachable candidate")
            return None
        if not self.config.look_ahead:
            return self._capture_and_record(decision.pose, decision.path.waypoints, decision, dict(decision.timings))
        t0 = time.perf_counter()
        waypoints, pose = self.watched_leg(decision)
        self.watch["cut_short"] = bool(np.any(waypoints[-1] != decision.path.waypoints[-1]))
        decision = decision._replace(diagnostics={**decision.diagnostics, "look_ahead": self.watch})
        record = self._capture_and_record(pose, waypoints, decision, {**decision.timings,
                                          "look_ahead": time.perf_counter() - t0}, judge=not self.watch["cut_short"])
        if self.watch["cut_short"] and self.state.step >= self.config.max_steps:
            self._stop(f"max_steps ({self.config.max_steps}) reached")
        return record

    def look_ahead_range(self) -> float:
        """Metres of a leg flown after one look along it: where the sensor's rays lie one map voxel apart
        (``map_resolution / Sensor.widest_ray_gap``), at most ``max_free_range`` (what a miss clears)."""
        c = self.config
        return float(min(c.max_free_range, c.map_resolution / self.sensor.widest_ray_gap))

    def watched_leg(self, decision: ViewDecision) -> tuple[np.ndarray, np.ndarray]:
        """((W, 3) waypoints flown, (4, 4) pose of the view) for ``decision``'s leg flown in pieces of at most
        :meth:`look_ahead_range` metres, each looked along first (:meth:`_checked_route`). A leg cut short ends
        where the robot is, the view taken there with the decision's orientation (the stop rule does not judge it:
        it is not the view the planner chose). :attr:`watch` counts the looks
        and re-plans (recorded in the step's diagnostics as ``look_ahead``, with ``cut_short``)."""
        state, self.watch = self.state, {"looks": 0, "replans": 0}
        obstacles = state.observed.points if decision.prediction is None else np.concatenate(
            [state.observed.points, np.asarray(decision.prediction, np.float64).reshape(-1, 3)])
        route, flown, reach = decision.path.waypoints, [decision.path.waypoints[:1]], self.look_ahead_range()
        while route is not None and len(route) > 1:
            route = self._checked_route(route, obstacles)
            if route is not None:
                piece, route = split_route(route, reach)
                flown.append(piece[1:])
        pose = np.array(decision.pose, dtype=np.float64)
        waypoints = np.concatenate(flown)
        pose[:3, 3] = waypoints[-1]
        return np.concatenate([waypoints, waypoints[-1:]]) if len(waypoints) == 1 else waypoints, pose

    def _checked_route(self, route: np.ndarray, obstacles: np.ndarray, tries: int = 3) -> np.ndarray | None:
        """(W, 3) ``route`` (from the robot's position to the goal), or the route re-planned to the goal, once the
        sensor has looked along its first segment (into the map only) and found it clear; None if no route is
        clear after ``tries`` looks."""
        for _ in range(tries):
            route = route[np.r_[True, np.linalg.norm(np.diff(route, axis=0), axis=1) > 1e-9]]
            if len(route) == 1:
                return route
            here = look_at(route[0], route[1])
            self.session.state.occupancy.insert(self._capture(here))
            planner = replace(self.state, pose=here).path_planner(obstacles)
            self.watch["looks"] += 1
            # each segment checked from its far end: a sample's start is exact, so the view is checked where it
            # is (a view on the flight box's floor sampled as cut + 1.0 × (view − cut) can fall a float below it)
            if planner.segments_valid(route[:0:-1], route[-2::-1]).all():
                return route
            self.watch["replans"] += 1
            path = planner.plan(route[0], route[-1], time_limit=self.state.plan_time)
            if path is None:
                return None
            route = path.waypoints
        return None

    def record(self) -> EpisodeRecord:
        """The :class:`EpisodeRecord` so far."""
        r = self.record_
        r.wall_s = time.perf_counter() - self._wall0
        r.observed_points = self.state.observed.points.copy()
        errors = surface_errors(r.observed_points, self._surface, self.scene.target_distance)
        r.accuracy, r.completeness = (None, None) if np.isnan(errors[0]) else errors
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

    def _start_views(self, pose: np.ndarray) -> None:
        """Take the start view at ``pose`` (4, 4), flown to by no path."""
        self._capture_and_record(pose, np.stack([pose[:3, 3]] * 2), None, {})

    def _start_pose(self, rng: np.random.Generator) -> np.ndarray:
        c = self.config
        if c.start_pose is not None:
            return np.asarray(c.start_pose, dtype=np.float64)
        return self._ring_start(self._first_azimuth(rng))

    def _first_azimuth(self, rng: np.random.Generator) -> float:
        """The start ring's azimuth of the first view: drawn from the start stream ('random') or 0 ('fixed')."""
        return rng.uniform(0, 2 * np.pi) if self.config.start == "random" else 0.0

    def _ring_start(self, first: float) -> np.ndarray:
        """(4, 4) the first collision-free pose on the start ring from azimuth ``first`` on, every 30°, aimed at
        the target's centre."""
        c = self.config
        radius = c.start_distance * self.scene.target_radius
        for azimuth in first + np.radians(np.arange(0, 360, 30)):
            eye = self.scene.target_center + radius * np.array([np.cos(azimuth), np.sin(azimuth), 0.0])
            eye[2] = max(eye[2], self.flight_bounds()[0, 2])
            if not self.scene.segment_collides(eye, eye, c.safety_radius):
                return look_at(eye, self.scene.target_center)
        raise PlanningError(f"no collision-free start pose on the ring of radius {radius:.2f} m around the target; "
                            "pass EpisodeConfig(start_pose=...)")

    def _capture_and_record(self, pose, waypoints, decision, timings, judge: bool = True) -> StepRecord:
        """Fly ``waypoints`` (collisions counted), capture at ``pose``, update the session and record the step;
        ``judge`` False leaves the stop rules to the caller (a team's round)."""
        c, r = self.config, self.record_
        t0 = time.perf_counter()
        collisions = int(segments_collide(self.scene, waypoints[:-1], waypoints[1:], c.collision_clearance).sum())
        frame = self._capture(pose)
        t1 = time.perf_counter()
        if decision is None and len(frame.target_points) == 0:
            raise PlanningError(f"the sensor does not see the target from the start pose at "
                                f"{pose[:3, 3].round(3).tolist()}; start where the object is in view")
        added = self.session.add(frame, pose, judge)
        self.frame = frame
        t2 = time.perf_counter()
        timings = {**dict.fromkeys(STAGES, 0.0), **timings, "capture": t1 - t0, "map_update": t2 - t1}
        observed, before = self.state.observed, added.points_seen - added.new_points
        length = path_length(waypoints)
        gains = None if decision is None else decision.gains
        record = StepRecord(
            step=len(r.steps), pose=self.state.pose.copy(), waypoints=np.asarray(waypoints, np.float64),
            path_length=length, distance=r.distance + length, points_seen=added.points_seen,
            new_points=added.new_points, new_surface=new_surface(observed, before, c.coverage_radius),
            coverage=coverage(observed.points, self._surface, c.coverage_radius),
            index=None if decision is None else decision.index,
            gain=None if decision is None else decision.gain,
            max_gain=None if gains is None or len(gains) == 0 else float(np.max(gains)),
            candidates=0 if decision is None else len(decision.candidates),
            reachable=0 if decision is None else int(np.sum(decision.reachable)),
            collisions=collisions, timings=timings | {"acquisition": self.sensor.acquisition_time},
            wall_s=sum(timings.values()),
            diagnostics={} if decision is None else dict(decision.diagnostics))
        r.steps.append(record)
        r.points_seen, r.coverage, r.distance = record.points_seen, record.coverage, record.distance
        r.views, r.collisions = len(r.steps), r.collisions + collisions
        if not judge:
            return record
        if added.stop_reason:
            self._stop(added.stop_reason)
        elif decision is not None and self.state.step >= c.max_steps:
            self._stop(f"max_steps ({c.max_steps}) reached")
        return record

    def _capture(self, pose: np.ndarray):
        """The capture at the commanded ``pose``; with a pose error, taken from the moved pose and registered at
        the commanded one."""
        if self.pose_error is None:
            return self.sensor.capture(self.scene, pose, self._sensor_rng)
        error = self.pose_error.draw(self._pose_rng)
        frame = self.sensor.capture(self.scene, pose, self._sensor_rng, error=error)
        T_world_frame = self.sensor.ray_frames(np.asarray(pose, np.float64))
        return frame.moved(T_world_frame @ invert(error) @ invert(T_world_frame))

    def _stop(self, reason: str) -> None:
        self.done, self.stop_reason = True, reason


def decision_to(state: PlannerState, poses: np.ndarray, index: int) -> ViewDecision:
    """The decision to fly from ``state``'s pose to candidate ``index`` of (K, 4, 4) ``poses`` along a planned path
    (no view, with the reason, where it is unreachable); its gains are 0 (nobody scored the candidates)."""
    t0 = time.perf_counter()
    path = state.path_planner(state.observed.points).plan(state.position, poses[index, :3, 3],
                                                          time_limit=state.plan_time)
    reachable = np.zeros(len(poses), dtype=bool)
    reachable[index] = path is not None
    timings = {"path_planning": time.perf_counter() - t0}
    if path is None:
        return ViewDecision(None, None, None, None, poses, np.zeros(len(poses)), reachable,
                            reason=f"candidate {index} is unreachable", timings=timings)
    return ViewDecision(index, poses[index], None, path, poses, np.zeros(len(poses)), reachable, timings=timings)


def split_route(route: np.ndarray, reach: float) -> tuple[np.ndarray, np.ndarray]:
    """(the first ``reach`` metres of the (W, 3) polyline ``route``, the rest from there): both polylines, the cut
    point ending the first and starting the second (the rest is the last point alone when ``route`` is shorter)."""
    lengths = np.linalg.norm(np.diff(route, axis=0), axis=1)
    ends = np.cumsum(lengths)
    if ends[-1] <= reach:
        return route, route[-1:]
    k = int(np.searchsorted(ends, reach))
    cut = route[k] + (reach - (ends[k] - lengths[k])) / lengths[k] * (route[k + 1] - route[k])
    return np.vstack([route[:k + 1], cut]), np.vstack([cut, route[k + 1:]])


def episode_seeds(seed: int) -> tuple[np.random.SeedSequence, np.random.SeedSequence, np.random.SeedSequence]:
    """The (sensor, planner, start pose) streams of an episode with ``seed``: children of ``SeedSequence(seed)``.
    A capture depends only on its pose and the sensor's stream, so a record's clouds can be rebuilt from its poses."""
    sensor, planner, start = np.random.SeedSequence(seed).spawn(3)
    return sensor, planner, start


def pose_error_seed(sensor: np.random.SeedSequence) -> np.random.SeedSequence:
    """The pose-error stream: the first child of the episode's sensor stream (spawned only when there is a pose
    error; the sensor stream's own draws, range noise and dropout, are the same with and without it)."""
    return sensor.spawn(1)[0]


def run_episode(scene: Scene, planner: Planner, sensor, config: EpisodeConfig | None = None, pose_error=None,
                observers=()) -> EpisodeRecord:
    """Run one episode of ``planner`` in ``scene`` with ``sensor``; see :class:`EpisodeConfig`. pose_error : a
    :class:`~prednbv.sensors.PoseError` per capture, or None. Each of ``observers`` is called
    ``observer(runner, frame, decision)`` after every capture (``decision`` None for the start view), after
    ``observer.start(runner)`` if it has one (e.g. :class:`prednbv.ros.bag.EpisodeBag`). A team (``agents`` > 1)
    flies with :func:`prednbv.planning.team.run_team_episode` (:func:`prednbv.experiments.run_experiment` picks
    whichever fits)."""
    if config is not None and getattr(config, "agents", 1) > 1:
        raise ConfigError(f"run_episode flies one agent; a team of {config.agents} flies with "
                          "prednbv.planning.team.run_team_episode (prednbv.experiments.run_experiment picks it)")
    runner = EpisodeRunner(scene, planner, sensor, config, pose_error)
    runner.reset()
    for observer in observers:
        if hasattr(observer, "start"):
            observer.start(runner)
        observer(runner, runner.frame, None)
    if runner.config.max_steps == 0:
        runner._stop("max_steps (0) reached")
    while not runner.done:
        decision = planner.select(runner.state)
        if runner.step(decision) is not None:
            for observer in observers:
                observer(runner, runner.frame, decision)
    return runner.record()
