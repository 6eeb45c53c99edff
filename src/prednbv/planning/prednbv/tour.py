"""The tour planner (``prednbv-tour``): Pred-NBV looking a whole tour ahead, replanned after every capture.

After each capture the *targets* are the predicted points not yet observed, each counting trust × the surface it
stands for in map voxels ((point spacing / map resolution)²), and the map's frontier voxels next to the target,
each counting 1 (stale ones left out, as the map-gain layer leaves them). The candidates are the paper's rings
about the prediction and a lattice of spheres about its centre (several radii and elevations, as ``offline``'s),
kept where the map lets the robot be (in the flight box, clear of obstacles, observed free inside the inspection
box). A greedy set cover (:func:`~prednbv.planning.baselines.offline.greedy_cover`) picks views that together see
``coverage`` of the target weight the candidates can see (predicted points by the robust scorer's visibility,
frontier voxels by the map's lines of sight); :func:`~prednbv.planning.baselines.offline.tour_order` orders them as
an open tour from the robot over map lengths (:func:`~prednbv.planning.prednbv.tour_cover.leg_costs`: free
straight segments, a blocked one counting ``detour`` × its length); the robot flies the first leg (RRT-Connect only
there, where its straight segment is blocked), captures, and plans again. With ``keep`` (the default) the previous
tour's next view is carried over as a candidate and flown first unless the tour planned afresh costs fewer metres
per target weight it covers, so a replanned tour does not zig-zag; with ``retire`` (off) predicted points that
``map_gain.stale_after`` chosen views promised and did not confirm stop being targets, as stale frontier voxels do.
With ``order='latency'`` the cover is ordered to see the most target weight soonest rather than by the shortest
tour (:mod:`~prednbv.planning.prednbv.tour_cover`); ``order='rate'`` adds a cover picked per metre of each leg
(the greedy cover's one far view for the last targets of a nearly finished object is what made the tour fly
farther than the default). ``prednbv-tour``'s defaults (:meth:`TourOptions.veto_rate`) are ``order='rate'``, the
map's veto of predicted points in space it saw empty (``veto``: most of the predicted weight a tour chases after
its first capture lies there), hulls on 1500 points and the stop's peak counted where the prediction is doubted
(``cover.peak='doubted'``, as the default's); :class:`TourOptions` itself (the preset 'shortest': the
shortest tour, no veto, 3000-point hulls) is the tour before them and ``oracle-tour``'s and
``tour-noprediction``'s base (benchmarks/RESULTS.md, issue 24).

The robust default's layers stay as they are (:class:`~prednbv.planning.prednbv.robust.PredNBVPlanner`):
calibration sets the trust from what captures confirm, stale frontiers drop out, the quiet run and the consensus
stop end the episode, and a check view answers the map's disagreement with a stop. The tour itself ends when what
the candidates can still see weighs under ``done`` of the most any decision of the episode could.

``oracle-tour`` is the tour handed the true surface as its prediction; ``tour-noprediction`` targets the map's
frontiers only and places its candidates about the observed cloud (no completer).
"""

from __future__ import annotations

import time
from dataclasses import replace
from functools import partial

import numpy as np

from prednbv.completion.base import Completer, IdentityCompleter
from prednbv.geometry import evenly_thinned, look_at_many
from prednbv.observation import pack_voxel_keys, unpack_voxel_keys, voxel_keys
from prednbv.planning.base import PlannerState, ViewDecision
from prednbv.planning.baselines.offline import (
    sphere_views,
)
from prednbv.planning.mapping.paths import PathPlanner
from prednbv.planning.prednbv.layers.map_gain import stale_keys
from prednbv.planning.prednbv.oracle import FixedCompleter
from prednbv.planning.prednbv.robust import PredNBVPlanner
from prednbv.planning.prednbv.tour_cover import (
    Targets,
    Tour,
    cover_tour,
    flown_first,
    leg_costs,
    leg_lengths,
    per_weight,
)
from prednbv.planning.prednbv.tour_options import CoverOptions, TourOptions
from prednbv.planning.registry import PlannerInputs, register_planner
from prednbv.planning.views.candidates import ring_candidates
from prednbv.planning.views.scorer import point_spacing

