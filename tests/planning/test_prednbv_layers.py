"""Each layer of the robust Pred-NBV alone, on hand-computable inputs, through its public methods. A template for a
new layer: build it from its options, feed it what the planner would, check its named result."""

import numpy as np
import pytest

from prednbv.errors import ConfigError
from prednbv.observation import ObservedCloud
from prednbv.planning.prednbv import ConsensusOptions, MapGainOptions, PredNBVOptions, QuietOptions, TrustOptions
from prednbv.planning.prednbv.layers.consensus import Consensus, MapLeft
from prednbv.planning.prednbv.layers.quiet import QuietRun, QuietVerdict
from prednbv.planning.prednbv.layers.trust import Calibration


def observed(points, voxel=0.1):
    cloud = ObservedCloud(voxel)
    cloud.add(np.asarray(points, dtype=np.float64))
    return cloud


HUNDRED = observed(np.arange(300.0).reshape(100, 3))  # 100 points seen after each capture


# ----------------------------------------------------------------- calibration
def test_trust_averages_in_the_share_of_promised_points_a_capture_confirmed():
    calibration = Calibration(TrustOptions())
    promised = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0.0]])
    seen = observed([[0, 0, 0.05], [1, 0, 0.05]])  # 2 of 4 now within 0.2 m
    calibration.promise(promised, 0)
    assert calibration.update(seen, radius=0.2) == pytest.approx(0.5 * 1.0 + 0.5 * 0.5)
    calibration.promise(promised, len(seen))  # a capture that added nothing confirms nothing
    assert calibration.update(seen, radius=0.2) == pytest.approx(0.5 * 0.75)
    assert calibration.update(seen, radius=0.2) == pytest.approx(0.375)  # no promise pending: unchanged
    calibration.reset()
    assert calibration.trust == 1.0


def test_trust_memory_weighs_the_previous_trust():
    calibration = Calibration(TrustOptions(memory=0.0))
    calibration.promise(np.array([[9.0, 9, 9]]), 0)
    assert calibration.update(observed([[0, 0, 0.0]]), radius=0.2) == 0.0


# ----------------------------------------------------------------- the patient stop
def test_the_quiet_run_needs_two_quiet_captures_in_a_row():
    run = QuietRun(QuietOptions(surface=0.0))
    ratio = "converged: points seen before/after"
    verdicts = [run.verdict(HUNDRED, before, ratio if before >= 95 else "", 0.2) for before in (99, 70, 96, 97)]
    assert [v.run for v in verdicts] == [1, 0, 1, 2] and [v.enough for v in verdicts] == [False, False, False, True]
    three = QuietRun(QuietOptions(surface=0.0, captures=3))
    assert [three.verdict(HUNDRED, 99, ratio, 0.2).enough for _ in range(3)] == [False, False, True]


def test_a_capture_that_adds_little_new_surface_is_quiet_too():
    line = np.column_stack([np.arange(100) * 0.1 + 0.05, np.full(100, 0.05), np.full(100, 0.05)])
    # 60 points on a line, then 40 more: 30 fill in beside them (0.1 m apart), 10 lie 14 m beyond it (new surface)
    cloud = observed(line[:60])
    cloud.add(line[:30] + [0, 0.1, 0])
    cloud.add(line[:10] + [20, 0, 0])
    assert len(cloud) == 100
    assert QuietRun(QuietOptions(surface=0.05)).verdict(cloud, 60, "", 0.2).reason == ""  # 10 >= 0.05 x 100
    quiet = QuietRun(QuietOptions(surface=0.2)).verdict(cloud, 60, "", 0.2)  # 10 < 0.2 x 100
    assert quiet.reason == "converged: new surface 10 < 0.2 x 100 points seen" and quiet.run == 1
    assert (quiet.surface, quiet.threshold) == (10, pytest.approx(20.0))  # what the consensus forecast compares


# ----------------------------------------------------------------- the consensus stop
def quiet(run, captures=2):
    return QuietVerdict("converged: quiet", run, run >= captures)


LOUD = QuietVerdict("", 0, False)


