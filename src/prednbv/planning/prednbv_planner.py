"""Pred-NBV (paper §III-B): score ring views against a predicted cloud and fly the shortest path among the views
that keep at least τ of the best gain.

The paper's algorithm is the preset :meth:`PredNBVOptions.paper` (planner ``prednbv-paper``). The default adds
what keeps it from trusting a wrong prediction, each an option that can be turned off:

- **calibration** (``calibrate``): after each capture, the share of the predicted points the chosen view promised
  that the capture really confirmed (observed points now lie near them) updates a trust in [0, 1];
- **hybrid gain** (``frontier_gain``): each view's gain is trust × its predicted gain + (1 − trust) × the target
  frontier voxels of the occupancy map it has a line of sight to (each normalised by its best), so a wrong
  prediction hands the decision to the map;
- **a consensus stop** (``stop='consensus'``): the paper's ratio rule must hold on two captures in a row, and the
  map must agree: while the best next view still sees at least ``map_remaining`` of the most target frontier any
  decision of the episode saw (``map_share``), the next view is a check view: the nearest keeping
  ``disagree_tau`` (80 %) of the most target frontier any view sees (``check_gain``), and only if its capture adds
  little too does the episode stop (the map never disagrees over fewer than ``disagree_voxels`` voxels); where no
  next view sees ``map_exhausted`` of it, one quiet capture is enough, and where none sees ``map_empty`` of it,
  the episode ends before the next flight;
- **stale frontiers** (``stale_frontier``): frontier voxels that stay frontiers after three captures from views that
  had them in sight (inside the object, behind gaps finer than the map) no longer count, so the map stops asking
  for views it cannot use; the map's frontier box reaches down to the ground (``frontier_floor``), so the sides of
  a target lower than the flight floor have frontiers too;
- **a frontier finish** (``map_view``, off by default): where the map disagrees with a stop, the frontier
  baseline takes over until its own capture adds little; with ``map_remaining=0`` every episode ends so (on 100
  episodes 1 coverage collapse instead of 8, for about 30 % more flying; benchmarks/RESULTS.md);
- **new surface** (``quiet_surface``): a capture adds little too when few of its new points lie beyond the
  unobserved radius of the points seen before, since new points beside seen surface only fill in its voxels;
- **nearer views** (``tau=0.6``): the shortest path among the views keeping 60 % of the best hybrid gain;
- **a minimum useful move** (``min_move``): views nearer than this fraction of the target's radius to a visited
  position re-see what was just seen and are not flown to.

Every difference of the authors' release is an option too (``PredNBVOptions.release()`` sets them all, on the
paper's algorithm): pixel-count gain, the rule I > 0.90 (max I + 1), straight-line cost, their ring heights, the
5 m revisit filter, a 1 cm "unobserved" radius and the 100 × diameter hidden-point-removal radius.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np
from scipy.spatial import cKDTree

from prednbv.completion.base import Completer, IdentityCompleter, RotationEnsemble
from prednbv.errors import ConfigError
from prednbv.observation import new_surface, pack_voxel_keys, voxel_keys
from prednbv.planning.base import Planner, PlannerState, ViewDecision, plan_winners
from prednbv.planning.candidates import RING_HEIGHTS, ring_candidates, validate_prediction
from prednbv.planning.frontier import FLOORS as FRONTIER_FLOORS
from prednbv.planning.frontier import VISIBILITIES as FRONTIER_VISIBILITIES
from prednbv.planning.frontier import FrontierPlanner
from prednbv.planning.scorer import GAINS, HPR_RADII, HPR_SETS, VISIBILITIES, ViewScorer
from prednbv.sensors.camera import DepthCamera

THRESHOLDS = ("paper", "release")
COSTS = ("path", "straight")
STOPS = ("paper", "patient", "consensus", "map")
DISAGREEMENTS = ("chosen", "next")
MAP_SHARES = ("weighted", "target")
CHECK_GAINS = ("hybrid", "target")
RELEASE_FIELDS = ("gain", "threshold", "tau", "cost", "ring_heights", "revisit_radius", "unobserved_radius",
                  "hpr_radius", "hpr_exponent", "hpr_set", "visibility", "prediction_obstacles")
"""The settings the paper leaves open or the release changes: the paper's algorithm whatever they are."""
TRUST_MEMORY = 0.5
"""Weight of the previous trust when a capture updates it (exponential average)."""

# The "observed" baseline: Pred-NBV whose prediction is the observed cloud itself.
ObservedCompleter = IdentityCompleter


class MapLeft(NamedTuple):
    """What the map sees left after a capture (:meth:`PredNBVPlanner.map_left`)."""

    key: tuple | None
    """(step, points seen) of the capture it was scored after."""
    share: float | None
    """The next candidates' best frontier count / the largest any decision of the episode saw."""
    count: float
    """The next candidates' best frontier count."""


