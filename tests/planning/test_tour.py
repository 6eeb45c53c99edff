"""The tour planner: its set cover and tour on hand-computable cases, and whole short episodes on the box."""

from dataclasses import replace

import numpy as np
import pytest

from prednbv.errors import ConfigError
from prednbv.experiments.config import build_options
from prednbv.planning import make_planner, planner_spec
from prednbv.planning.episode import EpisodeConfig, run_episode
from prednbv.planning.mapping.paths import PathPlanner
from prednbv.planning.prednbv.tour import TourPlanner
from prednbv.planning.prednbv.tour_cover import (
    cover_tour,
    latency,
    leg_costs,
    newly_seen,
    per_weight,
    rate_cover,
    rate_order,
)
from prednbv.planning.prednbv.tour_options import PEAKS, CoverOptions, TourOptions
from prednbv.sensors import DepthCamera


def straight(points):
    return np.linalg.norm(points[:, None] - points[None], axis=2)


def test_the_cover_picks_the_views_that_cover_the_targets():
    seen = np.array([[1, 1, 0, 0],   # view 0 sees targets 0, 1
                     [0, 0, 1, 1],   # view 1 sees 2, 3
                     [1, 0, 1, 0],   # view 2 sees 0, 2
                     [0, 0, 0, 0]], dtype=bool)
    positions = np.array([[1.0, 0, 0], [2.0, 0, 0], [3.0, 0, 0], [0.5, 0, 0]])
    tour = cover_tour(seen, np.ones(4), 1.0, np.zeros(3), positions, straight)
    assert sorted(tour.views.tolist()) == [0, 1] and tour.weight == tour.covered == 4.0 and tour.targets == 4
    np.testing.assert_array_equal(tour.gains, [2, 2, 2, 0])
    weighted = cover_tour(seen, np.array([0.0, 0.0, 1.0, 0.0]), 1.0, np.zeros(3), positions, straight)
    assert weighted.views.tolist() == [1] and weighted.weight == 1.0  # only target 2 counts: the first row seeing it


def test_the_tour_starts_with_the_nearest_covering_view():
    seen = np.eye(3, dtype=bool)  # each view sees its own target
    positions = np.array([[3.0, 0, 0], [1.0, 0, 0], [2.0, 0, 0]])
    tour = cover_tour(seen, np.ones(3), 1.0, np.zeros(3), positions, straight, method="threshold_accepting")
    assert tour.views.tolist() == [1, 2, 0]


def test_a_blocked_leg_costs_its_detour_or_the_way_round():
    bounds = np.array([[-5.0, -5.0, -5.0], [5.0, 5.0, 5.0]])
    planner = PathPlanner(None, np.zeros((1, 3)), bounds, safety_radius=0.5)  # one obstacle at the origin
    positions = np.array([[-2.0, 0, 0], [2.0, 0, 0], [0.0, 2.0, 0]])
    costs = leg_costs(planner, positions, detour=1.5)
    assert costs[0, 2] == pytest.approx(np.sqrt(8))  # free: straight
    assert costs[0, 1] == pytest.approx(2 * np.sqrt(8))  # blocked: round by view 2 beats 1.5 x 4 m
    assert leg_costs(planner, positions, detour=1.2)[0, 1] == pytest.approx(4.8)


def test_options_are_validated_and_set_by_dotted_keys():
    with pytest.raises(ConfigError, match="needs map_gain"):
        TourOptions(map_gain=None, consensus=None)
    with pytest.raises(ConfigError, match="CoverOptions.targets"):
        CoverOptions(targets="everything")
    assert TourOptions(map_gain=None, consensus=None, cover=CoverOptions(targets="prediction")).map_gain is None
    assert build_options("prednbv-tour", (("cover.targets", "map"),)).cover.targets == "map"
    assert planner_spec("tour-noprediction").default_options() == TourOptions.noprediction()
    assert planner_spec("prednbv-tour").preset("map") == TourOptions.noprediction()


def episode(scene, name, **config):
    planner = make_planner(name, scene=scene, surface_samples=2000)
    assert isinstance(planner, TourPlanner) and planner.name == name
    config = EpisodeConfig(**{"max_steps": 3, "seed": 0, "surface_samples": 2000, "map_resolution": 0.08, **config})
    return run_episode(scene, planner, DepthCamera(96, 72), config)


@pytest.mark.parametrize("name", ["oracle-tour", "tour-noprediction"])
def test_a_short_episode_runs_without_collisions_and_one_seed_gives_one_episode(scene, name):
    one, other = episode(scene, name), episode(scene, name)
    assert one.collisions == 0 and one.views >= 2 and one.coverage > 0.3
    assert [s.pose.tolist() for s in one.steps] == [s.pose.tolist() for s in other.steps]
    assert (one.coverage, one.distance, one.stop_reason) == (other.coverage, other.distance, other.stop_reason)
    flown = one.steps[1].diagnostics
    assert flown["tour_views"] >= 1 and flown["tour_left"] == flown["tour_views"] - 1 and flown["targets_left"] > 0
    assert np.allclose(flown["tour"][0], one.steps[1].position, atol=1e-3)  # the tour's first view is the one flown


