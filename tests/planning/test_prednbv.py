"""Pred-NBV: the paper's planner alone, and the robust default as the paper's plus layers, through public methods."""

from types import SimpleNamespace

import numpy as np
import pytest

from prednbv.completion.base import IdentityCompleter
from prednbv.errors import ConfigError
from prednbv.observation import ObservedCloud
from prednbv.planning import make_planner, planner_spec
from prednbv.planning.episode import EpisodeConfig, EpisodeRunner
from prednbv.planning.prednbv import ConsensusOptions, PaperOptions, PaperPredNBV, PredNBVOptions, PredNBVPlanner
from prednbv.planning.prednbv.oracle import FixedCompleter, OraclePlanner
from prednbv.sensors import DepthCamera


def observed(points, voxel=0.1):
    cloud = ObservedCloud(voxel)
    cloud.add(np.asarray(points, dtype=np.float64))
    return cloud


def first_state(scene, planner):
    config = EpisodeConfig(max_steps=3, seed=1, surface_samples=2000, map_resolution=0.08)
    return EpisodeRunner(scene, planner, DepthCamera(96, 72), config).reset()


def test_the_paper_preset_turns_every_layer_off():
    paper = PredNBVOptions.paper()
    assert paper.paper_algorithm and not PredNBVOptions().paper_algorithm
    assert (paper.trust, paper.map_gain, paper.quiet, paper.consensus) == (None, None, None, None)
    assert paper.fraction == 0.95 and PredNBVOptions().fraction == 0.6 and PaperOptions().fraction == 0.95
    assert PredNBVOptions.release().paper_algorithm and PredNBVOptions.release().gain == "pixels"
    assert PaperOptions.release() == PredNBVOptions.release().as_paper() and paper.as_paper() == PaperOptions()
    planner = make_planner("prednbv-paper", completer=IdentityCompleter())
    assert isinstance(planner, PaperPredNBV) and planner.name == "prednbv-paper" and planner.options == PaperOptions()
    assert planner_spec("prednbv").default_options() == PredNBVOptions()
    with pytest.raises(ConfigError, match="options must be PaperOptions"):
        PaperPredNBV(IdentityCompleter(), PredNBVOptions())  # the paper's planner has no layers to run


def test_the_robust_planner_with_every_layer_off_decides_as_the_paper(scene):
    surface = scene.surface_samples(2000, seed=0)
    paper = PaperPredNBV(FixedCompleter(surface))
    robust = OraclePlanner(surface, PredNBVOptions.paper())
    a, b = first_state(scene, paper), first_state(scene, robust)
    one, other = paper.select(a), robust.select(b)
    assert one.index == other.index and np.array_equal(one.gains, other.gains)
    assert paper.stop_reason(a, len(a.observed), 0.95) == robust.stop_reason(b, len(b.observed), 0.95) != ""


def test_the_map_gain_is_weighed_by_distrust(scene):
    planner = OraclePlanner(scene.surface_samples(2000, seed=0))
    state = first_state(scene, planner)
    ranked = planner.rank(state)  # trust 1 on the first decision: the predicted gain alone, over its best
    predicted = planner.scores(state).gains
    np.testing.assert_allclose(ranked.gains, predicted / predicted.max())
    planner.calibration.promise(np.array([[1e3, 1e3, 1e3]]), 0)  # a promise nothing confirms: trust 0.5
    planner.calibration.update(state.observed, planner.unobserved_radius(state))
    map_ = planner.map_scores(state)
    expected = 0.5 * predicted / predicted.max() + 0.5 * map_.gains / map_.gains.max()
    np.testing.assert_allclose(planner.rank(state).gains, expected)
    assert map_.target.max() > 0 and (map_.target <= map_.gains).all()


def test_a_prediction_that_promises_nothing_is_the_map_only_case(scene):
    """The observed cloud back (a completer that found no structure) promises no view a point: the decision ranks by
    the map's gain alone, says it trusted the prediction 0, and promises nothing, so no capture moves the trust."""
    planner = PredNBVPlanner(IdentityCompleter())
    state = first_state(scene, planner)
    planner.calibration.trust = 0.5  # as after an earlier decision
    assert not planner.predicts(state) and planner.weight(state) == 0.0
    map_ = planner.map_scores(state)
    np.testing.assert_allclose(planner.rank(state).gains, map_.gains / map_.gains.max())
    figures = planner.select(state).diagnostics
    assert figures["trust"] == 0.0 and "predicted_share" not in figures  # no promise for the calibration to judge
    assert planner.calibration.update(state.observed, 0.2) == 0.5  # an empty promise would have confirmed: 0.75
    oracle = OraclePlanner(scene.surface_samples(2000, seed=0))
    assert oracle.weight(first_state(scene, oracle)) == 1.0  # a prediction that promises: weighed by the trust


