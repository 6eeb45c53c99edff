"""The robust Pred-NBV (planner ``prednbv``, the default): the paper's planner plus layers that keep it from
trusting a wrong prediction, each switched off by setting its options to None
(:class:`~prednbv.planning.prednbv.options.PredNBVOptions`):

- ``trust`` (:class:`~.layers.trust.Calibration`): the share of a chosen view's promised points its capture
  confirmed updates a trust in [0, 1]; a prediction that promises no candidate anything (a completer that found
  no structure gives back the observed cloud) is no prediction: that decision weighs it 0 and promises nothing;
- ``map_gain`` (:class:`~.layers.map_gain.MapGain`): a view's gain is trust × its predicted gain + (1 − trust) ×
  the map's gain (each over its best): the target-weighted frontier voxels in the sensor's sight (a camera) or the
  unknown voxels of the target's box in it (a LiDAR: ``MapGainOptions.measure``), leaving out stale ones;
- ``quiet`` (:class:`~.layers.quiet.QuietRun`): the episode stops only after captures in a row that add under
  the ratio rule's share of points or little new surface;
- ``consensus`` (:class:`~.layers.consensus.Consensus`): the map must agree with such a stop (its target
  frontier's share of the episode's most, or, with the volume gain (``judge='forecast'``), the new surface it
  forecasts for the best next view); where it does not, a check view (the nearest keeping ``check_tau`` of the
  best map gain) comes first, or with ``frontier_finish`` the frontier baseline finishes the episode.
"""

from __future__ import annotations

import numpy as np

from prednbv.completion.base import Completer
from prednbv.planning.base import PlannerState, ViewDecision
from prednbv.planning.baselines.frontier import FrontierPlanner
from prednbv.planning.prednbv.layers.consensus import Consensus
from prednbv.planning.prednbv.layers.map_gain import MapGain, MapScores
from prednbv.planning.prednbv.layers.quiet import QuietRun
from prednbv.planning.prednbv.layers.trust import Calibration
from prednbv.planning.prednbv.options import PaperOptions, PredNBVOptions
from prednbv.planning.prednbv.paper import PaperPredNBV, Ranking, claims_key, unclaimed
from prednbv.planning.registry import PlannerInputs, register_planner