@dataclass(frozen=True)
class PredNBVOptions:
    """Pred-NBV settings. The defaults are the robust planner; :meth:`paper` is the paper's algorithm exactly."""

    gain: str = "points"
    """'points': unobserved visible predicted points (paper); 'pixels': distinct pixels they hit (release)."""
    threshold: str = "paper"
    """'paper': keep views with I >= tau · max I; 'release': keep views with I > 0.90 · (max I + 1)."""
    tau: float | None = 0.6
    """The threshold fraction (0.6, the default: nearer views that keep 60 % of the best hybrid gain, fewer metres
    for more views); None: the paper's 0.95 for 'paper', 0.90 for 'release'."""
    cost: str = "path"
    """'path': RRT-Connect path length (paper); 'straight': straight-line distance, RRT only rejects (release)."""
    ring_heights: str = "paper"
    """'paper': outer rings at centre ± 0.25 z-range; 'release': centre ± half the top height above it."""
    ring_scale: float = 1.0
    """The candidate rings' radii × this (1: the paper's 1.5 and 1.2 × the prediction's farthest point from its
    centroid). 0.85 flies 0.58-0.67 of frontier's distance on 180 episodes, but 3 real-dev episodes end on one side
    of the target, under 0.97x frontier's coverage (benchmarks/RESULTS.md, eighth sitting)."""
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
    hpr_points: int | None = 3000
    """Points drawn per candidate hull (None: the whole prediction, exact HPR, the paper's operator). 3000 (the
    default) is 4x faster and closer to what a capture really adds (30 % error against exact HPR's 48 %, the best
    view as good; benchmarks/RESULTS.md, '## Planner speed'), though its gains differ from exact HPR's by 35 %."""
    frontier_visibility: str = "rays"
    """How the map's frontiers are found visible from a view: 'rays' (the default: a line of sight through the
    map's occupied voxels) or 'hpr' (hidden-point removal over the observed cloud and the frontier voxels, as the
    frontier baseline). Lines of sight rank views by what a capture adds better than HPR on 3000 points or exact
    HPR (rank correlation 0.70 against 0.46 and 0.53, `bench_map_gain.py`) in a ninth of the time, and remove
    most coverage collapses, for more flying (benchmarks/RESULTS.md, 'fourth sitting')."""
    frontier_floor: str = "ground"
    """Where the map's frontier box ends below: 'ground' (the default: the flight floor less the safety radius, so
    that the frontiers beside a low target's sides count) or 'flight' (the flight floor, as the frontier baseline;
    a 5 m tall train under a 4.75 m flight floor then has no frontier next to it)."""
    frontier_hpr_points: int | None = 3000
    """With ``frontier_visibility='hpr'``: points drawn per hull (None: every point, as the frontier baseline)."""
    hpr_set: str = "prediction"
    """'prediction': hidden-point removal on the whole prediction, so observed surfaces occlude too (default);
    'unobserved': on the unobserved predicted points only, a literal reading of the paper's sentence, under which
    surfaces already seen hide nothing (see prednbv.planning.scorer)."""
    visibility: str = "hpr"
    """'hpr': hidden-point removal (paper, exact); 'zbuffer': a point z-buffer over all candidates at once,
    ~10x faster scoring but a different, approximate visibility (benchmarks/RESULTS.md, '## Planner speed')."""
    prediction_obstacles: bool = True
    """Treat the predicted points as obstacles for paths (besides observed points and occupied voxels)."""
    calibrate: bool = True
    """Trust the prediction as far as captures confirm what it promised (paper: False, trust always 1)."""
    frontier_gain: bool = True
    """Add the map's target frontiers to each view's gain, weighted by 1 − trust (paper: False)."""
    stop: str = "consensus"
    """'paper': the episode's ratio rule (a capture adds < 1 − stop_ratio of the points); 'patient': only once two
    captures in a row add that little (the second chosen with the map's frontiers in its gain); 'consensus' (the
    default): 'patient', but while the map disagrees (the best next view's frontier gain is at least
    ``map_remaining`` of the largest of the episode, see ``disagree_by``) the next view, the check view, keeps
    ``disagree_tau`` of the best ``check_gain``, and the episode stops when its capture adds little too, and one
    quiet capture stops it where the map sees little left (``map_exhausted``), and none where it sees next to
    nothing left (``map_empty``); 'map': the ratio rule, but only once no view sees target frontiers worth
    ``stop_frontiers`` of the surface seen (measured: 0.05 stops too early, 0.025 never stops;
    benchmarks/RESULTS.md)."""
    stop_frontiers: float = 0.05
    """With ``stop='map'``: go on while the best view sees frontier voxels next to the target whose area (count ×
    map voxel²) is at least this share of the target surface seen (points × point voxel²); the view budget stays
    the hard limit. 0.05 matches the paper's 5 % ratio rule."""
    quiet_surface: float = 0.003
    """With ``stop='patient'`` or ``'consensus'``: a capture adds little too when its new surface, its new points
    farther than the unobserved radius from every point seen before, is under this share of the points seen (0.003,
    the default; 0: the paper's ratio rule alone). New points beside surface already seen fill in its voxels and
    kept the ratio rule from holding long after the coverage was in. With the defaults' target share, on 140
    episodes: 0.003 flies 0.70 / 0.72 of frontier's distance (paper20 / real-dev) with 1 coverage collapse, 0.006
    0.68 / 0.70 with 2 (the fifth sitting's default: 0.78 / 0.71 with 3; benchmarks/RESULTS.md, sixth sitting)."""
    quiet_captures: int = 2
    """With ``stop='patient'`` or ``'consensus'``: how many captures in a row must add little (2: the default)."""
    map_remaining: float = 0.2
    """With ``stop='consensus'``: the map disagrees with a stop while the frontier gain ``disagree_by`` names is at
    least this share of the episode's largest (0.2, the default, with 'next' and ``map_share='target'``: the same
    share as ``map_exhausted``, so below it one quiet capture stops and from it the map asks for a check view; the
    sixth sitting's 0.3; the fifth sitting's 0.4 on the weighted share, whose simulated stops of 140 episodes
    collapse from 0.6 up; with 'chosen' the fourth sitting's 0.7; benchmarks/RESULTS.md)."""
    disagree_voxels: int = 30
    """With ``stop='consensus'`` and ``disagree_by='next'``: the map disagrees with a stop only while the best next
    view also sees at least this many target frontier voxels (the map's voxel is a 50th of the target's extent, so
    the count does not depend on its size; 0: off; with ``map_remaining`` 0 the map always disagrees). 30, the
    default: a share of the episode's largest count says little where that count was small, and check views flew
    up to 140 m to a dozen voxels and added nothing; the smallest count seen behind a check view that was needed is
    43. On 180 episodes: paper20's distance 0.740 → 0.686 of frontier's on the development seeds, real-dev's 0.725
    → 0.724, no coverage lost (benchmarks/RESULTS.md, eighth sitting)."""
    disagree_by: str = "next"
    """With ``stop='consensus'``, which frontier gain says whether the map disagrees with a stop: 'next' (the
    default: the best of the next candidates', against the largest any decision of the episode saw) or 'chosen'
    (the last chosen view's, against the largest of the episode's chosen views; the fourth sitting's, which stops
    where τ chose a view that saw little of a frontier the best view still sees)."""
    disagree_tau: float = 0.8
    """With ``stop='consensus'``: the threshold fraction of the check view, the view taken when the map disagrees
    with a stop (0.8, the default: the nearest of the views that keep 80 % of the best ``check_gain``; 1: the best
    view itself). If its capture adds little too, the episode stops."""
    check_gain: str = "target"
    """With ``stop='consensus'``: what the check view is ranked by: 'target' (the default: the frontier voxels next
    to the target it sees, the count the map's disagreement measures; the hybrid gain where no view sees any) or
    'hybrid' (the decision's gain, as the sixth sitting). With ``map_remaining`` 0.2 and ``disagree_tau`` 0.8, on
    180 episodes: no coverage collapse, where the sixth sitting's default had one, for 0.717 / 0.715 of frontier's
    distance on the development seeds (paper20 / real-dev; the sixth sitting's 0.700 / 0.717; benchmarks/RESULTS.md,
    seventh sitting)."""
    map_share: str = "target"
    """With ``stop='consensus'``, which frontier count the map's shares (``map_exhausted``, ``map_remaining`` with
    ``disagree_by='next'``) compare: 'target' (the default: the frontier voxels next to the target alone, stale ones
    left out) or 'weighted' (the map's gain that ranks views, where the target's frontier voxels weigh 10 and the
    others 1: the fifth sitting's). Most of the weighted gain lies away from the target, so its shares said little
    about the surface left: on 180 episodes with ``quiet_surface`` 0.006, 'target' with ``map_remaining`` 0.3 has 3
    coverage collapses (worst 0.959) where 'weighted' with 0.4 has 5 (worst 0.918), for less flying on paper20
    (benchmarks/RESULTS.md)."""
    map_exhausted: float = 0.2
    """With ``stop='consensus'``: one quiet capture ends the episode when no candidate's frontier gain is at
    least this share of the largest the episode's decisions saw (the map sees little left to look at; 0: off,
    only the patient rule stops). Simulated exactly on 100 episodes before it was chosen: distance 0.93 → 0.87
    (paper20) and 0.81 → 0.69 (real-dev) of frontier's, one new coverage collapse (benchmarks/RESULTS.md)."""
    map_empty: float = 0.1
    """With ``stop='consensus'``: the episode ends before the next flight, without a quiet capture, when no
    candidate's frontier gain is at least this share of the largest the episode's decisions saw (the map sees next
    to nothing left; 0: off). Most episodes ended on one quiet capture after the map had seen little left, and that
    last flight was a seventh to a fifth of their distance. 0.1, the default: on 180 episodes the distance falls
    0.698 → 0.677 (paper20) and 0.722 → 0.696 (real-dev) of frontier's, with no coverage collapse; from 0.12 up
    gr1_humanoid s3 collapses (benchmarks/RESULTS.md, ninth sitting)."""
    stale_frontier: int = 3
    """A frontier voxel still a frontier after this many captures from views that had it in sight no longer counts
    in the map's gains: what those views could not resolve (inside the object, behind gaps finer than the map) the
    next ones will not either, and it would keep the map disagreeing with a stop (0: every frontier counts). 3, the
    default: near views taken one after another see the same frontier, so after 2 a side not yet seen could drop
    out of the map's count and one quiet capture stopped the episode (airplane-1 s4 at 0.94x frontier's coverage); on
    180 episodes 3 has no coverage collapse for the same distance on paper20 and +0.004 on real-dev (the seventh
    sitting's 2; benchmarks/RESULTS.md, eighth sitting)."""
    min_move: float = 0.0
    """Views within this × the prediction's bounding radius of a visited position are not flown to (0: only the
    views already taken, as ``revisit_radius``; the larger of the two applies)."""
    map_view: bool = False
    """With ``stop='consensus'``: once the map disagrees with a stop, the frontier baseline finishes the episode
    (its views: rings around the observed cloud, the map's target frontiers by exact hidden-point removal; its stop:
    the episode's ratio rule on one capture) instead of one best hybrid view. With ``map_remaining=0`` the map
    always disagrees and every episode ends so (benchmarks/RESULTS.md: fewer coverage collapses, more flying)."""
    rotations: int = 1
    """Test-time rotations of the completer's input about z (>= 2: :class:`~prednbv.completion.base.RotationEnsemble`);
    each predicted point then counts by its agreement, the share of the other predictions with a point near it
    (points the predictions agree on count more; ``gain='points'`` only). 1: one prediction, every point counts 1."""

    def __post_init__(self):
        for name, allowed in (("gain", GAINS), ("threshold", THRESHOLDS), ("cost", COSTS),
                              ("ring_heights", RING_HEIGHTS), ("hpr_radius", HPR_RADII),
                              ("hpr_set", HPR_SETS), ("visibility", VISIBILITIES), ("stop", STOPS),
                              ("frontier_visibility", FRONTIER_VISIBILITIES), ("frontier_floor", FRONTIER_FLOORS),
                              ("disagree_by", DISAGREEMENTS), ("map_share", MAP_SHARES),
                              ("check_gain", CHECK_GAINS)):
            if getattr(self, name) not in allowed:
                raise ConfigError(f"PredNBVOptions.{name} must be one of {allowed}, got {getattr(self, name)!r}")
        if self.tau is not None and not 0 < self.tau <= 1:
            raise ConfigError(f"PredNBVOptions.tau must be in (0, 1] or None, got {self.tau}")
        if not 0 < self.disagree_tau <= 1:
            raise ConfigError(f"PredNBVOptions.disagree_tau must be in (0, 1], got {self.disagree_tau}")
        for name in ("revisit_radius", "unobserved_radius"):
            value = getattr(self, name)
            if value is not None and not (np.isfinite(value) and value > 0):
                raise ConfigError(f"PredNBVOptions.{name} must be positive metres or None, got {value}")
        for name, least in (("quiet_captures", 1), ("rotations", 1), ("stale_frontier", 0), ("disagree_voxels", 0)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < least:
                raise ConfigError(f"PredNBVOptions.{name} must be a whole number >= {least}, got {value!r}")
        if self.map_view and (self.stop != "consensus" or not self.frontier_gain):
            raise ConfigError("PredNBVOptions.map_view finishes where the map disagrees with the consensus stop: "
                              f"needs stop='consensus' and frontier_gain=True, got stop={self.stop!r}, "
                              f"frontier_gain={self.frontier_gain}")
        if self.rotations > 1 and self.gain != "points":
            raise ConfigError("PredNBVOptions.rotations > 1 weighs predicted points by agreement: needs gain='points'")
        if not (np.isfinite(self.ring_scale) and self.ring_scale > 0):
            raise ConfigError(f"PredNBVOptions.ring_scale must be a positive number, got {self.ring_scale}")
        for name in ("stop_frontiers", "min_move", "map_remaining", "map_exhausted", "map_empty", "quiet_surface"):
            if not (np.isfinite(getattr(self, name)) and getattr(self, name) >= 0):
                raise ConfigError(f"PredNBVOptions.{name} must be a number >= 0, got {getattr(self, name)}")
        ViewScorer(hpr_exponent=self.hpr_exponent, hpr_points=self.hpr_points)  # validates the HPR settings
        ViewScorer(hpr_points=self.frontier_hpr_points)

    @classmethod
    def paper(cls) -> PredNBVOptions:
        """The paper's algorithm exactly: predicted gain by exact hidden-point removal, the ratio stop rule, no
        minimum move."""
        return cls(calibrate=False, frontier_gain=False, stop="paper", min_move=0.0, hpr_points=None, tau=None)

    @classmethod
    def release(cls) -> PredNBVOptions:
        """Every setting as in the authors' released code (on the paper's algorithm)."""
        return replace(cls.paper(), gain="pixels", threshold="release", cost="straight", ring_heights="release",
                       revisit_radius=5.0, unobserved_radius=0.01, hpr_radius="release")

    @property
    def paper_algorithm(self) -> bool:
        """Whether these options run the paper's algorithm (with any of the settings it leaves open or the
        release changes)."""
        return self == replace(type(self).paper(), **{f: getattr(self, f) for f in RELEASE_FIELDS})

    @property
    def fraction(self) -> float:
        return self.tau if self.tau is not None else (0.95 if self.threshold == "paper" else 0.90)


class PredNBVPlanner(Planner):
    """Pred-NBV with any :class:`~prednbv.completion.base.Completer`.

    completer : maps the observed cloud (world frame) to a predicted cloud (world frame).
    options : :class:`PredNBVOptions` (None: the defaults, the robust planner).
    name : label in results ('prednbv'; the baselines built on it use 'observed' and 'oracle').
    """

    def __init__(self, completer: Completer, options: PredNBVOptions | None = None, name: str = "prednbv"):
        if not isinstance(completer, Completer):
            raise ConfigError(f"completer must be a prednbv.completion.base.Completer, got {type(completer).__name__}")
        if options is not None and not isinstance(options, PredNBVOptions):
            raise ConfigError(f"options must be PredNBVOptions, got {type(options).__name__}")
        self.completer, self.options, self.name = completer, options or PredNBVOptions(), name
        self._forget()

    def reset(self, rng: np.random.Generator) -> None:
        super().reset(rng)
        self._forget()

    def _forget(self) -> None:
        self._cache, self.trust, self._promise, self._quiet = (None, None), 1.0, None, 0
        self._frontiers: list[float | None] = []  # each chosen view's frontier gain (None: the map not scored)
        self._frontier_best: list[float] = []  # each decision's largest map_share count (where the map was scored)
        self._handed = (None, None)  # the stop rule's frontier gains of the next candidates, for the next decision
        self._sight = (None, None, None)  # the candidates last scored against the map: (view, voxel key) in sight
        self._looked = np.zeros(0, dtype=np.int64)  # the frontier voxel keys each chosen view had in sight
        self._carried = {"prediction": 0.0, "scoring": 0.0}  # seconds the stop rule spent for the next decision
        self._check_view, self._escalated = False, False  # next view: at disagree_tau; done once this quiet run
        self._target = (None, None)  # the candidates last scored against the map: their target frontier counts
        self._left = MapLeft(None, None, 0.0)  # per capture, from map_left
        self._map_mode = False  # the frontier baseline finishes the episode (map_view)

    def predict(self, state: PlannerState) -> np.ndarray:
        """(P, 3) the completer's prediction for ``state`` (cached per step); PlanningError if degenerate."""
        return self._predictions(state)[0]

    def agreement(self, state: PlannerState) -> np.ndarray | None:
        """(P,) agreement of the predicted points across test-time rotations (None with ``rotations`` 1)."""
        return self._predictions(state)[1]

    def _predictions(self, state: PlannerState) -> tuple[np.ndarray, np.ndarray | None]:
        key = (state.step, len(state.observed))
        if self._cache[0] != key:
            if self.options.rotations > 1:
                many = RotationEnsemble(self.completer, self.options.rotations).complete_many(state.observed.points)
                self._cache = (key, (validate_prediction(many.cloud), many.agreement))
            else:
                self._cache = (key, (validate_prediction(self.completer.complete(state.observed.points)), None))
        return self._cache[1]

    def candidates(self, state: PlannerState) -> np.ndarray:
        return ring_candidates(self.predict(state), self.options.ring_heights, bounds=state.bounds,
                               scale=self.options.ring_scale).poses

    def scorer(self, state: PlannerState) -> ViewScorer:
        o = self.options
        camera = state.sensor if isinstance(state.sensor, DepthCamera) else None
        return ViewScorer(camera, o.gain, self.unobserved_radius(state), o.hpr_radius, o.hpr_exponent, o.hpr_points,
                          hpr_set=o.hpr_set, visibility=o.visibility)

    def unobserved_radius(self, state: PlannerState) -> float:
        return self.options.unobserved_radius or 2 * state.observed.voxel_size

    def select(self, state: PlannerState) -> ViewDecision:
        o, timings = self.options, {}
        if self._map_mode:
            return self._map_view(state)
        t0 = time.perf_counter()
        prediction = self.predict(state)
        t1 = time.perf_counter()
        self._update_trust(state)
        poses = self.candidates(state)
        scores = self.scorer(state).score(prediction, state.observed.points, poses)
        agreement = self.agreement(state)
        if agreement is not None:
            scores = scores._replace(gains=scores.counted.astype(np.float64) @ agreement)
        gains, frontier = self.hybrid_gains(state, poses, scores.gains)
        t2 = time.perf_counter()
        obstacles = np.concatenate([state.observed.points, prediction]) if o.prediction_obstacles \
            else state.observed.points
        open_ = self._not_revisited(poses, state, prediction)
        costs = np.linalg.norm(poses[:, :3, 3] - state.position, axis=1) if o.cost == "straight" else None
        check_view, self._check_view = self._check_view, False
        if check_view and o.check_gain == "target" and frontier is not None:
            target = self._target_counts(state, poses)
            gains = target if target.max(initial=0.0) > 0 else gains
        winners = plan_winners(state.path_planner(obstacles), state.position, poses[:, :3, 3], gains, open_,
                               o.threshold, o.disagree_tau if check_view else o.fraction, state.plan_time, costs)
        carried, self._carried = self._carried, {"prediction": 0.0, "scoring": 0.0}
        timings.update(prediction=t1 - t0 + carried["prediction"], scoring=t2 - t1 + carried["scoring"],
                       path_planning=time.perf_counter() - t2)
        decision = self.decide(poses, gains, winners, open_, costs, prediction, timings)
        if decision.index is not None:
            self._promise = (prediction[scores.counted[decision.index]], len(state.observed))
            self._frontiers.append(None if frontier is None else float(frontier[decision.index]))
            self._remember_sight(state, poses, decision.index)
        if frontier is not None:
            self._frontier_best.append(float(self._shared(state, poses, frontier).max(initial=0.0)))
        diagnostics = self.diagnostics(decision.index, scores, frontier, len(prediction))
        return decision._replace(diagnostics=diagnostics | ({"best_view": True} if check_view else {}))

    def _map_view(self, state: PlannerState) -> ViewDecision:
        """The frontier baseline's decision, taken when the map disagrees with a stop (``map_view``)."""
        decision = FrontierPlanner().select(state)
        if decision.index is not None:
            self._frontiers.append(None)  # the baseline's exact gains do not compare with the hybrid's
        return decision._replace(diagnostics=dict(trust=self.trust, frontier_gain=decision.gain, best_view=True,
                                                  map_view=True))

    def diagnostics(self, index, scores, frontier, predicted_points: int) -> dict:
        """Per-step figures: the trust, the chosen view's predicted gain (and as a share of the prediction, which
        compares with the coverage the capture then adds), its frontier gain, the largest frontier gain of the
        candidates and their largest count of frontier voxels next to the target; ``best_view`` marks a view taken
        at ``disagree_tau`` because the map disagreed with a stop (the name predates ``disagree_tau``: at 1, the best
        view)."""
        if index is None:
            return dict(trust=self.trust)
        gain = float(scores.gains[index])
        return dict(trust=self.trust, predicted_gain=gain, predicted_share=gain / max(predicted_points, 1),
                    frontier_gain=None if frontier is None else float(frontier[index]),
                    frontier_best=None if frontier is None else float(frontier.max(initial=0.0)),
                    frontier_target_best=None if frontier is None else float(self._target[1].max(initial=0.0)))

    def hybrid_gains(self, state: PlannerState, poses: np.ndarray, predicted: np.ndarray):
        """(K,) gains to rank views by and (K,) map frontier gains (None without ``frontier_gain``):
        trust × predicted / max + (1 − trust) × frontier / max, or the predicted gains alone."""
        if not self.options.frontier_gain:
            return predicted, None
        if self.trust == 1.0:  # the map's weight is 0: the same ranking without scoring its frontiers
            return _unit(predicted), None
        frontier = self.frontier_gains(state, poses)
        return self.trust * _unit(predicted) + (1 - self.trust) * _unit(frontier), frontier

    def frontier_gains(self, state: PlannerState, poses: np.ndarray, target_only: bool = False) -> np.ndarray:
        """(K,) target-weighted frontier voxels of the map each view sees (the frontier baseline's gain), or with
        ``target_only`` the number of frontier voxels next to the observed target it sees; stale frontier voxels
        (``stale_frontier``) count 0. Gains the stop rule scored for the next candidates (:meth:`map_left`)
        are handed to the decision that follows, once."""
        key = _frontier_key(state, poses, target_only)
        handed, self._handed = self._handed, (None, None)
        if handed[0] == key:
            return handed[1]
        o = self.options
        planner = FrontierPlanner(hpr_points=o.frontier_hpr_points, visibility=o.frontier_visibility,
                                  floor=o.frontier_floor)
        voxels, weights = planner.frontiers(state)
        if len(voxels) == 0:
            self._sight = (key, np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64))
            self._target = (key, np.zeros(len(poses)))
            return np.zeros(len(poses))
        keys = pack_voxel_keys(voxel_keys(voxels, state.occupancy.resolution))
        fresh = ~self._stale(keys)
        target = ((weights > 1) & fresh).astype(np.float64)
        weights = target if target_only else np.where(fresh, weights, 0.0)
        view, voxel = planner.sight(state, poses, voxels)
        self._sight = (key, view, keys[voxel])
        self._target = (key, np.bincount(view, weights=target[voxel], minlength=len(poses)))
        return np.bincount(view, weights=weights[voxel], minlength=len(poses))

    def _shared(self, state: PlannerState, poses: np.ndarray, gains: np.ndarray) -> np.ndarray:
        """The frontier counts ``map_share`` names for ``poses``, whose weighted frontier gains are ``gains``."""
        return gains if self.options.map_share == "weighted" else self._target_counts(state, poses)

    def _target_counts(self, state: PlannerState, poses: np.ndarray) -> np.ndarray:
        """(K,) the frontier voxels next to the target each of ``poses`` sees (scored with their frontier gains)."""
        key, target = self._target
        assert key[:3] == _frontier_key(state, poses, False)[:3], "the target counts belong to other candidates"
        return target

    def _stale(self, keys: np.ndarray) -> np.ndarray:
        """(F,) bool: the frontier voxels of ``keys`` that ``stale_frontier`` chosen views had in sight."""
        if self.options.stale_frontier == 0 or len(self._looked) == 0:
            return np.zeros(len(keys), dtype=bool)
        looked, times = np.unique(self._looked, return_counts=True)
        at = np.minimum(np.searchsorted(looked, keys), len(looked) - 1)
        return (looked[at] == keys) & (times[at] >= self.options.stale_frontier)

    def _remember_sight(self, state: PlannerState, poses: np.ndarray, index: int) -> None:
        """Count the frontier voxels the chosen view ``index`` has in sight (if the map scored these candidates)."""
        key, view, keys = self._sight
        if key == _frontier_key(state, poses, False):
            self._looked = np.concatenate([self._looked, keys[view == index]])

    def stop_reason(self, state: PlannerState, before: int, ratio: float) -> str:
        """The paper's ratio rule; with ``stop='patient'`` only once it held on ``quiet_captures`` captures in a
        row, with ``stop='consensus'`` besides only once the map agrees or the view taken since it disagreed
        added little too, or at once where the map sees next to nothing left (see ``PredNBVOptions.stop``); with
        ``stop='map'`` only once no view sees target frontiers whose area is ``stop_frontiers`` of the target
        surface seen (frontier voxels × map voxel², points × point voxel²)."""
        reason = super().stop_reason(state, before, ratio)
        if not reason and not self._map_mode:  # the frontier finish stops on the ratio rule alone
            reason = self._little_surface(state, before)
        self._quiet = self._quiet + 1 if reason else 0
        self._escalated = self._escalated and self._quiet > 0
        if not reason and self.options.stop == "consensus" and not self._map_mode \
                and self._map_below(state, self.options.map_empty):
            return (f"converged: the map sees next to nothing left: {self._left.count:g} target frontier voxels in "
                    f"the best view's sight, {self._left.share:.2f} of the episode's most")
        if not reason or self.options.stop == "paper" or self._map_mode:
            return reason
        if self.options.stop == "consensus" and self.map_exhausted(state):
            return f"{reason}, and the map sees little left"
        if self.options.stop in ("patient", "consensus"):
            if self._quiet < self.options.quiet_captures:
                return ""
            if self.options.stop == "consensus" and not self._escalated and self.map_disagrees(state):
                self._escalated = True
                self._map_mode, self._check_view = self.options.map_view, not self.options.map_view
                return ""
            return f"{reason}, on {self._quiet} captures in a row"
        best = float(self.frontier_gains(state, self.candidates(state), target_only=True).max(initial=0.0))
        area = best * state.occupancy.resolution ** 2
        enough = self.options.stop_frontiers * len(state.observed) * state.observed.voxel_size ** 2
        if area >= enough:
            return ""
        return f"{reason}, and no view sees enough target frontier ({area:.3g} < {enough:.3g} m²)"

    def _little_surface(self, state: PlannerState, before: int) -> str:
        """Why the capture just taken added little new surface (``quiet_surface``), or ''."""
        share, after = self.options.quiet_surface, len(state.observed)
        if share <= 0 or self.options.stop not in ("patient", "consensus"):
            return ""
        surface = new_surface(state.observed, before, self.unobserved_radius(state))
        if surface >= share * after:
            return ""
        return f"converged: new surface {surface} < {share:g} x {after} points seen"

    def map_exhausted(self, state: PlannerState) -> bool:
        """Whether no candidate's frontier gain is ``map_exhausted`` of the largest any decision of the episode
        saw (False before the map was first scored, or with ``map_exhausted`` 0)."""
        return self._map_below(state, self.options.map_exhausted)

    def _map_below(self, state: PlannerState, share: float) -> bool:
        """Whether no candidate's frontier gain is ``share`` of the largest any decision of the episode saw (False
        before the map was first scored, or with ``share`` 0)."""
        if share <= 0:
            return False
        left = self.map_left(state)
        return left is not None and left < share

    def map_disagrees(self, state: PlannerState) -> bool:
        """Whether the frontier gain ``disagree_by`` names is at least ``map_remaining`` of the episode's largest
        (with 'next', besides at least ``disagree_voxels`` voxels)."""
        if self.options.disagree_by == "next":
            left = self.map_left(state) or 0.0  # scored even when not needed: the next decision reuses the gains
            if self.options.map_remaining <= 0:  # the map always disagrees, whatever the count
                return True
            return left >= self.options.map_remaining and self._left.count >= self.options.disagree_voxels
        scored = [gain for gain in self._frontiers if gain is not None]
        if not self._frontiers or self._frontiers[-1] is None or max(scored) <= 0:
            return False
        return self._frontiers[-1] >= self.options.map_remaining * max(scored)

    def map_left(self, state: PlannerState) -> float | None:
        """The next candidates' best frontier gain / the largest any decision of the episode saw (None before the
        map was first scored, or where it never saw a frontier). Scored once per capture; the gains are handed to
        the next decision and the time spent counts in its timings."""
        if not self._frontier_best:
            return None
        key = (state.step, len(state.observed))
        if self._left.key == key:
            return self._left.share
        t0 = time.perf_counter()
        poses = self.candidates(state)
        t1 = time.perf_counter()
        gains = self.frontier_gains(state, poses)
        self._handed = (_frontier_key(state, poses, False), gains)
        self._carried = {"prediction": t1 - t0, "scoring": time.perf_counter() - t1}  # counted in the next step
        best = float(self._shared(state, poses, gains).max(initial=0.0))
        top = max(*self._frontier_best, best)
        self._left = MapLeft(key, best / top if top > 0 else None, best)
        return self._left.share

    def _update_trust(self, state: PlannerState) -> None:
        """Trust <- average of itself and the share of the last view's promised points the capture confirmed."""
        if not self.options.calibrate or self._promise is None:
            return
        promised, before = self._promise
        self._promise = None
        if len(state.observed) == before or len(promised) == 0:
            confirmed = 0.0 if len(promised) else 1.0
        else:
            distance, _ = cKDTree(state.observed.points).query(promised, k=1)
            confirmed = float(np.mean(distance <= self.unobserved_radius(state)))
        self.trust = TRUST_MEMORY * self.trust + (1 - TRUST_MEMORY) * confirmed

    def decide(self, poses, gains, winners, open_, costs, prediction, timings) -> ViewDecision:
        """The cheapest reachable view among the :func:`~prednbv.planning.base.plan_winners` ones (path length,
        or the given ``costs``: straight-line distance under the release cost)."""
        if winners.best is not None and not winners.keep.any():
            reason = f"no candidate passes the release threshold (max gain {winners.best:g})"
        else:
            why = "unreachable" if open_.all() else "unreachable or too near a visited pose"
            reason = f"all {len(poses)} candidates {why}"
        return self.choose(poses, gains, winners.paths, winners.keep, reason,
                           costs=costs,
                           prediction=prediction, timings=timings)

    def _not_revisited(self, poses: np.ndarray, state: PlannerState, prediction: np.ndarray) -> np.ndarray:
        if len(state.visited) == 0:
            return np.ones(len(poses), dtype=bool)
        radius = max(self.options.revisit_radius or state.safety_radius, self.options.min_move * _radius(prediction))
        d = np.linalg.norm(poses[:, None, :3, 3] - state.visited[None], axis=2).min(axis=1)
        return d > radius


def _frontier_key(state: PlannerState, poses: np.ndarray, target_only: bool) -> tuple:
    """What the map's frontier gains of ``poses`` depend on in an episode: the step, the points seen, the views."""
    return state.step, len(state.observed), np.asarray(poses).tobytes(), target_only


def _unit(values: np.ndarray) -> np.ndarray:
    """``values`` / their maximum (zeros stay zeros)."""
    top = float(np.max(values, initial=0.0))
    return values / top if top > 0 else np.zeros_like(values, dtype=np.float64)


def _radius(points: np.ndarray) -> float:
    """Bounding radius of (N, 3) points about their box centre."""
    center = (points.min(axis=0) + points.max(axis=0)) / 2
    return float(np.linalg.norm(points - center, axis=1).max())
