"""The robust Pred-NBV's mechanisms on hand-computable states: trust, hybrid gain, the map-aware stop, min move."""

from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from prednbv.completion.base import IdentityCompleter
from prednbv.errors import ConfigError
from prednbv.observation import ObservedCloud
from prednbv.planning import default_options, make_planner
from prednbv.planning.prednbv import PredNBVOptions, PredNBVPlanner, _frontier_key


def observed(points, voxel=0.1):
    cloud = ObservedCloud(voxel)
    cloud.add(np.asarray(points, dtype=np.float64))
    return cloud


def fake_map(planner, gains):
    """The map's frontier gains of any candidates are ``gains``, all of them next to the target."""
    def frontier_gains(state, poses, target_only=False):
        planner._target = (_frontier_key(state, poses, False), gains)
        return gains
    planner.frontier_gains = frontier_gains


def map_stop(options=None, next_counts=None):
    """A planner whose next candidates (3 of them) see ``next_counts`` target frontier voxels, and a state after
    a capture that leaves 100 points seen."""
    planner = PredNBVPlanner(IdentityCompleter(), options)
    planner.reset(np.random.default_rng(0))
    planner.candidates = lambda state: np.tile(np.eye(4), (3, 1, 1))
    if next_counts is not None:
        fake_map(planner, np.asarray(next_counts, dtype=np.float64))
    return planner, SimpleNamespace(observed=observed(np.arange(300.0).reshape(100, 3)), step=3)


def test_the_paper_preset_turns_every_mechanism_off():
    paper = PredNBVOptions.paper()
    assert paper.paper_algorithm and not PredNBVOptions().paper_algorithm
    assert (paper.calibrate, paper.frontier_gain, paper.stop, paper.min_move) == (False, False, "paper", 0.0)
    assert paper.fraction == 0.95 and PredNBVOptions().fraction == 0.6
    assert PredNBVOptions.release().paper_algorithm and PredNBVOptions.release().gain == "pixels"
    assert paper.hpr_points is None and PredNBVOptions().hpr_points == 3000
    assert default_options("prednbv-paper") == paper and default_options("prednbv") == PredNBVOptions()
    planner = make_planner("prednbv-paper", completer=IdentityCompleter())
    assert planner.name == "prednbv-paper" and planner.options == paper


def test_trust_averages_in_the_share_of_promised_points_a_capture_confirmed():
    planner = PredNBVPlanner(IdentityCompleter())
    planner.reset(np.random.default_rng(0))
    promised = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0.0]])
    planner._promise = (promised, 0)
    state = SimpleNamespace(observed=observed([[0, 0, 0.05], [1, 0, 0.05]]))  # 2 of 4 now within 2 voxels
    planner._update_trust(state)
    assert planner.trust == pytest.approx(0.5 * 1.0 + 0.5 * 0.5)
    planner._promise = (promised, len(state.observed))  # a capture that added nothing confirms nothing
    planner._update_trust(state)
    assert planner.trust == pytest.approx(0.5 * 0.75)


def test_without_calibration_trust_stays_one():
    planner = PredNBVPlanner(IdentityCompleter(), PredNBVOptions(calibrate=False))
    planner._promise = (np.zeros((3, 3)) + 9.0, 0)
    planner._update_trust(SimpleNamespace(observed=observed([[0, 0, 0.0]])))
    assert planner.trust == 1.0


def test_hybrid_gain_weights_the_map_by_distrust(monkeypatch):
    planner = PredNBVPlanner(IdentityCompleter())
    monkeypatch.setattr(planner, "frontier_gains", lambda state, poses: np.array([0.0, 10.0, 20.0]))
    planner.trust = 0.25
    gains, frontier = planner.hybrid_gains(None, np.zeros((3, 4, 4)), np.array([4.0, 2.0, 0.0]))
    np.testing.assert_allclose(gains, 0.25 * np.array([1, 0.5, 0]) + 0.75 * np.array([0, 0.5, 1]))
    np.testing.assert_array_equal(frontier, [0, 10, 20])
    paper = PredNBVPlanner(IdentityCompleter(), PredNBVOptions.paper())
    gains, frontier = paper.hybrid_gains(None, np.zeros((3, 4, 4)), np.array([4.0, 2.0, 0.0]))
    assert frontier is None and gains.tolist() == [4.0, 2.0, 0.0]