def test_a_tour_made_to_start_at_a_view_covers_the_rest_from_there():
    seen = np.eye(3, dtype=bool)  # each view sees its own target
    positions = np.array([[3.0, 0, 0], [1.0, 0, 0], [2.0, 0, 0]])
    free = cover_tour(seen, np.ones(3), 1.0, np.zeros(3), positions, straight, method="threshold_accepting")
    assert free.views.tolist() == [1, 2, 0] and free.length == pytest.approx(3.0)
    forced = cover_tour(seen, np.ones(3), 1.0, np.zeros(3), positions, straight, method="threshold_accepting",
                        first=0)
    assert forced.views.tolist() == [0, 2, 1] and forced.length == pytest.approx(3.0 + 1.0 + 1.0)
    assert per_weight(forced) == pytest.approx(5.0 / 3) and per_weight(free._replace(covered=0.0)) == np.inf
    with pytest.raises(ConfigError, match="CoverOptions.keep"):
        CoverOptions(keep=1)


def test_the_latency_order_flies_first_the_view_that_sees_the_most_per_metre():
    seen = np.array([[1, 0], [0, 1]], dtype=bool)  # view 0 (1 m east) sees target 0, view 1 (2 m west) target 1
    positions = np.array([[1.0, 0, 0], [-2.0, 0, 0]])
    weights = np.array([1.0, 10.0])
    shortest = cover_tour(seen, weights, 1.0, np.zeros(3), positions, straight)
    assert shortest.views.tolist() == [0, 1] and shortest.length == shortest.cost == pytest.approx(1 + 3)
    soonest = cover_tour(seen, weights, 1.0, np.zeros(3), positions, straight, order="latency")
    # east first leaves 11 unseen for 1 m, then 10 for 3 m: 41; west first 11 for 2 m, then 1 for 3 m: 25
    assert soonest.views.tolist() == [1, 0] and soonest.length == pytest.approx(2 + 3)
    assert soonest.cost == pytest.approx(25.0) and per_weight(soonest) == pytest.approx(25.0 / 11)
    with pytest.raises(ConfigError, match="CoverOptions.order"):
        CoverOptions(order="soonest")


def test_the_latency_counts_each_target_once_and_a_tie_keeps_the_shortest_tour():
    nodes = np.array([[0, 0, 0], [1, 1, 0], [0, 1, 1]], dtype=bool)  # the robot, then two views sharing target 1
    lengths = straight(np.array([[0.0, 0, 0], [1.0, 0, 0], [3.0, 0, 0]]))
    np.testing.assert_allclose(newly_seen(nodes, np.ones(3), [0, 1, 2]), [0, 2, 1])
    assert latency(lengths, nodes, np.ones(3), [0, 1, 2]) == pytest.approx(1 * 3 + 2 * 1)
    assert rate_order(lengths, nodes, np.ones(3)) == [0, 1, 2]  # 2 per metre against 2/3 per metre
    seen = np.eye(2, dtype=bool)
    positions = np.array([[1.0, 0, 0], [2.0, 0, 0]])
    tied = cover_tour(seen, np.ones(2), 1.0, np.zeros(3), positions, straight, order="latency")
    assert tied.views.tolist() == [0, 1] and tied.cost == pytest.approx(1 * 2 + 1 * 1)


def test_the_veto_latency_preset_and_the_oracle_tour_never_vetoes_the_truth(scene):
    spec = planner_spec("prednbv-tour")
    preset = spec.preset("veto-latency")
    assert preset == TourOptions(veto=True, hpr_points=1500, cover=CoverOptions(order="latency"))
    assert spec.default_options() == spec.preset("veto-rate") == replace(preset, cover=CoverOptions(order="rate",
                                                                                                     peak="doubted"))
    assert spec.preset("shortest") == TourOptions() == planner_spec("oracle-tour").default_options()
    assert build_options("prednbv-tour", (("cover.order", "length"),)).veto is True  # over the defaults
    oracle = make_planner("oracle-tour", scene=scene, surface_samples=500, options=preset)
    assert oracle.options.veto is False and oracle.options.cover.order == "latency"


