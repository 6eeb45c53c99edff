"""Pred-NBV (paper §III-B): score ring views against a predicted cloud and fly the shortest path among the views
that keep at least τ of the best gain.

Every difference of the authors' release is an option of :class:`PredNBVOptions` (``PredNBVOptions.release()``
sets them all): pixel-count gain, the rule I > 0.90 (max I + 1), straight-line cost, their ring heights, the
5 m revisit filter, a 1 cm "unobserved" radius and the 100 × diameter hidden-point-removal radius.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from prednbv.completion.base import Completer, IdentityCompleter
from prednbv.errors import ConfigError
from prednbv.planning.base import Planner, PlannerState, ViewDecision, plan_winners
from prednbv.planning.candidates import RING_HEIGHTS, ring_candidates, validate_prediction
from prednbv.planning.scorer import GAINS, HPR_RADII, HPR_SETS, VISIBILITIES, ViewScorer
from prednbv.sensors.camera import DepthCamera

THRESHOLDS = ("paper", "release")
COSTS = ("path", "straight")

# The "observed" baseline: Pred-NBV whose prediction is the observed cloud itself.
ObservedCompleter = IdentityCompleter


@dataclass(frozen=True)
class PredNBVOptions:
    """Pred-NBV settings; the defaults are the paper's."""

    gain: str = "points"
    """'points': unobserved visible predicted points (paper); 'pixels': distinct pixels they hit (release)."""
    threshold: str = "paper"
    """'paper': keep views with I >= tau · max I; 'release': keep views with I > 0.90 · (max I + 1)."""
    tau: float | None = None
    """The threshold fraction; None: 0.95 for 'paper', 0.90 for 'release'."""
    cost: str = "path"
    """'path': RRT-Connect path length (paper); 'straight': straight-line distance, RRT only rejects (release)."""
    ring_heights: str = "paper"
    """'paper': outer rings at centre ± 0.25 z-range; 'release': centre ± half the top height above it."""
    revisit_radius: float | None = None
    """Drop candidates within this many metres of a visited position (release: 5.0); None: within the safety
    radius, i.e. only views already taken, which in a static world add nothing (re-capturing where the robot
    stands would otherwise win the shortest-path rule whenever HPR counts a few points there as unseen)."""
    unobserved_radius: float | None = None
    """A predicted point is unobserved if no observed point is this near; None: 2 voxels of the observed cloud,
    the default coverage radius, so that for the oracle the gain is exactly the coverage a view would add."""
    hpr_radius: str = "katz"
    """'katz': R = farthest point × 10**hpr_exponent; 'release': R = 100 × the cloud's diameter."""
    hpr_exponent: float = 2.0
    hpr_points: int | None = None
    """Points drawn per candidate hull (None, the default: the whole prediction, exact). Drawing fewer is faster
    but HPR is density-sensitive: 3000 of 16k points overstate gains by ~40 % (benchmarks/RESULTS.md)."""
    hpr_set: str = "prediction"
    """'prediction': hidden-point removal on the whole prediction, so observed surfaces occlude too (default);
    'unobserved': on the unobserved predicted points only, a literal reading of the paper's sentence, under which
    surfaces already seen hide nothing (see prednbv.planning.scorer)."""
    visibility: str = "hpr"
    """'hpr': hidden-point removal (paper, exact); 'zbuffer': a point z-buffer over all candidates at once,
    ~10x faster scoring but a different, approximate visibility (benchmarks/RESULTS.md, '## Planner speed')."""
    prediction_obstacles: bool = True
    """Treat the predicted points as obstacles for paths (besides observed points and occupied voxels)."""

    def __post_init__(self):
        for name, allowed in (("gain", GAINS), ("threshold", THRESHOLDS), ("cost", COSTS),
                              ("ring_heights", RING_HEIGHTS), ("hpr_radius", HPR_RADII),
                              ("hpr_set", HPR_SETS), ("visibility", VISIBILITIES)):
            if getattr(self, name) not in allowed:
                raise ConfigError(f"PredNBVOptions.{name} must be one of {allowed}, got {getattr(self, name)!r}")
        if self.tau is not None and not 0 < self.tau <= 1:
            raise ConfigError(f"PredNBVOptions.tau must be in (0, 1] or None, got {self.tau}")
        for name in ("revisit_radius", "unobserved_radius"):
            value = getattr(self, name)
            if value is not None and not (np.isfinite(value) and value > 0):
                raise ConfigError(f"PredNBVOptions.{name} must be positive metres or None, got {value}")
        ViewScorer(hpr_exponent=self.hpr_exponent, hpr_points=self.hpr_points)  # validates the HPR settings

    @classmethod
    def release(cls) -> PredNBVOptions:
        """Every setting as in the authors' released code."""
        return cls(gain="pixels", threshold="release", cost="straight", ring_heights="release",
                   revisit_radius=5.0, unobserved_radius=0.01, hpr_radius="release")

    @property
    def fraction(self) -> float:
        return self.tau if self.tau is not None else (0.95 if self.threshold == "paper" else 0.90)