@pytest.mark.parametrize("best, stops", [(0.0, True), (24.0, True), (26.0, False)])
def test_the_map_stop_goes_on_while_a_view_sees_target_frontiers(monkeypatch, best, stops):
    planner = PredNBVPlanner(IdentityCompleter(), PredNBVOptions(stop="map", stop_frontiers=0.1))
    monkeypatch.setattr(planner, "candidates", lambda state: np.zeros((2, 4, 4)))
    monkeypatch.setattr(planner, "frontier_gains", lambda state, poses, target_only: np.array([0.0, best]))
    # 10 points of voxel 0.1 m: 0.1 m² seen; enough = 0.1 × 0.1 m² = 0.01 m² = 25 frontier voxels of 0.02 m
    state = SimpleNamespace(observed=observed(np.arange(30.0).reshape(10, 3)),
                            occupancy=SimpleNamespace(resolution=0.02))
    assert bool(planner.stop_reason(state, 10, 0.95)) == stops  # the ratio rule fires (10/10)
    assert planner.stop_reason(state, 1, 0.95) == ""  # it does not: go on whatever the map says
    paper = PredNBVPlanner(IdentityCompleter(), PredNBVOptions.paper())
    assert paper.stop_reason(state, 10, 0.95).startswith("converged")


def test_the_patient_stop_waits_for_a_second_quiet_capture():
    planner = PredNBVPlanner(IdentityCompleter(), PredNBVOptions(stop="patient"))
    planner.reset(np.random.default_rng(0))
    state = SimpleNamespace(observed=observed(np.arange(300.0).reshape(100, 3)))  # 100 points after each capture
    assert planner.stop_reason(state, 60, 0.95) == ""  # added 40 %: go on
    assert planner.stop_reason(state, 99, 0.95) == ""  # added 1 % (< 5 %): one quiet capture, go on
    assert planner.stop_reason(state, 70, 0.95) == ""  # a loud one resets the count
    assert planner.stop_reason(state, 96, 0.95) == ""
    assert "2 captures in a row" in planner.stop_reason(state, 97, 0.95)  # two quiet ones in a row: stop
    three = PredNBVPlanner(IdentityCompleter(), PredNBVOptions(stop="patient", quiet_captures=3))
    three.reset(np.random.default_rng(0))
    assert [bool(three.stop_reason(state, 99, 0.95)) for _ in range(3)] == [False, False, True]


def test_a_capture_that_adds_little_new_surface_is_quiet_too():
    planner = PredNBVPlanner(IdentityCompleter(), PredNBVOptions(stop="patient", quiet_surface=0.05))
    planner.reset(np.random.default_rng(0))
    line = np.column_stack([np.arange(100) * 0.1 + 0.05, np.full(100, 0.05), np.full(100, 0.05)])
    # 60 points on a line, then 40 more: 30 fill in beside them (0.1 m apart), 10 lie 14 m beyond it (new surface)
    beside = observed(line[:60], voxel=0.1)
    beside.add(line[:30] + [0, 0.1, 0])
    beside.add(line[:10] + [20, 0, 0])
    state = SimpleNamespace(observed=beside)
    assert len(beside) == 100
    # 40 of 100 new points (not quiet by the ratio rule); new surface: the 10 beyond 2 voxels (0.2 m) of the 60
    assert planner.stop_reason(state, 60, 0.95) == ""  # 10 >= 0.05 x 100: loud
    planner.options = PredNBVOptions(stop="patient", quiet_surface=0.2)  # 10 < 0.2 x 100: quiet, twice
    assert planner.stop_reason(state, 60, 0.95) == ""
    assert "new surface 10 < 0.2 x 100 points seen, on 2 captures in a row" in planner.stop_reason(state, 60, 0.95)
    paper = PredNBVPlanner(IdentityCompleter(), PredNBVOptions.paper())
    assert paper.stop_reason(state, 60, 0.95) == ""  # the paper's ratio rule alone