@pytest.mark.parametrize("best, outcome", [(150.0, "the map sees little left"), (250.0, "")])
def test_one_quiet_capture_stops_once_the_map_sees_little_left(best, outcome):
    consensus = Consensus(ConsensusOptions())  # exhausted 0.2
    assert consensus.verdict(quiet(1), lambda: best).reason == ""  # the map never scored: the patient rule alone
    consensus.saw(1000.0)
    consensus.saw(400.0)
    assert consensus.left(best) == MapLeft(best / 1000, best)
    assert outcome in consensus.verdict(quiet(1), lambda: best).reason


@pytest.mark.parametrize("best, stops", [(99.0, True), (100.0, False)])
def test_the_episode_stops_before_the_next_flight_once_the_map_sees_next_to_nothing_left(best, stops):
    consensus = Consensus(ConsensusOptions())  # empty 0.1
    consensus.saw(1000.0)
    reason = consensus.verdict(LOUD, lambda: best).reason  # a loud capture
    assert reason == ("converged: the map sees next to nothing left: 99 target frontier voxels in the best view's "
                      "sight, 0.10 of the episode's most" if stops else "")
    off = Consensus(ConsensusOptions(empty=0.0))
    off.saw(1000.0)
    assert off.verdict(LOUD, lambda: best).reason == ""


@pytest.mark.parametrize("best, voxels, disagrees", [(250.0, 30, True), (250.0, 251, False), (250.0, 0, True),
                                                     (190.0, 0, False)])
def test_the_map_disagrees_while_the_best_next_view_sees_enough(best, voxels, disagrees):
    consensus = Consensus(ConsensusOptions(exhausted=0.0, min_voxels=voxels))  # remaining 0.2
    consensus.saw(1000.0)
    assert consensus.verdict(quiet(1), lambda: best) == ("", False)  # one quiet capture: go on
    second = consensus.verdict(quiet(2), lambda: best)  # two in a row: the patient stop would end here
    assert second.disagrees == disagrees and (second.reason == "") == disagrees
    if disagrees:  # the check view's capture is quiet too: stop; a loud one starts the run again
        assert "3 captures in a row" in consensus.verdict(quiet(3), lambda: best).reason
        assert consensus.verdict(LOUD, lambda: best).reason == ""
        assert consensus.verdict(quiet(2), lambda: best).disagrees  # a new quiet run may ask again


def test_with_nothing_remaining_required_the_map_always_disagrees():
    consensus = Consensus(ConsensusOptions(remaining=0.0, exhausted=0.0))
    assert consensus.verdict(quiet(2), lambda: 0.0).disagrees  # even before the map was ever scored


def test_the_forecast_is_the_new_surface_per_map_gain_the_captures_realised():
    consensus = Consensus(ConsensusOptions(judge="forecast"))  # memory 0.5
    consensus.realised(50)  # no view promised anything yet: nothing learnt
    assert consensus.per_gain is None
    consensus.promised(200.0)
    consensus.realised(50)  # 50 new surface points for 200 of map gain
    assert consensus.per_gain == pytest.approx(0.25)
    consensus.promised(100.0)
    consensus.realised(75)  # averages (50 + 75) / 2 over (200 + 100) / 2: 125 / 300
    assert consensus.per_gain == pytest.approx(125 / 300)
    consensus.promised(0.0)
    consensus.realised(40)  # a view of map gain 0 teaches nothing
    assert consensus.per_gain == pytest.approx(125 / 300)


def surface_quiet(run, surface=3):
    return QuietVerdict("converged: quiet", run, run >= 2, surface, 10.0)  # under 10 new surface points is quiet


def learnt(surface=50, gain=100.0):
    consensus = Consensus(ConsensusOptions(judge="forecast"))
    consensus.promised(gain)
    consensus.realised(surface)  # 0.5 new surface per map gain: the best next view forecasts 0.5 x its map gain
    return consensus


