"""Pred-NBV's options: :class:`PaperOptions` (the paper's algorithm and where the authors' release differs) and
:class:`PredNBVOptions` (the robust default: the paper's options plus one nested options object per layer, None
switching that layer off). Why each default was chosen is in ``benchmarks/RESULTS.md`` and ``HISTORY.md``."""

from __future__ import annotations

import numbers
from dataclasses import dataclass, fields, replace

import numpy as np

from prednbv.errors import ConfigError, check_choice
from prednbv.planning.baselines.frontier import FLOORS
from prednbv.planning.baselines.frontier import VISIBILITIES as MAP_VISIBILITIES
from prednbv.planning.views.candidates import RING_HEIGHTS
from prednbv.planning.views.scorer import GAINS, HPR_RADII, HPR_SETS, VISIBILITIES, ViewScorer

THRESHOLDS = ("paper", "release")
MEASURES = ("sensor", "volume", "frontier")
JUDGES = ("measure", "share", "forecast")
COSTS = ("path", "straight")


def _whole(owner: str, name: str, value, least: int) -> None:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < least:
        raise ConfigError(f"{owner}.{name} must be a whole number >= {least}, got {value!r}")


def _at_least_zero(owner: str, *names_values) -> None:
    for name, value in names_values:
        if isinstance(value, bool) or not isinstance(value, numbers.Real) or not (np.isfinite(value) and value >= 0):
            raise ConfigError(f"{owner}.{name} must be a number >= 0, got {value!r}")


def _fraction(owner: str, name: str, value) -> None:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not 0 < value <= 1:
        raise ConfigError(f"{owner}.{name} must be in (0, 1], got {value!r}")