class PredNBVPlanner(PaperPredNBV):
    """The paper's Pred-NBV plus the layers its :class:`PredNBVOptions` switch on (module docstring).

    completer : maps the observed cloud (world frame) to a predicted cloud (world frame).
    options : :class:`PredNBVOptions` (None: the defaults, the robust planner).
    name : label in results ('prednbv'; the baselines built on it use 'observed' and 'oracle').
    """

    options_type = PredNBVOptions

    def __init__(self, completer: Completer, options: PredNBVOptions | None = None, name: str = "prednbv"):
        super().__init__(completer, options, name)
        o = self.options
        self.calibration = None if o.trust is None else Calibration(o.trust)
        self.map_gain = None if o.map_gain is None else MapGain(o.map_gain)
        self.quiet = None if o.quiet is None else QuietRun(o.quiet)
        self.consensus = None if o.consensus is None else Consensus(o.consensus)
        self._forget()

    def reset(self, rng: np.random.Generator) -> None:
        super().reset(rng)
        for layer in (self.calibration, self.map_gain, self.quiet, self.consensus):
            if layer is not None:
                layer.reset()
        self._forget()

    def _forget(self) -> None:
        self.check_view = False  # the next view checks the map's disagreement with a stop
        self.finishing = False  # the frontier baseline finishes the episode

    @property
    def trust(self) -> float:
        """How far the prediction is trusted now (1 without calibration)."""
        return 1.0 if self.calibration is None else self.calibration.trust

    def predicts(self, state: PlannerState) -> bool:
        """Whether this step's prediction promises any candidate a positive gain. A completer that found no
        structure gives back the observed cloud (the symmetry completer with confidence 0), which promises
        nothing: "no prediction", the map-only case, not a perfect prediction."""
        return bool(self.scores(state).gains.max(initial=0.0) > 0)

    def weight(self, state: PlannerState) -> float:
        """The prediction's weight in this decision: the trust, or 0 where there is no prediction."""
        return self.trust if self.predicts(state) else 0.0

    def map_scores(self, state: PlannerState) -> MapScores:
        """The map's :class:`~.layers.map_gain.MapScores` of this step's candidates (once per step)."""
        return self.cache.get(state, claims_key("map", state), "scoring",
                              lambda: self.map_gain.score(state, self.candidates(state)))

    # ----------------------------------------------------------------- the decision
    def select(self, state: PlannerState) -> ViewDecision:
        if self.finishing:
            return self._finish(state)
        if self.calibration is not None:
            self.calibration.update(state.observed, self.unobserved_radius(state), state.agent)
        decision = self.view(state)
        checked, self.check_view = self.check_view, False
        scored = self.map_gain is not None and self.cache.has(state, claims_key("map", state))
        if decision.index is not None:
            if self.calibration is not None and self.predicts(state):  # no prediction: nothing to confirm
                counted, prediction = self.scores(state).counted[decision.index], self.predict(state)
                confidence = None if prediction.agreement is None else prediction.agreement[counted]
                self.calibration.promise(prediction.points[counted], len(state.observed), confidence,
                                         state.agent)
            if scored:
                self.map_gain.looked(self.map_scores(state), decision.index)
                if self.consensus is not None:
                    self.consensus.promised(float(self.map_scores(state).gains[decision.index]))
        if self.consensus is not None and self._peak_counts(state):
            self.consensus.saw(float(self.map_scores(state).target.max(initial=0.0)))
        return decision._replace(diagnostics=decision.diagnostics | ({"best_view": True} if checked else {}))

    def view(self, state: PlannerState) -> ViewDecision:
        """The view chosen before the layers hear of it: the paper's decision on :meth:`rank`'s gains."""
        return super().select(state)

    def rank(self, state: PlannerState) -> Ranking:
        """:meth:`hybrid_rank` (by :meth:`per_metre` in a team's ``selection='rate'``); in a team's joint greedy
        (``state.effort``) its gains, each part over its best with nothing claimed, by :meth:`net_rank` (a check
        view ranks as ever)."""
        if state.effort is not None and not self.check_view:
            return self.net_rank(state, self.hybrid_rank(state, unclaimed(state)).gains)
        return self.per_metre(state, self.hybrid_rank(state))

    def share_left(self, state: PlannerState) -> float:
        """The best hybrid gain left among the open views, each part over its best with nothing claimed (1 while a
        check view or the frontier finish is due: they always fly)."""
        if self.check_view or self.finishing:
            return 1.0
        open_ = self.not_revisited(state, self.candidates(state))
        return float(self.hybrid_rank(state, unclaimed(state)).gains[open_].max(initial=0.0))

    def hybrid_rank(self, state: PlannerState, reference: PlannerState | None = None) -> Ranking:
        """w × predicted + (1 − w) × the map's gain, each over its best in ``reference``'s (None: ``state``'s)
        (w: :meth:`weight`); a check view ranks by the map's ``check`` count (where any view sees one: its gain,
        or with ``measure='frontier'`` its target frontier) and keeps ``check_tau`` of the best."""
        predicted = self.scores(state).gains
        fraction = self.options.consensus.check_tau if self.check_view else self.options.fraction
        top = float(self.scores(reference or state).gains.max(initial=0.0))
        if self.map_gain is None:  # the threshold's ratio alone: the gains as they are, or as shares
            return Ranking(predicted if reference is None else _unit(predicted, top), fraction)
        if not self._map_in_gain(state):  # the map's weight is 0: the same ranking without scoring its frontiers
            return Ranking(_unit(predicted, top), fraction)
        map_ = self.map_scores(state)
        weight = self.weight(state)
        gains = weight * _unit(predicted, top) + (1 - weight) * _unit(
            map_.gains, float(self.map_scores(reference or state).gains.max(initial=0.0)))
        if self.check_view and map_.check.max(initial=0.0) > 0:
            gains = map_.check
        return Ranking(gains, fraction)

    def _map_in_gain(self, state: PlannerState) -> bool:
        """Whether this step's gain weighs the map at all (the prediction's weight under 1)."""
        return self.map_gain is not None and self.weight(state) != 1.0

    def _peak_counts(self, state: PlannerState) -> bool:
        """Whether this decision's best target frontier counts toward the consensus stop's episode peak (the
        shares' "most"): where the map is in the gain."""
        return self._map_in_gain(state)

    def diagnostics(self, state: PlannerState, decision: ViewDecision, scores, predicted: int) -> dict:
        """The paper's figures with the trust the decision placed in the prediction (:meth:`weight`; without a
        prediction no predicted gain or share: the view promised nothing, and the calibration leaves it out) and,
        where the map is in the gain, the chosen view's map gain, the candidates' best map gain and their best
        count of frontier voxels next to the target; ``best_view`` marks a check view."""
        figures = super().diagnostics(state, decision, scores, predicted) | dict(trust=self.weight(state))
        if not self.predicts(state):
            figures = {k: v for k, v in figures.items() if k not in ("predicted_gain", "predicted_share")}
        if decision.index is None or not self._map_in_gain(state):
            return figures
        map_ = self.map_scores(state)
        return figures | dict(frontier_gain=float(map_.gains[decision.index]),
                              frontier_best=float(map_.gains.max(initial=0.0)),
                              frontier_target_best=float(map_.target.max(initial=0.0)))

    def _finish(self, state: PlannerState) -> ViewDecision:
        """The frontier baseline's decision (``frontier_finish``)."""
        decision = FrontierPlanner().select(state)
        return decision._replace(diagnostics=dict(trust=self.trust, frontier_gain=decision.gain, best_view=True,
                                                  map_view=True))

    # ----------------------------------------------------------------- the stop
    def stop_reason(self, state: PlannerState, before: int, ratio: float) -> str:
        """The paper's ratio rule; with ``quiet``, only once it (or little new surface) held on several captures
        in a row; with ``consensus``, besides only once the map agrees, or the check view it asked for was quiet
        too, or at once where the map sees next to nothing left. The frontier finish stops on the ratio rule."""
        reason = super().stop_reason(state, before, ratio)
        if self.quiet is None or self.finishing:
            return reason
        quiet = self.quiet.verdict(state.observed, before, reason, self.unobserved_radius(state),
                                   state.captures_judged)
        if self.consensus is None:
            return f"{quiet.reason}, on {quiet.run} captures in a row" if quiet.reason and quiet.enough else ""
        self.consensus.realised(quiet.surface)
        measure = None if self.map_gain is None else self.options.map_gain.measure_for(state.sensor)
        if self.options.consensus.judge_for(measure) == "forecast":
            verdict = self.consensus.forecast(quiet, lambda: float(self.map_scores(state).gains.max(initial=0.0)))
        else:
            verdict = self.consensus.verdict(quiet, lambda: float(self.map_scores(state).target.max(initial=0.0)))
        if verdict.disagrees:
            self.finishing, self.check_view = self.options.frontier_finish, not self.options.frontier_finish
        return verdict.reason


def _unit(values: np.ndarray, top: float) -> np.ndarray:
    """``values`` / ``top`` (zeros where ``top`` is not positive)."""
    return values / top if top > 0 else np.zeros_like(values, dtype=np.float64)


@register_planner("prednbv", options=PredNBVOptions, presets={"paper": PredNBVOptions.paper,
                                                              "release": PredNBVOptions.release},
                  needs="completer", summary="the default: the paper's Pred-NBV plus layers robust to a wrong "
                                             "prediction")
def _robust(inputs: PlannerInputs) -> PredNBVPlanner:
    return PredNBVPlanner(inputs.completer, inputs.options, name="prednbv")


@register_planner("prednbv-paper", options=PaperOptions, presets={"release": PaperOptions.release}, needs="completer",
                  summary="the paper's Pred-NBV exactly (--release: the authors' code)")
def _paper(inputs: PlannerInputs) -> PaperPredNBV:
    return PaperPredNBV(inputs.completer, inputs.options, name="prednbv-paper")