@pytest.mark.parametrize("last, disagrees", [(800.0, True), (700.0, True), (600.0, False)])
def test_the_consensus_stop_asks_the_map_and_then_the_check_view(last, disagrees):
    planner = PredNBVPlanner(IdentityCompleter(), PredNBVOptions(disagree_by="chosen", map_remaining=0.7))
    planner.reset(np.random.default_rng(0))
    state = SimpleNamespace(observed=observed(np.arange(300.0).reshape(100, 3)))  # 100 points after each capture
    planner._frontiers = [1000.0, last]  # the last chosen view expected last / 1000 of the episode's most frontier
    assert planner.stop_reason(state, 99, 0.95) == ""  # one quiet capture
    second = planner.stop_reason(state, 99, 0.95)  # two in a row: the patient stop would end here
    assert (second == "") == disagrees and planner._check_view == disagrees
    if disagrees:  # the check view (at disagree_tau) was taken next; it expected all the frontier but adds 1 %: stop
        planner._check_view = False
        planner._frontiers.append(1000.0)
        assert "3 captures in a row" in planner.stop_reason(state, 99, 0.95)
        assert planner.stop_reason(state, 50, 0.95) == "" and not planner._escalated  # a loud one: start again


@pytest.mark.parametrize("remaining, best, outcome", [(0.2, 150.0, "the map sees little left"), (0.2, 250.0, ""),
                                                      (0.3, 100.0, "the map sees little left"),
                                                      (0.3, 250.0, "2 captures in a row"), (0.3, 300.0, "")])
def test_the_map_disagrees_while_the_best_next_view_sees_enough(remaining, best, outcome):
    # the default: disagree_by 'next', map_remaining 0.2 = map_exhausted (no share between them stops on two quiet
    # captures); the sixth sitting's 0.3
    assert PredNBVOptions().map_remaining == 0.2
    planner, state = map_stop(PredNBVOptions(map_remaining=remaining), [best, 10.0, 0.0])  # the next views' gains
    planner._frontier_best = [1000.0]  # best / 1000: below map_exhausted 0.2, between it and 0.3, from 0.3 up
    first = planner.stop_reason(state, 99, 0.95)  # one quiet capture; then a second
    reasons = [first] if first else [first, planner.stop_reason(state, 99, 0.95)]
    assert outcome in reasons[-1] and (reasons[-1] == "") == (outcome == "")
    assert planner._check_view == (outcome == "")  # disagreeing: the next view is the check view


@pytest.mark.parametrize("voxels, disagrees", [(0, True), (250, True), (251, False)])
def test_the_map_disagrees_only_while_the_best_next_view_sees_enough_target_frontier_voxels(voxels, disagrees):
    planner, state = map_stop(PredNBVOptions(disagree_voxels=voxels), [250.0, 10.0, 0.0])  # the best sees 250
    planner._frontier_best = [1000.0]  # 250 / 1000: over map_remaining 0.2
    assert planner.stop_reason(state, 99, 0.95) == ""  # one quiet capture
    second = planner.stop_reason(state, 99, 0.95)
    assert (second == "") == disagrees and planner._check_view == disagrees
    assert disagrees or "2 captures in a row" in second


@pytest.mark.parametrize("share, stops", [("target", True), ("weighted", False)])
def test_the_map_share_counts_the_frontier_next_to_the_target(share, stops):
    planner, state = map_stop(PredNBVOptions(map_share=share))
    weighted, target = np.array([900.0, 10.0, 0.0]), np.array([100.0, 1.0, 0.0])  # most of it away from the target

    def frontier_gains(state, poses, target_only=False):
        planner._target = (_frontier_key(state, poses, False), target)
        return weighted
    planner.frontier_gains = frontier_gains
    planner._frontier_best = [1000.0]  # the episode's largest, in the share's own count
    reason = planner.stop_reason(state, 99, 0.95)  # quiet: 100 / 1000 next to the target, 900 / 1000 weighted
    assert ("the map sees little left" in reason) == stops