@dataclass(frozen=True)
class PaperOptions:
    """The paper's Pred-NBV (§III-B); every field where the authors' release differs is an option
    (:meth:`release` sets them all)."""

    gain: str = "points"
    """'points': unobserved visible predicted points (paper); 'pixels': distinct pixels they hit (release)."""
    threshold: str = "paper"
    """'paper': keep views with I >= tau · max I; 'release': keep views with I > 0.90 · (max I + 1)."""
    tau: float | None = None
    """The threshold fraction; None: the paper's 0.95 for 'paper', 0.90 for 'release'."""
    cost: str = "path"
    """'path': RRT-Connect path length (paper); 'straight': straight-line distance, RRT only rejects (release)."""
    ring_heights: str = "paper"
    """'paper': outer rings at centre ± 0.25 z-range; 'release': centre ± half the top height above it; 'band':
    the paper's, moved out where a level sensor's band (a LiDAR's) from them would not reach the top or bottom of
    the prediction and the inspection box (:func:`~prednbv.planning.views.candidates.ring_candidates`)."""
    revisit_radius: float | None = None
    """Drop candidates within this many metres of a visited position (release: 5.0); None: within the safety
    radius, i.e. only views already taken."""
    unobserved_radius: float | None = None
    """A predicted point is unobserved if no observed point is this near (release: 0.01); None: 2 voxels of the
    observed cloud, the coverage radius."""
    hpr_radius: str = "katz"
    """'katz': R = farthest point × 10**hpr_exponent; 'release': R = 100 × the cloud's diameter."""
    hpr_exponent: float = 2.0
    """The exponent of the 'katz' hidden-point-removal radius."""
    hpr_points: int | None = None
    """Points drawn per candidate hull (None: the whole prediction, exact HPR, the paper's operator)."""
    hpr_set: str = "prediction"
    """'prediction': hidden-point removal on the whole prediction, so observed surfaces occlude too;
    'unobserved': on the unobserved predicted points only (a literal reading of the paper's sentence)."""
    visibility: str = "hpr"
    """'hpr': hidden-point removal (paper); 'zbuffer': a point z-buffer over all candidates at once (faster,
    approximate)."""
    prediction_obstacles: bool = True
    """Paths keep the safety radius from the predicted points too (besides observed points and occupied voxels)."""
    rotations: int = 1
    """Test-time rotations of the completer's input about z (>= 2: each predicted point counts by its agreement
    across the rotated predictions, ``gain='points'`` only); 1: one prediction."""
    veto: bool = False
    """The occupancy map judges the prediction (not in the paper): the completer is given the map's free space,
    the predicted points in voxels observed free are dropped, and the rest count by the completer's per-point
    confidence (``gain='points'`` only; a completer with one sure prediction counts every point once)."""

    def __post_init__(self):
        owner = type(self).__name__
        for name, allowed in (("gain", GAINS), ("threshold", THRESHOLDS), ("cost", COSTS),
                              ("ring_heights", RING_HEIGHTS), ("hpr_radius", HPR_RADII), ("hpr_set", HPR_SETS),
                              ("visibility", VISIBILITIES)):
            check_choice(f"{owner}.{name}", getattr(self, name), allowed)
        if self.tau is not None:
            _fraction(owner, "tau", self.tau)
        for name in ("revisit_radius", "unobserved_radius"):
            value = getattr(self, name)
            if value is not None and not (np.isfinite(value) and value > 0):
                raise ConfigError(f"{owner}.{name} must be positive metres or None, got {value}")
        _whole(owner, "rotations", self.rotations, 1)
        if self.rotations > 1 and self.gain != "points":
            raise ConfigError(f"{owner}.rotations > 1 weighs predicted points by agreement: needs gain='points'")
        if not isinstance(self.veto, bool):
            raise ConfigError(f"{owner}.veto must be True or False, got {self.veto!r}")
        ViewScorer(hpr_exponent=self.hpr_exponent, hpr_points=self.hpr_points)  # validates the HPR settings

    @classmethod
    def release(cls):
        """Every setting as in the authors' released code, on the paper's algorithm."""
        return replace(cls.paper(), gain="pixels", threshold="release", cost="straight", ring_heights="release",
                       revisit_radius=5.0, unobserved_radius=0.01, hpr_radius="release")

    @classmethod
    def paper(cls):
        """The paper's algorithm exactly (for :class:`PredNBVOptions`: every layer off, exact HPR, τ = 0.95)."""
        return cls()

    @property
    def fraction(self) -> float:
        """The threshold fraction τ in force."""
        return self.tau if self.tau is not None else (0.95 if self.threshold == "paper" else 0.90)


@dataclass(frozen=True)
class TrustOptions:
    """Calibration: trust the prediction as far as captures confirm what it promised."""

    memory: float = 0.5
    """Weight of the previous trust when a capture updates it (an exponential average)."""

    def __post_init__(self):
        if not 0 <= self.memory < 1:
            raise ConfigError(f"TrustOptions.memory must be in [0, 1), got {self.memory!r}")