@pytest.mark.parametrize("best, stops", [(19.0, True), (20.0, False)])
def test_a_quiet_run_stops_where_the_map_forecasts_a_quiet_next_capture(best, stops):
    consensus = learnt()
    assert consensus.forecast(surface_quiet(1), lambda: 0.0).reason == ""  # one quiet capture never stops
    second = consensus.forecast(surface_quiet(2), lambda: best)  # two in a row; forecast 9.5 or 10
    assert second == (("converged: quiet, on 2 captures in a row, and the map forecasts 10 new surface points for "
                       "the best next view (< 10)", False) if stops else ("", True))  # 9.5 shown rounded
    fresh = Consensus(ConsensusOptions(judge="forecast"))  # nothing learnt: the quiet run alone
    assert fresh.forecast(surface_quiet(2), lambda: best).reason == "converged: quiet, on 2 captures in a row"


@pytest.mark.parametrize("check_surface, stops", [(9, True), (10, False)])
def test_a_check_view_stops_the_episode_only_if_it_adds_less_than_the_quiet_threshold(check_surface, stops):
    consensus = learnt()
    assert consensus.forecast(surface_quiet(2), lambda: 40.0) == ("", True)  # forecast 20 >= 10: check the map
    check = consensus.forecast(surface_quiet(3, check_surface), lambda: 40.0).reason  # quiet by the ratio rule
    assert check == ("converged: quiet, and the check view added 9 new surface points (< 10)" if stops else "")
    if not stops:  # the map was right: the next quiet capture may ask for another check
        assert consensus.forecast(surface_quiet(4), lambda: 40.0).disagrees
    assert consensus.forecast(LOUD, lambda: 40.0).reason == ""  # a loud capture never stops


def test_with_learnt_a_rate_from_one_capture_does_not_stop_a_quiet_run_of_two():
    for patient in (False, True):  # one view of map gain 1 that added nothing: 0 new surface per map gain
        consensus = Consensus(ConsensusOptions(judge="forecast", learnt=patient))
        consensus.promised(1.0)
        consensus.realised(0)
        second = consensus.forecast(surface_quiet(2), lambda: 650.0)  # forecast 0 x 650 = 0 < 10
        assert second == (("", True) if patient else ("converged: quiet, on 2 captures in a row, and the map "
                                                        "forecasts 0 new surface points for the best next view "
                                                        "(< 10)", False))
    consensus.promised(650.0)
    consensus.realised(3)  # the check view: quiet too (3 < 10): the map was wrong, stop
    assert consensus.forecast(surface_quiet(3), lambda: 650.0).reason.endswith("added 3 new surface points (< 10)")
    consensus.promised(100.0)
    consensus.realised(2)  # 3 captures learnt now: a quiet forecast of a run of 2 stops
    assert "forecasts" in consensus.forecast(surface_quiet(2), lambda: 100.0).reason


# ----------------------------------------------------------------- options
@pytest.mark.parametrize("make", [
    lambda: QuietOptions(captures=0), lambda: QuietOptions(captures=2.5), lambda: QuietOptions(surface=-0.01),
    lambda: ConsensusOptions(remaining=-0.1), lambda: ConsensusOptions(min_voxels=-1),
    lambda: ConsensusOptions(check_tau=0.0), lambda: ConsensusOptions(check_tau=1.5),
    lambda: ConsensusOptions(empty=float("nan")), lambda: ConsensusOptions(judge="peak"),
    lambda: ConsensusOptions(memory=1.0), lambda: MapGainOptions(visibility="zbuffer"),
    lambda: MapGainOptions(floor="sea"), lambda: MapGainOptions(stale_after=1.5), lambda: TrustOptions(memory=1.0),
    lambda: PredNBVOptions(quiet=None), lambda: PredNBVOptions(map_gain=None),
    lambda: PredNBVOptions(consensus=None, frontier_finish=True), lambda: PredNBVOptions(trust=0.5),
    lambda: PredNBVOptions(tau=0.0), lambda: PredNBVOptions(gain="voxels"),
    lambda: PredNBVOptions(rotations=2, gain="pixels"),
])
def test_bad_options_are_config_errors(make):
    with pytest.raises(ConfigError):
        make()