@pytest.mark.parametrize("check_tau", [0.9, 1.0])
def test_a_check_view_ranks_by_the_target_frontier_at_check_tau_once(scene, check_tau):
    planner = OraclePlanner(scene.surface_samples(2000, seed=0),
                            PredNBVOptions(consensus=ConsensusOptions(check_tau=check_tau)))
    state = first_state(scene, planner)
    planner.calibration.promise(np.array([[1e3, 1e3, 1e3]]), 0)
    planner.calibration.update(state.observed, planner.unobserved_radius(state))  # trust 0.5: the map is in
    planner.check_view = True  # the map disagreed with a stop
    ranking = planner.rank(state)
    np.testing.assert_array_equal(ranking.gains, planner.map_scores(state).target)
    assert ranking.fraction == check_tau
    first, second = planner.select(state), planner.select(state)
    assert first.diagnostics["best_view"] and "best_view" not in second.diagnostics
    assert planner.rank(state).fraction == 0.6


def test_the_consensus_stop_turns_a_disagreement_into_a_check_view():
    planner = PredNBVPlanner(IdentityCompleter(), PredNBVOptions(consensus=ConsensusOptions(remaining=0.0)))
    planner.reset(np.random.default_rng(0))
    state = SimpleNamespace(observed=observed(np.arange(300.0).reshape(100, 3)), step=3, sensor=None,
                            captures_judged=1)
    assert planner.stop_reason(state, 99, 0.95) == ""  # one quiet capture
    assert planner.stop_reason(state, 99, 0.95) == "" and planner.check_view  # two: the map disagrees
    assert "3 captures in a row" in planner.stop_reason(state, 99, 0.95)  # the check view's capture is quiet too


def test_the_forecast_learns_from_the_chosen_views_map_gain_and_what_its_capture_added(scene):
    from prednbv.planning.prednbv import MapGainOptions

    options = PredNBVOptions(map_gain=MapGainOptions(measure="volume"), consensus=ConsensusOptions(judge="forecast"))
    planner = OraclePlanner(scene.surface_samples(2000, seed=0), options)
    state = first_state(scene, planner)
    planner.calibration.promise(np.array([[1e3, 1e3, 1e3]]), 0)
    planner.calibration.update(state.observed, planner.unobserved_radius(state))  # trust 0.5: the map is in
    decision = planner.select(state)
    assert planner.map_scores(state).gains[decision.index] > 0
    seen = len(state.observed)
    assert planner.stop_reason(state, seen, 0.95) == ""  # a capture that added nothing: one quiet capture
    assert planner.consensus.per_gain == 0.0  # 0 new surface for the chosen view's map gain
    assert planner.stop_reason(state, seen, 0.95).endswith(  # two in a row, and the map forecasts 0 x its best
        "on 2 captures in a row, and the map forecasts 0 new surface points for the best next view "
        f"(< {0.003 * seen:.0f})")


def test_the_frontier_finish_takes_over_and_stops_on_its_own_ratio(scene):
    options = PredNBVOptions(consensus=ConsensusOptions(remaining=0.0), frontier_finish=True)
    planner = PredNBVPlanner(IdentityCompleter(), options)
    planner.reset(np.random.default_rng(0))
    state = SimpleNamespace(observed=observed(np.arange(300.0).reshape(100, 3)), step=3, sensor=None,
                            captures_judged=1)
    assert planner.stop_reason(state, 99, 0.95) == "" and planner.stop_reason(state, 99, 0.95) == ""
    assert planner.finishing and not planner.check_view
    assert planner.stop_reason(state, 94, 0.95) == ""  # the ratio rule alone: 94 / 100 < 0.95, go on
    assert planner.stop_reason(state, 96, 0.95).startswith("converged: points seen before/after = 96/100 >= 0.95")
    oracle = OraclePlanner(scene.surface_samples(2000, seed=0), options)
    real = first_state(scene, oracle)
    oracle.finishing = True
    from prednbv.planning.baselines.frontier import FrontierPlanner

    ours, frontier = oracle.select(real), FrontierPlanner().select(real)
    np.testing.assert_array_equal(ours.pose, frontier.pose)
    assert ours.diagnostics["map_view"]