@dataclass(frozen=True)
class MapGainOptions:
    """The map's gain of a view (what the map says a capture there would see of the target), weighted by
    1 − trust, and the map's say in the consensus stop."""

    measure: str = "sensor"
    """The gain, and what a check view ranks by: 'frontier', the frontier voxels in sight weighted toward the
    observed target as the frontier baseline counts them, a check view ranking by those next to the target (misses
    a side never seen, and counts the gaps a sparse sensor leaves between its own rays); 'volume', the unknown
    voxels of the target's box (the inspection box; without one, the frontier search box) in the sensor's sight,
    where unseen target surface can be; 'sensor' (the default), 'volume' for a sensor with ``sparse_rays`` (a
    LiDAR, whose own gaps a frontier count would chase) and 'frontier' for the others (a camera, on which the
    volume flies farther for the same coverage; RESULTS.md, issue 29)."""
    visibility: str = "rays"
    """How a view sees a voxel: 'rays' (a line of sight through occupied voxels) or 'hpr'."""
    floor: str = "ground"
    """Where the frontier box ends below: 'ground' (the flight floor less the safety radius) or 'flight'."""
    hpr_points: int | None = 3000
    """With ``visibility='hpr'``: points drawn per hull (None: every point)."""
    stale_after: int = 3
    """A frontier voxel still a frontier after this many chosen views had it in sight no longer counts (0: off)."""
    stale_crossed: bool = False
    """Whether a chosen view counts toward a voxel's staleness only where one of its rays crosses the voxel
    (passes within half a voxel edge of its centre), not wherever the voxel is in its sight: a LiDAR's channels
    degrees apart leave whole voxels between them unsampled, which no capture failed to resolve. A camera's pixels
    cross every voxel in view: no effect there."""

    def measure_for(self, sensor) -> str:
        """'volume' or 'frontier': :attr:`measure`, with 'sensor' resolved for ``sensor``."""
        if self.measure != "sensor":
            return self.measure
        return "volume" if getattr(sensor, "sparse_rays", False) else "frontier"

    def __post_init__(self):
        check_choice("MapGainOptions.measure", self.measure, MEASURES)
        check_choice("MapGainOptions.visibility", self.visibility, MAP_VISIBILITIES)
        check_choice("MapGainOptions.floor", self.floor, FLOORS)
        _whole("MapGainOptions", "stale_after", self.stale_after, 0)
        ViewScorer(hpr_points=self.hpr_points)


@dataclass(frozen=True)
class QuietOptions:
    """The patient stop: the episode stops only once several captures in a row add little."""

    surface: float = 0.003
    """A capture adds little too when its new surface (new points beyond the unobserved radius of every point seen
    before) is under this share of the points seen (0: the paper's ratio rule alone)."""
    captures: int = 2
    """How many captures in a row must add little."""

    def __post_init__(self):
        _at_least_zero("QuietOptions", ("surface", self.surface))
        _whole("QuietOptions", "captures", self.captures, 1)


@dataclass(frozen=True)
class ConsensusOptions:
    """The consensus stop: the map must agree before a quiet run stops the episode.

    With ``judge='share'``, shares compare the best next view's count of frontier voxels next to the target with
    the most any decision of the episode saw."""

    judge: str = "measure"
    """How the map agrees: 'share', its target frontier's share of the episode's most (``remaining``,
    ``min_voxels``, ``exhausted``, ``empty``); 'forecast', the new surface it forecasts for the best next view (that
    view's map gain × the new surface per unit of map gain the episode's captures realised) under the quiet run's
    ``surface`` share of the points seen: a quiet run with a quiet forecast stops; one whose forecast is not quiet
    takes a check view, which stops the episode if it adds less new surface than that (RESULTS.md, issue 29);
    'measure' (the default), as the map's gain measures: 'forecast' with the volume, 'share' with the frontier
    count (whose views the shares were set with)."""
    memory: float = 0.5
    """With 'forecast': weight of the previous captures in the averages of new surface and map gain (exponential)."""
    learnt: bool = False
    """With 'forecast': a quiet forecast stops the episode only once the new surface per unit of map gain rests on
    as many captures as the quiet run is long (a rate learnt from one view of map gain 1 that added nothing
    forecasts 0 everywhere); before, the map disagrees and a check view is flown. False: from the first capture."""

    remaining: float = 0.2
    """The map disagrees with a stop while that share is at least this (0: the map always disagrees)."""
    min_voxels: int = 30
    """... and the best next view sees at least this many voxels."""
    exhausted: float = 0.2
    """Under this share, one quiet capture stops the episode (0: off)."""
    empty: float = 0.1
    """Under this share, the episode stops before the next flight, quiet or not (0: off)."""
    check_tau: float = 0.8
    """Where the map disagrees, the check view is the nearest keeping this share of the best target count."""

    def judge_for(self, measure: str | None) -> str:
        """'share' or 'forecast': :attr:`judge`, with 'measure' resolved for the map gain's ``measure`` ('volume'
        or 'frontier'; None: no map gain)."""
        if self.judge != "measure":
            return self.judge
        return "forecast" if measure == "volume" else "share"

    def __post_init__(self):
        check_choice("ConsensusOptions.judge", self.judge, JUDGES)
        if not 0 <= self.memory < 1:
            raise ConfigError(f"ConsensusOptions.memory must be in [0, 1), got {self.memory!r}")
        _at_least_zero("ConsensusOptions", ("remaining", self.remaining), ("exhausted", self.exhausted),
                       ("empty", self.empty))
        _whole("ConsensusOptions", "min_voxels", self.min_voxels, 0)
        _fraction("ConsensusOptions", "check_tau", self.check_tau)