@pytest.mark.parametrize("best, stops", [(150.0, True), (250.0, False)])
def test_one_quiet_capture_stops_once_the_map_sees_little_left(best, stops):
    planner, state = map_stop(None, [best, 10.0, 0.0])  # the default: map_exhausted 0.2; the next views' gains
    assert planner.stop_reason(state, 99, 0.95) == ""  # the map not scored yet: the patient rule alone
    planner._frontier_best = [1000.0, 400.0]  # the largest frontier gain of each decision so far
    assert planner.stop_reason(state, 60, 0.95) == ""  # not quiet: the map is not asked
    reason = planner.stop_reason(state, 99, 0.95)  # quiet; best / 1000 is 0.15 or 0.25 of the episode's largest
    assert ("the map sees little left" in reason) == stops and (reason == "") == (not stops)
    off = PredNBVPlanner(IdentityCompleter(), PredNBVOptions(map_exhausted=0.0))
    off.reset(np.random.default_rng(0))
    off._frontier_best = [1000.0]
    assert off.stop_reason(state, 99, 0.95) == ""


@pytest.mark.parametrize("best, stops", [(99.0, True), (100.0, False)])
def test_the_episode_stops_before_the_next_flight_once_the_map_sees_next_to_nothing_left(best, stops):
    planner, state = map_stop(None, [best, 10.0, 0.0])  # the default: map_empty 0.1; the next views' voxels
    assert planner.stop_reason(state, 60, 0.95) == ""  # the map not scored yet
    planner._frontier_best = [1000.0, 400.0]  # the largest count of each decision so far
    reason = planner.stop_reason(state, 60, 0.95)  # a loud capture: 40 of the 100 points are new
    assert (reason == "") == (not stops)
    assert not stops or reason == ("converged: the map sees next to nothing left: 99 target frontier voxels in the "
                                   "best view's sight, 0.10 of the episode's most")
    for options in (PredNBVOptions(map_empty=0.0), PredNBVOptions(stop="patient")):
        other, _ = map_stop(options, [best, 10.0, 0.0])
        other._frontier_best = [1000.0]
        assert other.stop_reason(state, 60, 0.95) == ""


@pytest.mark.parametrize("disagree_tau", [0.9, 1.0])
def test_the_check_view_is_taken_at_disagree_tau_once(scene, monkeypatch, disagree_tau):
    from prednbv.planning import prednbv_planner
    from prednbv.planning.baselines.oracle import OraclePlanner
    from prednbv.planning.episode import EpisodeConfig, EpisodeRunner
    from prednbv.sensors import DepthCamera

    fractions, plan_winners = [], prednbv_planner.plan_winners
    monkeypatch.setattr(prednbv_planner, "plan_winners",
                        lambda *args: fractions.append(args[6]) or plan_winners(*args))
    planner = OraclePlanner(scene.surface_samples(2000, seed=0), PredNBVOptions(disagree_tau=disagree_tau))
    config = EpisodeConfig(max_steps=3, seed=1, surface_samples=2000, map_resolution=0.08)
    state = EpisodeRunner(scene, planner, DepthCamera(96, 72), config).reset()
    planner._check_view = True  # the map disagreed with a stop
    first, second = planner.select(state), planner.select(state)
    assert fractions == [disagree_tau, 0.6]
    assert first.diagnostics["best_view"] and "best_view" not in second.diagnostics