def test_with_the_veto_no_predicted_point_in_space_seen_empty_is_a_target(scene):
    from prednbv.planning.episode import EpisodeRunner
    from prednbv.planning.prednbv.oracle import FixedCompleter

    surface = scene.surface_samples(2000, seed=0)
    config = EpisodeConfig(max_steps=3, seed=1, surface_samples=2000, map_resolution=0.08)
    targets = {}
    for veto in (False, True):
        planner = TourPlanner(FixedCompleter(surface), TourOptions(veto=veto, cover=CoverOptions(targets="prediction")))
        state = EpisodeRunner(scene, planner, DepthCamera(96, 72), config).reset()
        eye = state.pose[:3, 3]
        phantom = eye + np.linspace(0.3, 0.6, 5)[:, None] * (np.array([0, 0, 0.5]) - eye)  # seen empty
        assert state.occupancy.is_free(phantom).all()
        planner.completer = FixedCompleter(np.concatenate([surface, phantom]))
        targets[veto] = planner.targets(state).points
    assert state.occupancy.is_free(targets[False]).any()  # without the veto the tour chases empty space
    assert not state.occupancy.is_free(targets[True]).any() and 0 < len(targets[True]) < len(targets[False])


def test_the_rate_cover_flies_first_the_strong_view_nearest_per_weight_and_beats_one_far_view():
    # view 0 (1 m east) sees target 0, view 1 (2 m west) targets 1-10, view 2 (10 m north) sees them all
    seen = np.array([[1] + [0] * 10, [0] + [1] * 10, [1] * 11], dtype=bool)
    positions = np.array([[1.0, 0, 0], [-2.0, 0, 0], [0.0, 10.0, 0]])
    legs = lambda point, points: np.linalg.norm(points - point, axis=1)  # noqa: E731
    # per metre: 1, 5 and 1.1 from the robot; then from view 1: view 0 1/3, view 2 1/sqrt(104)
    assert rate_cover(seen, np.ones(11), 11, np.zeros(3), positions, legs, []) == [1, 0]
    # keeping 0.6 of the most (11): view 0 (1) may not come first, views 1 (10) and 2 (11) may
    assert rate_cover(seen, np.ones(11), 11, np.zeros(3), positions, legs, [], fraction=0.6) == [1, 0]
    assert rate_cover(seen, np.ones(11), 11, np.zeros(3), positions, legs, [], fraction=0.95) == [2]
    one = cover_tour(seen, np.ones(11), 1.0, np.zeros(3), positions, straight, order="latency")
    assert one.views.tolist() == [2] and one.cost == pytest.approx(10 * 11)  # the greedy cover: the far view alone
    rated = cover_tour(seen, np.ones(11), 1.0, np.zeros(3), positions, straight, order="rate", legs=legs)
    assert rated.views.tolist() == [1, 0] and rated.cost == pytest.approx(2 * 11 + 3 * 1)
    assert rated.length == pytest.approx(5.0) and rated.covered == 11


def test_a_distrusted_frontier_counts_one_minus_the_trust(scene):
    from prednbv.planning.episode import EpisodeRunner
    from prednbv.planning.prednbv.oracle import FixedCompleter

    config = EpisodeConfig(max_steps=3, seed=1, surface_samples=2000, map_resolution=0.08)
    planner = TourPlanner(FixedCompleter(scene.surface_samples(2000, seed=0)),
                          TourOptions(cover=CoverOptions(frontier_weight="distrust")))
    state = EpisodeRunner(scene, planner, DepthCamera(96, 72), config).reset()
    predicted = len(planner._predicted_targets(state, 1.0).weights)
    assert planner.frontier_weight(state) == 0.0 and len(planner.targets(state).weights) == predicted  # trust 1
    planner.calibration.trust = 0.25
    frontier = planner.targets(state).weights[predicted:]
    assert len(frontier) > 0 and np.all(frontier == 0.75)
    one = TourPlanner(planner.completer, TourOptions())
    assert one.frontier_weight(state) == 1.0
    with pytest.raises(ConfigError, match="CoverOptions.frontier_weight"):
        CoverOptions(frontier_weight="half")


def test_the_stop_peak_counts_every_decision_or_only_the_doubted_ones_as_the_default(scene):
    from prednbv.planning.episode import EpisodeRunner
    from prednbv.planning.prednbv.oracle import FixedCompleter

    config = EpisodeConfig(max_steps=3, seed=1, surface_samples=2000, map_resolution=0.08)
    completer = FixedCompleter(scene.surface_samples(2000, seed=0))
    every, doubted = (TourPlanner(completer, TourOptions(cover=CoverOptions(peak=peak))) for peak in PEAKS)
    state = EpisodeRunner(scene, every, DepthCamera(96, 72), config).reset()
    doubted.reset(np.random.default_rng(1))
    assert every.trust == doubted.trust == 1.0
    assert every._peak_counts(state) and not doubted._peak_counts(state)  # at trust 1 the default's map is out
    every.select(state), doubted.select(state)
    assert every.consensus.most > 0 and doubted.consensus.most is None
    doubted.calibration.trust = 0.5
    assert doubted._peak_counts(state)
    with pytest.raises(ConfigError, match="CoverOptions.peak"):
        CoverOptions(peak="first")