TARGET_POINTS = 400
"""At most this many of a step's remaining targets are kept in its diagnostics (for reports)."""


class TourPlanner(PredNBVPlanner):
    """Pred-NBV planning a tour over its targets, replanned after every capture (module docstring).

    completer : maps the observed cloud (world frame) to a predicted cloud (world frame).
    options : :class:`TourOptions` (None: the defaults).
    name : label in results.
    """

    options_type = TourOptions

    def __init__(self, completer: Completer, options: TourOptions | None = None, name: str = "prednbv-tour"):
        super().__init__(completer, options, name)

    def _forget(self) -> None:
        super()._forget()
        self.most = 0.0  # the most target weight any decision of the episode could see
        self.carried = None  # (3,) the previous tour's next view, with ``keep``
        self.promised = np.zeros(0, dtype=np.int64)  # packed voxel keys of predicted points chosen views promised

    def _map_in_gain(self, state: PlannerState) -> bool:
        """Whether the map's frontiers are targets: whatever the trust, or with ``frontier_weight='distrust'``
        where the prediction's weight is under 1 (as the default's gain)."""
        return (self.map_gain is not None and self.options.cover.targets != "prediction"
                and self.frontier_weight(state) > 0)

    def _peak_counts(self, state: PlannerState) -> bool:
        """Where the map is in the gain; with ``cover.peak='doubted'`` only where the prediction's weight is under 1
        (the default's rule)."""
        return self._map_in_gain(state) and (self.options.cover.peak == "every" or self.weight(state) != 1.0)

    def frontier_weight(self, state: PlannerState) -> float:
        """What a frontier voxel target counts in this decision (``CoverOptions.frontier_weight``)."""
        o = self.options.cover
        return 1.0 - self.weight(state) if o.targets == "both" and o.frontier_weight == "distrust" else 1.0

    # ----------------------------------------------------------------- the step's values
    def candidates(self, state: PlannerState) -> np.ndarray:
        """(K, 4, 4) the paper's rings about the prediction and the lattice about its centroid, where the map lets
        the robot be, every camera aimed at the centroid."""
        return self.cache.get(state, "poses", "scoring", lambda: self._candidates(state))

    def _candidates(self, state: PlannerState) -> np.ndarray:
        o = self.options.cover
        rings = ring_candidates(self.predict(state).points, self.options.ring_heights, bounds=state.bounds)
        lattice = sphere_views(rings.center, np.asarray(o.radii) * rings.d_max, o.elevations_deg, o.azimuth_step_deg)
        lattice[:, 2] = np.maximum(lattice[:, 2], state.bounds[0, 2])
        carried = np.zeros((0, 3)) if self.carried is None else self.carried[None]
        positions = np.concatenate([rings.positions, lattice, carried])
        positions = positions[self.flight(state).valid(positions)]
        return look_at_many(positions, rings.center) if len(positions) else np.zeros((0, 4, 4))

    def flight(self, state: PlannerState) -> PathPlanner:
        """This step's path planner: the observed points as obstacles, and the predicted ones with
        ``prediction_obstacles``."""
        def build():
            points = state.observed.points
            if self.options.prediction_obstacles:
                points = np.concatenate([points, self.predict(state).points])
            return state.path_planner(points)
        return self.cache.get(state, "flight", "path_planning", build)

    def targets(self, state: PlannerState) -> Targets:
        """This step's :class:`Targets` (module docstring)."""
        kind, parts = self.options.cover.targets, []
        if kind != "map":
            parts.append(self._predicted_targets(state, 1.0 if kind == "prediction" else self.trust))
        if self._map_in_gain(state):
            parts.append(self._frontier_targets(state, self.frontier_weight(state)))
        return Targets(*(np.concatenate([getattr(p, f) for p in parts], axis=axis)
                         for f, axis in (("seen", 1), ("weights", 0), ("points", 0))))

    def _predicted_targets(self, state: PlannerState, trust: float) -> Targets:
        prediction, counted = self.predict(state), self.scores(state).counted
        columns = np.flatnonzero(counted.any(axis=0) & ~self.retired(state, prediction.points))
        share = (point_spacing(prediction.points) / state.occupancy.resolution) ** 2
        weights = np.full(len(columns), trust * share)
        if prediction.agreement is not None:
            weights *= prediction.agreement[columns]
        return Targets(counted[:, columns], weights, prediction.points[columns])

    def retired(self, state: PlannerState, points: np.ndarray) -> np.ndarray:
        """(P,) bool the predicted ``points`` whose voxels ``map_gain.stale_after`` chosen views promised and did
        not confirm (all False without ``retire``)."""
        after = self.options.map_gain.stale_after if self.options.cover.retire and self.map_gain is not None else 0
        return stale_keys(self.promised, self._keys(state, points), after)

    def _keys(self, state: PlannerState, points: np.ndarray) -> np.ndarray:
        return pack_voxel_keys(voxel_keys(points, state.occupancy.resolution))

    def _frontier_targets(self, state: PlannerState, weight: float) -> Targets:
        m = self.map_scores(state)
        keys, column = np.unique(m.voxel[m.targets], return_inverse=True)
        seen = np.zeros((len(self.candidates(state)), len(keys)), dtype=bool)
        seen[m.view[m.targets], column] = True
        centres = (unpack_voxel_keys(keys) + 0.5) * state.occupancy.resolution
        return Targets(seen, np.full(len(keys), weight), centres.reshape(-1, 3))

    def plan(self, state: PlannerState) -> Tour:
        """This step's :class:`Tour` (once per step); views already taken see nothing."""
        return self.cache.get(state, "tour", "scoring", lambda: self._plan(state))

    def _plan(self, state: PlannerState) -> Tour:
        o, poses = self.options.cover, self.candidates(state)
        targets = self.targets(state)
        seen = targets.seen & self.not_revisited(state, poses)[:, None]
        flight = self.flight(state)
        plan = partial(cover_tour, seen, targets.weights, o.coverage, state.position, poses[:, :3, 3],
                       lambda points: leg_costs(flight, points, o.detour), o.tour, int(self.rng.integers(2**31)),
                       order=o.order, legs=lambda point, points: leg_lengths(flight, point, points, o.detour),
                       fraction=self.options.fraction)
        tour, kept = plan(), self._carried_index(poses)
        if kept is not None and seen[kept].any() and (len(tour.views) == 0 or tour.views[0] != kept):
            tour = min(plan(first=kept), tour, key=per_weight)  # a tie keeps the carried view
        return tour._replace(target_points=targets.points[seen.any(axis=0)])

    def _carried_index(self, poses: np.ndarray) -> int | None:
        """The candidate that is the previous tour's next view (None: none carried, or not where one may be)."""
        if self.carried is None or not self.options.cover.keep:
            return None
        at = np.flatnonzero(np.all(poses[:, :3, 3] == self.carried, axis=1))
        return int(at[0]) if len(at) else None

    # ----------------------------------------------------------------- the decision
    def view(self, state: PlannerState) -> ViewDecision:
        """The tour's first reachable view among its first ``tries``; a check view as the default takes it; the
        default's one-view decision where none of them is reachable."""
        decision = self._tour_view(state)
        self._remember(state, decision)
        return decision

    def _remember(self, state: PlannerState, decision: ViewDecision) -> None:
        """After a decision: the tour's next view to carry over (``keep``), the predicted points the chosen view
        promised (``retire``)."""
        self.carried = None
        if self.options.cover.keep and decision.index is not None and "tour" in decision.diagnostics:
            order = flown_first(decision.index, self.plan(state).views)
            self.carried = decision.candidates[order[1], :3, 3].copy() if len(order) > 1 else None
        if self.options.cover.retire and decision.index is not None and self.options.cover.targets != "map":
            counted = self.scores(state).counted[decision.index]
            self.promised = np.concatenate([self.promised, self._keys(state, self.predict(state).points[counted])])

    def _tour_view(self, state: PlannerState) -> ViewDecision:
        if self.check_view:
            return super().view(state)
        poses = self._warm(state)
        if len(poses) == 0:
            return ViewDecision.none("no candidate view lies in free space", poses)
        tour, o = self.plan(state), self.options.cover
        self.most = max(self.most, tour.weight)
        prediction = self.predict(state).points
        if len(tour.views) == 0 or tour.weight < o.done * self.most:
            decision = ViewDecision.none(f"tour complete: target weight {tour.weight:.3g} in sight of the candidates, "
                                         f"under {o.done:g} of the episode's most {self.most:.3g}", poses,
                                         tour.gains, prediction, self.cache.consume())
            return decision._replace(diagnostics=self.tour_diagnostics(state, decision, tour))
        t0, flight, paths = time.perf_counter(), self.flight(state), [None] * len(poses)
        for k in tour.views[:o.tries]:
            paths[k] = flight.plan(state.position, poses[k, :3, 3], state.plan_time)
            if paths[k] is not None:
                break
        seconds = self.cache.consume()
        timings = {"prediction": 0.0, "scoring": 0.0, **seconds,
                   "path_planning": seconds.get("path_planning", 0.0) + time.perf_counter() - t0}
        reachable = np.array([p is not None for p in paths], dtype=bool)
        if not reachable.any():
            return super().view(state)
        decision = self.choose(poses, tour.gains, paths, reachable, "", prediction=prediction, timings=timings)
        return decision._replace(diagnostics=self.tour_diagnostics(state, decision, tour))

    def _warm(self, state: PlannerState) -> np.ndarray:
        """This step's values computed inner first, so each stage's seconds count once; returns the candidates."""
        self.predict(state), self.flight(state)
        poses = self.candidates(state)
        if len(poses) and self.options.cover.targets != "map":
            self.scores(state)
        if len(poses) and self._map_in_gain(state):
            self.map_scores(state)
        return poses

    def tour_diagnostics(self, state: PlannerState, decision: ViewDecision, tour: Tour) -> dict:
        """The default's figures (predicted ones where the prediction is a target) and the tour's: its views
        (the one flown now first), the views left after it, the targets in sight and their weight, and the tour's
        positions (world frame) for reports."""
        figures = dict(trust=self.trust)
        if self.options.cover.targets != "map":
            figures = self.diagnostics(state, decision, self.scores(state), len(self.predict(state).points))
        views = flown_first(decision.index, tour.views) if decision.index is not None else []
        return figures | dict(tour_views=len(views), tour_left=max(len(views) - 1, 0), targets_left=tour.targets,
                              target_weight=tour.weight, tour_covered=tour.covered,
                              tour=np.round(decision.candidates[views, :3, 3], 4).tolist(),
                              target_points=np.round(evenly_thinned(tour.target_points, TARGET_POINTS), 3).tolist())