@pytest.mark.parametrize("check_gain", ["hybrid", "target"])
def test_the_check_view_ranks_by_the_target_frontier_it_sees(scene, monkeypatch, check_gain):
    from prednbv.planning import prednbv_planner
    from prednbv.planning.baselines.oracle import OraclePlanner
    from prednbv.planning.episode import EpisodeConfig, EpisodeRunner
    from prednbv.sensors import DepthCamera

    ranked, plan_winners = [], prednbv_planner.plan_winners
    monkeypatch.setattr(prednbv_planner, "plan_winners",
                        lambda *args: ranked.append(np.array(args[3])) or plan_winners(*args))
    planner = OraclePlanner(scene.surface_samples(2000, seed=0), PredNBVOptions(check_gain=check_gain))
    config = EpisodeConfig(max_steps=3, seed=1, surface_samples=2000, map_resolution=0.08)
    state = EpisodeRunner(scene, planner, DepthCamera(96, 72), config).reset()
    planner.trust, planner._check_view = 0.5, True  # half trusted; the map disagreed with a stop
    planner.select(state)
    target = planner._target[1]
    assert target.max() > 0
    if check_gain == "target":  # the frontier voxels next to the target each view sees
        np.testing.assert_array_equal(ranked[0], target)
    else:  # trust x predicted / max + (1 - trust) x frontier / max
        assert ranked[0].max() <= 1.0 and not np.allclose(ranked[0], target)


def test_the_frontier_finish_takes_over_when_the_map_disagrees_and_stops_on_its_own_ratio():
    planner = PredNBVPlanner(IdentityCompleter(), PredNBVOptions(map_view=True, map_remaining=0.0))
    planner.reset(np.random.default_rng(0))
    state = SimpleNamespace(observed=observed(np.arange(300.0).reshape(100, 3)))  # 100 points after each capture
    planner._frontiers = [1000.0, 10.0]  # the map expects little, but with map_remaining 0 it always disagrees
    assert planner.stop_reason(state, 99, 0.95) == "" and planner.stop_reason(state, 99, 0.95) == ""
    assert planner._map_mode and not planner._check_view  # the frontier baseline finishes, no check view
    assert planner.stop_reason(state, 94, 0.95) == ""  # the frontier's own rule: 94 / 100 < 0.95, go on
    assert planner.stop_reason(state, 96, 0.95).startswith("converged: points seen before/after = 96/100 >= 0.95")
    gated = PredNBVPlanner(IdentityCompleter(), PredNBVOptions(map_view=True))  # map_remaining 0.7
    gated.reset(np.random.default_rng(0))
    gated._frontiers = [1000.0, 10.0]
    assert gated.stop_reason(state, 99, 0.95) == "" and "2 captures in a row" in gated.stop_reason(state, 99, 0.95)
    assert not gated._map_mode


def test_the_frontier_finish_flies_the_frontier_baselines_view(scene):
    from prednbv.planning.baselines.frontier import FrontierPlanner
    from prednbv.planning.baselines.oracle import OraclePlanner
    from prednbv.planning.episode import EpisodeConfig, EpisodeRunner
    from prednbv.sensors import DepthCamera

    planner = OraclePlanner(scene.surface_samples(2000, seed=0), PredNBVOptions(map_view=True))
    config = EpisodeConfig(max_steps=3, seed=1, surface_samples=2000, map_resolution=0.08)
    state = EpisodeRunner(scene, planner, DepthCamera(96, 72), config).reset()
    planner._map_mode = True
    ours, frontier = planner.select(state), FrontierPlanner().select(state)
    np.testing.assert_array_equal(ours.pose, frontier.pose)
    assert ours.diagnostics["map_view"] and planner._frontiers == [None]


def test_min_move_drops_views_near_a_visited_position():
    planner = PredNBVPlanner(IdentityCompleter(), PredNBVOptions(min_move=0.5))
    prediction = np.array([[-2, 0, 0], [2, 0, 0.0]])  # bounding radius 2: views within 1 m are dropped
    poses = np.tile(np.eye(4), (3, 1, 1))
    poses[:, 0, 3] = [0.5, 1.5, 3.0]
    state = SimpleNamespace(visited=np.zeros((1, 3)), safety_radius=0.2)
    assert planner._not_revisited(poses, state, prediction).tolist() == [False, True, True]


