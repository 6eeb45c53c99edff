"""The paper's Pred-NBV (§III-B), alone: predict the object from the observed cloud, score ring views around the
prediction by the predicted points each would see that are not yet observed, and fly the shortest path among the
views that keep at least τ of the best gain; stop when a capture adds under 5 % of the points.

Every difference of the authors' release is an option (:meth:`~prednbv.planning.prednbv.options.PaperOptions.release`).
The robust default (:class:`~prednbv.planning.prednbv.robust.PredNBVPlanner`) is this planner plus layers.
"""

from __future__ import annotations

import time
from dataclasses import replace
from typing import NamedTuple

import numpy as np

from prednbv.completion.base import Completer, Predictions, RotationEnsemble
from prednbv.errors import ConfigError
from prednbv.planning.base import Planner, PlannerState, ViewDecision
from prednbv.planning.prednbv.cache import StepCache
from prednbv.planning.prednbv.options import PaperOptions
from prednbv.planning.views.candidates import ring_candidates, validate_prediction
from prednbv.planning.views.scorer import Scores, ViewScorer
from prednbv.planning.views.selection import Winners, plan_winners
from prednbv.planning.views.veto import veto_free


class Prediction(NamedTuple):
    """The completer's answer for one step."""

    points: np.ndarray
    """(P, 3) predicted cloud, world frame."""
    agreement: np.ndarray | None
    """(P,) confidence of each point: its agreement across test-time rotations, or the completer's own per-point
    confidence where the map judges the prediction (None: one sure prediction, every point counts once)."""


def judged_prediction(many: Predictions, occupancy, ensemble: bool) -> Prediction:
    """The points of ``many.cloud`` the map does not veto (:func:`~prednbv.planning.views.veto.veto_free`) and
    their confidence; None where it is 1 everywhere and not from an ensemble (one sure prediction, as without the
    veto). PlanningError, as for any degenerate prediction, where the map vetoes every point."""
    kept = veto_free(many.cloud, occupancy, many.agreement)
    sure = not ensemble and bool(np.all(kept.confidence == 1.0))
    return Prediction(validate_prediction(kept.points), None if sure else kept.confidence)


class Ranking(NamedTuple):
    """What a decision ranks the candidates by."""

    gains: np.ndarray
    """(K,) the gain of each candidate."""
    fraction: float
    """Views keeping this share of the best gain are eligible; the nearest of them wins."""


def claimed_observed(scorer: ViewScorer, prediction: np.ndarray, observed: np.ndarray,
                     claimed: np.ndarray) -> np.ndarray:
    """(M + S, 3) the ``observed`` points and the S ``prediction`` points the (C, 4, 4) ``claimed`` views see
    (counted by ``scorer``: unobserved, visible, in view): what the team will have observed once they are taken."""
    if len(claimed) == 0:
        return observed
    seen = scorer.score(prediction, observed, claimed).counted.any(axis=0)
    return np.concatenate([observed, prediction[seen]])


def unclaimed(state: PlannerState) -> PlannerState:
    """``state`` with nothing claimed."""
    return replace(state, claimed=np.zeros((0, 4, 4)))


def claims_key(name: str, state: PlannerState) -> str:
    """The step-cache name of a value that depends on the teammates' claimed views (``name`` without claims)."""
    return f"{name}/claimed {hash(state.claimed.tobytes())}" if len(state.claimed) else name