class PredNBVPlanner(Planner):
    """Pred-NBV with any :class:`~prednbv.completion.base.Completer`.

    completer : maps the observed cloud (world frame) to a predicted cloud (world frame).
    options : :class:`PredNBVOptions` (None: the paper's settings).
    name : label in results ('prednbv'; the baselines built on it use 'observed' and 'oracle').
    """

    def __init__(self, completer: Completer, options: PredNBVOptions | None = None, name: str = "prednbv"):
        if not isinstance(completer, Completer):
            raise ConfigError(f"completer must be a prednbv.completion.base.Completer, got {type(completer).__name__}")
        if options is not None and not isinstance(options, PredNBVOptions):
            raise ConfigError(f"options must be PredNBVOptions, got {type(options).__name__}")
        self.completer, self.options, self.name = completer, options or PredNBVOptions(), name
        self._cache = (None, None)

    def predict(self, state: PlannerState) -> np.ndarray:
        """(P, 3) the completer's prediction for ``state`` (cached per step); PlanningError if degenerate."""
        key = (state.step, len(state.observed))
        if self._cache[0] != key:
            self._cache = (key, validate_prediction(self.completer.complete(state.observed.points)))
        return self._cache[1]

    def candidates(self, state: PlannerState) -> np.ndarray:
        return ring_candidates(self.predict(state), self.options.ring_heights, bounds=state.bounds).poses

    def scorer(self, state: PlannerState) -> ViewScorer:
        o = self.options
        camera = state.sensor if isinstance(state.sensor, DepthCamera) else None
        return ViewScorer(camera, o.gain, o.unobserved_radius or 2 * state.observed.voxel_size, o.hpr_radius,
                          o.hpr_exponent, o.hpr_points, hpr_set=o.hpr_set, visibility=o.visibility)

    def select(self, state: PlannerState) -> ViewDecision:
        o, timings = self.options, {}
        t0 = time.perf_counter()
        prediction = self.predict(state)
        t1 = time.perf_counter()
        poses = ring_candidates(prediction, o.ring_heights, bounds=state.bounds).poses
        gains = self.scorer(state).score(prediction, state.observed.points, poses).gains
        t2 = time.perf_counter()
        obstacles = np.concatenate([state.observed.points, prediction]) if o.prediction_obstacles \
            else state.observed.points
        open_ = self._not_revisited(poses, state)
        winners = plan_winners(state.path_planner(obstacles), state.position, poses[:, :3, 3], gains, open_,
                               o.threshold, o.fraction, state.plan_time)
        timings.update(prediction=t1 - t0, scoring=t2 - t1, path_planning=time.perf_counter() - t2)
        return self.decide(state, poses, gains, winners, open_, prediction, timings)

    def decide(self, state, poses, gains, winners, open_, prediction, timings) -> ViewDecision:
        """The cheapest reachable view among the :func:`~prednbv.planning.base.plan_winners` ones (path length,
        or straight-line distance under the release cost)."""
        straight = np.linalg.norm(poses[:, :3, 3] - state.position, axis=1)
        if winners.best is not None and not winners.keep.any():
            reason = f"no candidate passes the release threshold (max gain {winners.best:g})"
        else:
            why = "unreachable" if open_.all() else "unreachable or within revisit_radius of a visited pose"
            reason = f"all {len(poses)} candidates {why}"
        return self.choose(poses, gains, winners.paths, winners.keep, reason,
                           costs=straight if self.options.cost == "straight" else None,
                           prediction=prediction, timings=timings)

    def _not_revisited(self, poses: np.ndarray, state: PlannerState) -> np.ndarray:
        if len(state.visited) == 0:
            return np.ones(len(poses), dtype=bool)
        radius = self.options.revisit_radius or state.safety_radius
        d = np.linalg.norm(poses[:, None, :3, 3] - state.visited[None], axis=2).min(axis=1)
        return d > radius