@pytest.mark.parametrize("stale_after, expected", [(2, [[11, 10], [11, 10], [0, 10]]),
                                                   (1, [[11, 10], [0, 10], [0, 10]]),
                                                   (0, [[11, 10], [11, 10], [11, 10]])])
def test_frontiers_chosen_views_had_in_sight_go_stale(monkeypatch, stale_after, expected):
    from prednbv.geometry import look_at
    from prednbv.planning.baselines.frontier import FrontierPlanner
    from prednbv.planning.mapping.occupancy import OccupancyMap
    from prednbv.planning.prednbv import MapGainOptions
    from prednbv.planning.prednbv.layers.map_gain import MapGain

    wall = OccupancyMap(1.0)  # an occupied wall at x in [5, 6) between the two views
    y, z = np.meshgrid(np.arange(-2, 3) + 0.1, np.arange(-2, 3) + 0.1)
    wall.insert_hits(np.stack([np.full(y.size, 5.5), y.ravel(), z.ravel()], axis=1), np.zeros(3))
    voxels = np.array([[4.5, 0.5, 0.5], [4.5, 1.5, 0.5], [7.5, 0.5, 0.5]])
    monkeypatch.setattr(FrontierPlanner, "frontiers", lambda self, state: (voxels, np.array([10.0, 1.0, 10.0])))
    poses = np.stack([look_at([0.5, 0.5, 0.5], [5.5, 0.5, 0.5]), look_at([12.5, 0.5, 0.5], [5.5, 0.5, 0.5])])
    layer = MapGain(MapGainOptions(stale_after=stale_after))
    state = SimpleNamespace(sensor=DepthCamera(64, 48, fov_deg=60), occupancy=wall)
    for gains in expected:  # the view in front is chosen each time; its two voxels stay frontiers
        scores = layer.score(state, poses)
        assert scores.gains.tolist() == gains
        assert scores.target.tolist() == [(gains[0] > 0) * 1.0, gains[1] / 10]  # next to the target alone
        layer.looked(scores, 0)


def test_rotations_weigh_predicted_points_by_agreement():
    cloud = np.random.default_rng(0).normal(size=(400, 3)) * [4.0, 1.0, 1.0] + [0, 0, 5.0]
    state = SimpleNamespace(step=0, observed=observed(cloud))
    agreeing = PredNBVPlanner(IdentityCompleter(), PredNBVOptions(rotations=4, veto=False))  # turned and back: same
    np.testing.assert_allclose(agreeing.predict(state).agreement, 1.0)
    fixed = PredNBVPlanner(FixedCompleter(cloud), PredNBVOptions(rotations=4, veto=False))  # ignores the turn
    prediction = fixed.predict(state)
    assert prediction.agreement.mean() < 0.5 and prediction.points.shape == cloud.shape
    assert PredNBVPlanner(IdentityCompleter(), PredNBVOptions(veto=False)).predict(state).agreement is None


def test_the_map_gain_counts_the_unknown_voxels_of_the_target_box_in_sight():
    from prednbv.geometry import look_at
    from prednbv.planning.mapping.occupancy import OccupancyMap
    from prednbv.planning.prednbv import MapGainOptions
    from prednbv.planning.prednbv.layers.map_gain import MapGain

    occupancy = OccupancyMap(1.0)  # a 3 x 3 x 3 voxel target box, its x = 0 face seen as a wall from x = -5
    y, z = np.meshgrid(np.arange(3) + 0.5, np.arange(3) + 0.5)
    wall = np.stack([np.full(y.size, 0.5), y.ravel(), z.ravel()], axis=1)
    occupancy.insert_hits(wall, np.array([-5.0, 1.5, 1.5]))
    state = SimpleNamespace(sensor=DepthCamera(64, 48, fov_deg=90), occupancy=occupancy, observed=observed(wall),
                            inspection_box=np.array([[0.0, 0, 0], [3, 3, 3]]), bounds=np.array([[-9.0, -9, 0],
                                                                                                 [9, 9, 9]]),
                            safety_radius=0.5, claimed=np.zeros((0, 4, 4)))
    front, back = look_at([-5.0, 1.5, 1.5], [1.5, 1.5, 1.5]), look_at([8.0, 1.5, 1.5], [1.5, 1.5, 1.5])
    layer = MapGain(MapGainOptions(measure="volume", stale_after=3))
    for gains in ([0, 18], [0, 18], [0, 18], [0, 0]):  # the wall hides the 18 behind it; 3 looks: stale
        scores = layer.score(state, np.stack([front, back]))
        assert scores.gains.tolist() == gains and np.array_equal(scores.check, scores.gains)
        layer.looked(scores, 1)