@register_planner("prednbv-tour", options=TourOptions, default=TourOptions.veto_rate,
                  presets={"map": TourOptions.noprediction, "veto-latency": TourOptions.veto_latency,
                           "veto-rate": TourOptions.veto_rate, "shortest": TourOptions},
                  needs="completer", summary="Pred-NBV planning a tour that covers the prediction and the map's "
                                             "frontier, replanned after every capture")
def _tour(inputs: PlannerInputs) -> TourPlanner:
    return TourPlanner(inputs.completer, inputs.options, name="prednbv-tour")


@register_planner("oracle-tour", options=TourOptions, needs="scene", predicts_with="true surface",
                  summary="the tour handed the true surface")
def _oracle_tour(inputs: PlannerInputs) -> TourPlanner:
    """The map never vetoes the truth (``veto`` off whatever the options say), as the ``oracle``'s."""
    surface = inputs.scene.surface_samples(inputs.surface_samples, seed=1)
    options = replace(inputs.options or TourOptions(), veto=False)
    return TourPlanner(FixedCompleter(surface), options, name="oracle-tour")


@register_planner("tour-noprediction", options=TourOptions, default=TourOptions.noprediction,
                  summary="the tour over the map's frontiers only, candidates about the observed cloud")
def _tour_noprediction(inputs: PlannerInputs) -> TourPlanner:
    return TourPlanner(IdentityCompleter(), inputs.options, name="tour-noprediction")


__all__ = ["CoverOptions", "Targets", "Tour", "TourOptions", "TourPlanner", "cover_tour", "leg_costs"]
