"""The tour planner's options: :class:`CoverOptions` (its targets, candidates, cover and stop) and
:class:`TourOptions` (the robust Pred-NBV's options and layers with a cover), with its presets (the planner:
:mod:`~prednbv.planning.prednbv.tour`)."""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np

from prednbv.errors import ConfigError, check_choice
from prednbv.planning.baselines.offline import TOURS, check_lattice
from prednbv.planning.prednbv.options import ConsensusOptions, MapGainOptions, PredNBVOptions
from prednbv.planning.prednbv.tour_cover import ORDERS

TARGETS = ("both", "prediction", "map")
FRONTIER_WEIGHTS = ("one", "distrust")
PEAKS = ("every", "doubted")


@dataclass(frozen=True)
class CoverOptions:
    """The tour: its targets, its candidates, how much of the targets the cover must see and when it is done."""

    targets: str = "both"
    """'both': predicted points not yet observed (× trust) and the map's target frontier voxels; 'prediction' or
    'map': one of them (predicted points then count whatever the trust)."""
    coverage: float = 0.95
    """The cover sees this share of the target weight the candidates can see."""
    radii: tuple[float, ...] = (1.2, 1.6)
    """Lattice sphere radii, in the prediction's d_max about its centroid (the paper's rings use 1.2 and 1.5)."""
    elevations_deg: tuple[float, ...] = (-30.0, 15.0, 45.0, 90.0)
    """Lattice elevations above the centroid (90: one view straight above per radius); views below the lowest
    altitude allowed are lifted to it."""
    azimuth_step_deg: float = 30.0
    """Lattice azimuths 0, step, ... below 360°."""
    detour: float = 1.5
    """A leg whose straight segment the map blocks counts this many times its straight length."""
    tour: str = "threshold_accepting"
    """The TSP heuristic ordering the cover (as ``offline``'s: 'greedy', 'threshold_accepting', ...)."""
    order: str = "length"
    """How the cover is ordered (:mod:`~prednbv.planning.prednbv.tour_cover`): 'length', the shortest tour;
    'latency', that tour or the greedy rate order, whichever leaves the less target weight unseen along the way
    (the first leg, the one flown, then sees the most per metre it costs; ``keep`` compares tours by it too);
    'rate', the same with a third plan, a cover picked per metre of each leg among all candidates."""
    done: float = 0.02
    """The tour is complete when the target weight the candidates can see is under this share of the episode's
    most (0: only the layers' stops)."""
    tries: int = 3
    """Tour views tried in order for a path before the default's one-view decision is taken instead."""
    keep: bool = True
    """Keep the previous tour's next view (carried over as a candidate) as this tour's first unless the new tour
    costs less per target weight it covers (against the zig-zag of tours replanned from scratch; chosen on
    paper20 airplane-0 and rocket-0, seed 0: benchmarks/RESULTS.md)."""
    retire: bool = False
    """Predicted points that ``map_gain.stale_after`` chosen views promised and did not confirm stop being targets
    (as stale frontier voxels do)."""
    frontier_weight: str = "one"
    """What a frontier voxel counts with ``targets='both'``: 'one' whatever the trust; 'distrust', 1 − the
    prediction's weight in the decision (the trust, 0 where nothing is predicted), as the default's gain weighs
    the map against the prediction: a trusted prediction that sees the surface finished is not outvoted by the
    unknown space a thin object's shadow leaves (benchmarks/RESULTS.md, issue 24)."""
    peak: str = "every"
    """Which decisions' best target frontier count sets the consensus stop's episode peak (the "most" its shares
    ``exhausted`` and ``empty`` are of): 'every' decision that scores the map (the tour's from the first); 'doubted',
    only those where the prediction's weight is under 1, as the default's (whose map is out of the gain at trust 1),
    so the shares are of the same peak as the default's stop was set with (``prednbv-tour``'s default;
    benchmarks/RESULTS.md, issue 24)."""

    def __post_init__(self):
        check_choice("CoverOptions.targets", self.targets, TARGETS)
        check_choice("CoverOptions.peak", self.peak, PEAKS)
        check_choice("CoverOptions.frontier_weight", self.frontier_weight, FRONTIER_WEIGHTS)
        check_choice("CoverOptions.tour", self.tour, TOURS)
        check_choice("CoverOptions.order", self.order, ORDERS)
        if not 0 < self.coverage <= 1:
            raise ConfigError(f"CoverOptions.coverage must be in (0, 1], got {self.coverage!r}")
        check_lattice("CoverOptions", self.radii, self.elevations_deg, self.azimuth_step_deg, "d_max multiples")
        if not (np.isfinite(self.detour) and self.detour >= 1):
            raise ConfigError(f"CoverOptions.detour must be >= 1, got {self.detour!r}")
        if not 0 <= self.done < 1:
            raise ConfigError(f"CoverOptions.done must be in [0, 1), got {self.done!r}")
        if isinstance(self.tries, bool) or not isinstance(self.tries, numbers.Integral) or self.tries < 1:
            raise ConfigError(f"CoverOptions.tries must be a whole number >= 1, got {self.tries!r}")
        for name in ("keep", "retire"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(f"CoverOptions.{name} must be True or False, got {getattr(self, name)!r}")


@dataclass(frozen=True)
class TourOptions(PredNBVOptions):
    """The robust Pred-NBV's options and layers, plus the tour's (:class:`CoverOptions`)."""

    cover: CoverOptions = CoverOptions()
    """The tour's targets, candidates and cover."""
    map_gain: MapGainOptions | None = MapGainOptions(measure="frontier")
    """The map's gain, the frontier count with every sensor (the tour's tuning; not measured with the volume)."""
    consensus: ConsensusOptions | None = ConsensusOptions(judge="share")
    """The consensus stop, judged by the target frontier's share (the tour's tuning)."""

    def __post_init__(self):
        super().__post_init__()
        if not isinstance(self.cover, CoverOptions):
            raise ConfigError(f"TourOptions.cover must be CoverOptions, got {self.cover!r}")
        if self.cover.targets != "prediction" and self.map_gain is None:
            raise ConfigError(f"TourOptions.cover.targets={self.cover.targets!r} targets the map's frontiers: "
                              "needs map_gain")

    @classmethod
    def noprediction(cls) -> TourOptions:
        """The map's frontiers only: no calibration (nothing is predicted), no predicted points as obstacles."""
        return cls(trust=None, prediction_obstacles=False, cover=CoverOptions(targets="map"))

    @classmethod
    def veto_rate(cls) -> TourOptions:
        """``prednbv-tour``'s defaults: the map's veto, hulls on 1500 points, ``cover.order='rate'`` (the cover
        also picked per metre of each leg, among views keeping τ of the most) and ``cover.peak='doubted'`` (the
        stop's peak set as the default's). Measured on both suites' 20 objects × 5 seeds (benchmarks/RESULTS.md,
        issue 24). :class:`TourOptions` itself, the tour's defaults before, is the preset 'shortest' and
        ``oracle-tour``'s defaults."""
        return cls(veto=True, hpr_points=1500, cover=CoverOptions(order="rate", peak="doubted"))

    @classmethod
    def veto_latency(cls) -> TourOptions:
        """The map vetoes predicted points in space it saw empty (``veto``), the cover is ordered to see the most
        target weight soonest (``cover.order='latency'``) and the hulls are drawn on 1500 points (chosen on paper20
        airplane-0 and rocket-0 and real-dev milk_carton and dog, seed 0; benchmarks/RESULTS.md)."""
        return cls(veto=True, hpr_points=1500, cover=CoverOptions(order="latency"))