class PaperPredNBV(Planner):
    """The paper's Pred-NBV with any :class:`~prednbv.completion.base.Completer`.

    completer : maps the observed cloud (world frame) to a predicted cloud (world frame).
    options : :class:`~prednbv.planning.prednbv.options.PaperOptions` (None: the paper's settings).
    name : label in results.
    """

    options_type = PaperOptions

    def __init__(self, completer: Completer, options: PaperOptions | None = None, name: str = "prednbv-paper"):
        if not isinstance(completer, Completer):
            raise ConfigError(f"completer must be a prednbv.completion.base.Completer, got {type(completer).__name__}")
        if options is not None and type(options) is not self.options_type:
            raise ConfigError(f"options must be {self.options_type.__name__}, got {type(options).__name__}")
        self.completer, self.options, self.name = completer, options or self.options_type(), name
        self.cache = StepCache()

    def reset(self, rng: np.random.Generator) -> None:
        super().reset(rng)
        self.cache = StepCache()

    # ----------------------------------------------------------------- the step's values
    def predict(self, state: PlannerState) -> Prediction:
        """The completer's :class:`Prediction` for ``state`` (once per step); PlanningError if degenerate."""
        return self.cache.get(state, "prediction", "prediction", lambda: self._complete(state))

    def _complete(self, state: PlannerState) -> Prediction:
        if self.options.rotations > 1:
            many = RotationEnsemble(self.completer, self.options.rotations).complete_many(state.observed.points)
        elif self.options.veto:
            many = self.completer.complete_many(state.observed.points, free_space=state.occupancy)
        else:
            return Prediction(validate_prediction(self.completer.complete(state.observed.points)), None)
        if not self.options.veto:
            return Prediction(validate_prediction(many.cloud), many.agreement)
        return judged_prediction(many, state.occupancy, self.options.rotations > 1)

    def candidates(self, state: PlannerState) -> np.ndarray:
        """(K, 4, 4) the paper's three rings of views about the prediction (``ring_heights='band'``: fitted to
        the sensor's band and the inspection box)."""
        box = state.inspection_box
        return self.cache.get(state, "poses", "scoring", lambda: ring_candidates(
            self.predict(state).points, self.options.ring_heights, bounds=state.bounds,
            reach=state.sensor.vertical_reach, extent=None if box is None else np.asarray(box)[:, 2]).poses)

    def scorer(self, state: PlannerState) -> ViewScorer:
        o = self.options
        return ViewScorer(state.sensor, o.gain, self.unobserved_radius(state), o.hpr_radius, o.hpr_exponent,
                          o.hpr_points, hpr_set=o.hpr_set, visibility=o.visibility)

    def unobserved_radius(self, state: PlannerState) -> float:
        return self.options.unobserved_radius or 2 * state.observed.voxel_size

    def scores(self, state: PlannerState) -> Scores:
        """The predicted gain of every candidate (points weighed by their agreement where there is one); the
        predicted points the teammates' claimed views will see count as observed."""
        def score():
            prediction, scorer = self.predict(state), self.scorer(state)
            observed = claimed_observed(scorer, prediction.points, state.observed.points, state.claimed)
            scores = scorer.score(prediction.points, observed, self.candidates(state))
            if prediction.agreement is None or self.options.gain != "points":
                return scores
            return scores._replace(gains=scores.counted.astype(np.float64) @ prediction.agreement)
        return self.cache.get(state, claims_key("scores", state), "scoring", score)

    # ----------------------------------------------------------------- the decision
    def select(self, state: PlannerState) -> ViewDecision:
        prediction, poses, scores = self.predict(state).points, self.candidates(state), self.scores(state)
        ranking = self.rank(state)
        t0 = time.perf_counter()
        open_ = self.not_revisited(state, poses)
        costs = np.linalg.norm(poses[:, :3, 3] - state.position, axis=1) if self.options.cost == "straight" else None
        obstacles = np.concatenate([state.observed.points, prediction]) if self.options.prediction_obstacles \
            else state.observed.points
        rule = self.options.threshold if state.effort is None else "paper"  # the net's best, whatever its sign
        winners = plan_winners(state.path_planner(obstacles), state.position, poses[:, :3, 3], ranking.gains, open_,
                               rule, ranking.fraction, state.plan_time, costs)
        timings = {"prediction": 0.0, "scoring": 0.0, **self.cache.consume(),
                   "path_planning": time.perf_counter() - t0}
        decision = self.decide(poses, ranking.gains, winners, open_, costs, prediction, timings)
        return decision._replace(diagnostics=self.diagnostics(state, decision, scores, len(prediction)))

    def rank(self, state: PlannerState) -> Ranking:
        """The paper ranks views by their predicted gain, keeping τ of the best (by :meth:`per_metre` in a team's
        ``selection='rate'``); in a team's joint greedy (``state.effort``) by :meth:`net_rank`."""
        if state.effort is not None:
            gains = self.scores(state).gains
            return self.net_rank(state, gains / max(float(self.scores(unclaimed(state)).gains.max(initial=0.0)),
                                                    1e-12))
        return self.per_metre(state, Ranking(self.scores(state).gains, self.options.fraction))

    def share_left(self, state: PlannerState) -> float:
        """The best predicted gain left among the open views over the best with nothing claimed."""
        open_ = self.not_revisited(state, self.candidates(state))
        top = float(self.scores(unclaimed(state)).gains.max(initial=0.0))
        return float(self.scores(state).gains[open_].max(initial=0.0)) / top if top > 0 else 0.0

    def per_metre(self, state: PlannerState, ranking: Ranking) -> Ranking:
        """In a team's ``selection='rate'`` (``state.rate``) with teammates' views claimed, ``ranking``'s gains
        over the straight distance to each view plus the revisit radius (MAP-NBV's gain and control effort,
        keeping τ of the best rate); else ``ranking``."""
        if not (state.rate and len(state.claimed)):
            return ranking
        metres = np.linalg.norm(self.candidates(state)[:, :3, 3] - state.position, axis=1) + self.revisit_radius(state)
        return ranking._replace(gains=ranking.gains / metres)

    def net_rank(self, state: PlannerState, shares: np.ndarray) -> Ranking:
        """MAP-NBV's gain and effort: each view's gain ``shares`` (K,) (of the best view's gain with nothing
        claimed) less ``state.effort`` × its straight distance over the farthest candidate's; the best wins."""
        distance = np.linalg.norm(self.candidates(state)[:, :3, 3] - state.position, axis=1)
        far = float(distance.max(initial=0.0))
        return Ranking(shares - state.effort * distance / far if far > 0 else shares, 1.0)

    def bid(self, state: PlannerState) -> float:
        """The best :meth:`rank` among the views not visited yet (-inf where there is none)."""
        open_ = self.not_revisited(state, self.candidates(state))
        return float(self.rank(state).gains[open_].max(initial=-np.inf))

    def not_revisited(self, state: PlannerState, poses: np.ndarray) -> np.ndarray:
        """(K,) bool the candidates farther than the revisit radius (default: the safety radius) from every
        visited position."""
        if len(state.visited) == 0:
            return np.ones(len(poses), dtype=bool)
        d = np.linalg.norm(poses[:, None, :3, 3] - state.visited[None], axis=2).min(axis=1)
        return d > self.revisit_radius(state)

    def revisit_radius(self, state: PlannerState) -> float:
        """Metres within which a visited position closes a candidate (default: the safety radius)."""
        return self.options.revisit_radius or state.safety_radius

    def decide(self, poses, gains, winners: Winners, open_, costs, prediction, timings) -> ViewDecision:
        """The cheapest reachable view among the winners (path length, or the straight-line ``costs``)."""
        if winners.best is not None and not winners.keep.any():
            reason = f"no candidate passes the release threshold (max gain {winners.best:g})"
        else:
            why = "unreachable" if open_.all() else "unreachable or too near a visited pose"
            reason = f"all {len(poses)} candidates {why}"
        return self.choose(poses, gains, winners.paths, winners.keep, reason, costs=costs, prediction=prediction,
                           timings=timings)

    def diagnostics(self, state: PlannerState, decision: ViewDecision, scores: Scores, predicted: int) -> dict:
        """Per-step figures: the trust in the prediction (1: the paper trusts it fully), the chosen view's
        predicted gain and that gain as a share of the prediction (it compares with the coverage the capture then
        adds)."""
        if decision.index is None:
            return dict(trust=1.0)
        gain = float(scores.gains[decision.index])
        return dict(trust=1.0, predicted_gain=gain, predicted_share=gain / max(predicted, 1))