def test_the_map_vetoes_predicted_points_in_space_a_capture_saw_empty(scene):
    surface = scene.surface_samples(2000, seed=0)
    planner = PredNBVPlanner(FixedCompleter(surface), PredNBVOptions(veto=True))
    state = first_state(scene, planner)
    eye = state.pose[:3, 3]
    in_front = eye + 0.5 * (np.array([0, 0, 0.5]) - eye)  # half way from the sensor to the box: seen empty
    planner.completer = FixedCompleter(np.concatenate([surface, in_front[None]]))
    kept = planner.predict(state)
    assert state.occupancy.is_free(in_front[None])[0]
    assert len(kept.points) < len(surface) + 1 and not state.occupancy.is_free(kept.points).any()
    assert kept.agreement is None  # one sure prediction: every kept point counts once, as without the veto
    paper = PredNBVPlanner(FixedCompleter(np.concatenate([surface, in_front[None]])), PredNBVOptions(veto=False))
    assert len(paper.predict(first_state(scene, paper)).points) == len(surface) + 1


def test_the_veto_keeps_a_completers_confidence_and_the_trust_reads_it(scene):
    from prednbv.completion.symmetry import SymmetryCompleter

    planner = PredNBVPlanner(SymmetryCompleter(num_points=3000), PredNBVOptions(veto=True))
    state = first_state(scene, planner)
    prediction = planner.predict(state)
    assert prediction.agreement is not None and prediction.agreement.shape == (len(prediction.points),)
    assert not state.occupancy.is_free(prediction.points).any()
    promised = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0.0]])
    planner.calibration.promise(promised, 0, confidence=np.array([3.0, 1.0, 0.0]))
    seen = observed([[0, 0, 0.05]])  # confirms the first point only: 3 of 4 units of confidence
    assert planner.calibration.update(seen, radius=0.2) == pytest.approx(0.5 + 0.5 * 0.75)


def test_with_stale_crossed_a_voxel_between_two_lidar_channels_does_not_go_stale():
    from prednbv.geometry import look_at
    from prednbv.planning.mapping.occupancy import OccupancyMap
    from prednbv.planning.prednbv import MapGainOptions
    from prednbv.planning.prednbv.layers.map_gain import MapGain
    from prednbv.sensors import Lidar

    occupancy = OccupancyMap(2.0)  # a target box of 2 x 2 x 2 voxels of 2 m, centres x 69, 71; y ±1; z ±1
    eye = np.array([0.0, 0, 1])  # a level VLP-16 at the upper voxels' height: 1° from its ±1° channels
    occupancy.insert_hits(np.array([[-10.0, 0, 1]]), eye)  # a hit behind it, so that the map has a frontier
    state = SimpleNamespace(sensor=Lidar(level=True), occupancy=occupancy, observed=observed([[-10.0, 0, 1]]),
                            inspection_box=np.array([[68.0, -2, -2], [72, 2, 2]]),
                            bounds=np.array([[-80.0, -80, -9], [80, 80, 9]]), safety_radius=1.0,
                            claimed=np.zeros((0, 4, 4)))
    view = look_at(eye, [70.0, 0, 0])[None]
    # all 8 within a 2 m voxel edge of a laser (in sight); the upper 4 lie 1° x 69-71 m = 1.20-1.24 m from the
    # nearest, more than half an edge (not crossed); the lower 4 (1.61-1.66° down) 0.76-0.80 m (crossed)
    for crossed, gains in ((False, [8, 8, 8, 0]), (True, [8, 8, 8, 4])):  # three looks and no capture resolved them
        layer = MapGain(MapGainOptions(measure="volume", stale_after=3, stale_crossed=crossed))
        for gain in gains:
            scores = layer.score(state, view)
            assert scores.gains.tolist() == [gain]
            layer.looked(scores, 0)