LAYERS = {"trust": TrustOptions, "map_gain": MapGainOptions, "quiet": QuietOptions, "consensus": ConsensusOptions}
"""The robust planner's layers by field name, and the options class of each."""

FIELDS_ADDED = {"map_gain.stale_crossed": False, "consensus.learnt": False, "cover.peak": "every"}
"""Options added after episodes were saved (as ``--option`` keys), each with the value those episodes ran with:
the behaviour before the field existed. A saved episode without one resumes as run with that value, so a new
option does not refuse every benchmark folder (a default switched later still refuses the old episodes)."""


@dataclass(frozen=True)
class PredNBVOptions(PaperOptions):
    """The robust Pred-NBV: the paper's options (nearer views, hulls on 3000 points) and its layers, each an
    options object (None: the layer is off). :meth:`paper` is the paper's algorithm exactly."""

    tau: float | None = 0.6
    """The threshold fraction (0.6: the nearest of the views keeping 60 % of the best hybrid gain)."""
    hpr_points: int | None = 3000
    """Points drawn per candidate hull (None: exact HPR)."""
    trust: TrustOptions | None = TrustOptions()
    """Calibration of the prediction against captures (None: trust stays 1)."""
    map_gain: MapGainOptions | None = MapGainOptions()
    """The map's gain (None: the predicted gain alone)."""
    quiet: QuietOptions | None = QuietOptions()
    """The patient stop (None: the paper's ratio rule on one capture)."""
    consensus: ConsensusOptions | None = ConsensusOptions()
    """The consensus stop (needs ``quiet`` and ``map_gain``; None: off)."""
    frontier_finish: bool = False
    """Where the map disagrees with a stop, the frontier baseline finishes the episode instead of one check view."""
    veto: bool = False
    """The map vetoes predicted points in space observed free, and the rest count by their confidence (off until
    the suites are rerun with it: RESULTS.md, issue 25)."""

    def __post_init__(self):
        super().__post_init__()
        for name, cls in LAYERS.items():
            value = getattr(self, name)
            if value is not None and not isinstance(value, cls):
                raise ConfigError(f"PredNBVOptions.{name} must be {cls.__name__} or None, got {value!r}")
        if self.consensus is not None and (self.quiet is None or self.map_gain is None):
            raise ConfigError("PredNBVOptions.consensus asks the map before a quiet run stops: needs quiet and "
                              "map_gain, got " + ", ".join(f"{n}=None" for n in ("quiet", "map_gain")
                                                           if getattr(self, n) is None))
        if self.frontier_finish and self.consensus is None:
            raise ConfigError("PredNBVOptions.frontier_finish finishes where the map disagrees with the consensus "
                              "stop: needs consensus")

    @classmethod
    def paper(cls) -> PredNBVOptions:
        return cls(tau=None, hpr_points=None, trust=None, map_gain=None, quiet=None, consensus=None, veto=False)

    @property
    def paper_algorithm(self) -> bool:
        """Whether every layer is off (the paper's algorithm, with any of its fidelity options)."""
        return all(getattr(self, name) is None for name in LAYERS) and not self.frontier_finish

    def as_paper(self) -> PaperOptions:
        """The same fidelity options as a :class:`PaperOptions` (the layers dropped)."""
        return PaperOptions(**{f.name: getattr(self, f.name) for f in fields(PaperOptions)})