def test_bad_robust_options_are_config_errors():
    for kwargs in (dict(stop="never"), dict(stop_frontiers=-1.0), dict(min_move=float("nan")),
                   dict(map_remaining=-0.1), dict(quiet_captures=0), dict(quiet_captures=2.5),
                   dict(map_view=True, stop="patient"), dict(map_view=True, frontier_gain=False),
                   dict(frontier_visibility="zbuffer"), dict(map_exhausted=-0.2), dict(stale_frontier=-1),
                   dict(map_empty=-0.1), dict(stale_frontier=1.5), dict(frontier_floor="sea"),
                   dict(quiet_surface=-0.01), dict(disagree_voxels=-1), dict(disagree_voxels=2.5), dict(ring_scale=0.0),
                   dict(map_share="all"), dict(disagree_tau=0.0), dict(disagree_tau=1.5),
                   dict(check_gain="best")):
        with pytest.raises(ConfigError):
            PredNBVOptions(**kwargs)


def test_rotations_weigh_predicted_points_by_agreement():
    from prednbv.planning.baselines.oracle import FixedCompleter

    cloud = np.random.default_rng(0).normal(size=(400, 3)) * [4.0, 1.0, 1.0] + [0, 0, 5.0]
    state = SimpleNamespace(step=0, observed=observed(cloud))
    agreeing = PredNBVPlanner(IdentityCompleter(), PredNBVOptions(rotations=4))  # turned and back: the same cloud
    np.testing.assert_allclose(agreeing.agreement(state), 1.0)
    fixed = PredNBVPlanner(FixedCompleter(cloud), PredNBVOptions(rotations=4))  # ignores the turn: turned back, off
    assert fixed.agreement(state).mean() < 0.5 and fixed.predict(state).shape == cloud.shape
    assert PredNBVPlanner(IdentityCompleter()).agreement(state) is None
    with pytest.raises(ConfigError, match="needs gain='points'"):
        PredNBVOptions(rotations=2, gain="pixels")


@pytest.mark.parametrize("stale_after, expected", [(2, [[11, 10], [11, 10], [0, 10]]),
                                                   (1, [[11, 10], [0, 10], [0, 10]]),
                                                   (0, [[11, 10], [11, 10], [11, 10]])])
def test_frontiers_a_chosen_view_had_in_sight_go_stale(monkeypatch, stale_after, expected):
    from prednbv.geometry import look_at
    from prednbv.planning.baselines.frontier import FrontierPlanner
    from prednbv.planning.mapping.occupancy import OccupancyMap
    from prednbv.sensors import DepthCamera

    wall = OccupancyMap(1.0)  # an occupied wall at x in [5, 6) between the two views
    y, z = np.meshgrid(np.arange(-2, 3) + 0.1, np.arange(-2, 3) + 0.1)
    wall.insert_hits(np.stack([np.full(y.size, 5.5), y.ravel(), z.ravel()], axis=1), np.zeros(3))
    voxels = np.array([[4.5, 0.5, 0.5], [4.5, 1.5, 0.5], [7.5, 0.5, 0.5]])
    monkeypatch.setattr(FrontierPlanner, "frontiers", lambda self, state: (voxels, np.array([10.0, 1.0, 10.0])))
    poses = np.stack([look_at([0.5, 0.5, 0.5], [5.5, 0.5, 0.5]), look_at([12.5, 0.5, 0.5], [5.5, 0.5, 0.5])])
    planner = PredNBVPlanner(IdentityCompleter(), PredNBVOptions(stale_frontier=stale_after))
    planner.reset(np.random.default_rng(0))
    for step, gains in enumerate(expected):  # the view in front is chosen each time; its two voxels stay frontiers
        state = SimpleNamespace(sensor=DepthCamera(64, 48, fov_deg=60), occupancy=wall, step=step,
                                observed=observed([[5.5, 0.5, 0.5]]))
        assert planner.frontier_gains(state, poses).tolist() == gains
        target = [(gains[0] > 0) * 1.0, gains[1] / 10]  # the counts next to the target alone: view 0's 1 of 2
        assert planner._target[1].tolist() == target
        planner.options = replace(planner.options, map_share="target")
        assert planner._shared(state, poses, np.asarray(gains)).tolist() == target
        planner.options = replace(planner.options, map_share="weighted")
        planner._remember_sight(state, poses, 0)
