"""Typed experiment configs, the suite registry, the runner and the executors (local processes and Ray)."""

import subprocess
import sys

import pytest

from prednbv.errors import ConfigError, InvalidSceneConfig
from prednbv.experiments import SUITES, Experiment, PlannerConfig, SceneConfig, SensorConfig, run_suite, suite
from prednbv.experiments.config import build_options
from prednbv.planning import planner_spec
from prednbv.planning.episode import EpisodeConfig
from prednbv.planning.prednbv import PredNBVOptions


def test_an_experiment_round_trips_through_json():
    exp = Experiment(SceneConfig(object_class="rocket", size=10.0, obstacles="airport", seed=3),
                     PlannerConfig("oracle", (("release", True), ("tau", 0.8))), SensorConfig((64, 48), 70.0),
                     EpisodeConfig(max_steps=4, seed=2))
    assert exp.to_json()["planner"]["resolved"]["tau"] == 0.8  # every option the planner runs with
    assert exp.to_json()["planner"]["resolved"]["gain"] == "pixels"
    back = Experiment.from_json(exp.to_json())
    assert back == exp or back.to_json() == exp.to_json()
    assert back.planner.built_options() == PredNBVOptions.release().__class__(**{
        **PredNBVOptions.release().__dict__, "tau": 0.8})


@pytest.mark.parametrize("pairs, message", [
    ((("tau", "abc"),), "PredNBVOptions.tau must be float or none, got 'abc'"),
    ((("tau", True),), "PredNBVOptions.tau must be float or none, got True"),
    ((("hpr_points", 1000.5),), "PredNBVOptions.hpr_points must be int or none, got 1000.5"),
    ((("prediction_obstacles", "maybe"),), "prediction_obstacles must be bool, got 'maybe'"),
    ((("speed", 3),), "unknown planner option 'speed'"),
    ((("consensus.speed", 3),), "unknown planner option 'consensus.speed'; ConsensusOptions has"),
    ((("consensus", 3),), "PredNBVOptions.consensus is a layer: give true"),
    ((("tau.x", 3),), "PredNBVOptions.tau has no fields"),
])
def test_options_are_type_checked(pairs, message):
    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace(")", r"\)").replace("[", r"\[")):
        build_options("prednbv", pairs)


def test_ints_pass_for_floats_and_none_for_optionals():
    options = build_options("prednbv", (("revisit_radius", 5), ("hpr_points", None)))
    assert options.revisit_radius == 5.0 and isinstance(options.revisit_radius, float) and options.hpr_points is None


def test_layer_options_nest_and_switch_off():
    options = build_options("prednbv", (("consensus.remaining", 0), ("trust", None)))
    assert options.consensus.remaining == 0.0 and options.consensus.check_tau == 0.8 and options.trust is None
    off = build_options("prednbv", (("consensus", False), ("quiet", None)))
    assert off.consensus is None and off.quiet is None and off.map_gain is not None
    on = build_options("prednbv", (("release", True), ("quiet.captures", 3)))  # a layer off in the preset, set on
    assert on.quiet.captures == 3 and on.gain == "pixels" and on.consensus is None


def test_release_and_options_reach_the_planners_that_take_them_and_no_others():
    runs = suite("tiny").experiments(["prednbv", "basic_nbv", "frontier"], options=(("release", True),
                                                                                    ("tau", 0.9)))
    by = {e.planner.name: e.planner for e in runs}
    assert by["basic_nbv"].options == (("release", True),) and by["frontier"].options == ()
    assert by["basic_nbv"].built_options() == planner_spec("basic_nbv").preset("release")
    assert by["prednbv"].built_options().tau == 0.9
    with pytest.raises(ConfigError, match="no chosen planner \\(frontier, random\\) takes option 'tau'"):
        suite("tiny").experiments(["frontier", "random"], options=(("tau", 0.5),))
    with pytest.raises(ConfigError, match="no chosen planner .* predicts with a completer"):
        suite("tiny").experiments(["frontier"], checkpoint="x.pth")
    with pytest.raises(ConfigError, match="planner frontier predicts with no completer"):
        PlannerConfig("frontier", checkpoint="x.pth")


@pytest.mark.parametrize("kwargs, error", [
    (dict(), InvalidSceneConfig), (dict(object_class="rocket", mesh="a.obj"), InvalidSceneConfig),
    (dict(object_class="rocket", obstacles="many"), InvalidSceneConfig),
    (dict(object_class="rocket", seed=-1), ConfigError), (dict(object_class="rocket", up="w"), InvalidSceneConfig),
])
def test_bad_scenes_are_refused_at_construction(kwargs, error):
    with pytest.raises(error):
        SceneConfig(**kwargs)


def test_episode_config_refuses_a_negative_seed():
    with pytest.raises(ConfigError, match="seed must be a whole number >= 0, got -1"):
        EpisodeConfig(seed=-1)


def test_suites_expand_objects_then_seeds_then_planners():
    assert {"demo", "paper20", "real-dev", "tiny"} <= set(SUITES)
    runs = suite("tiny").experiments(["random", "frontier"], seeds=2)
    assert [(e.scene.label, e.seed, e.planner.name) for e in runs[:4]] == [
        ("rocket-0", 0, "random"), ("rocket-0", 0, "frontier"), ("rocket-0", 1, "random"), ("rocket-0", 1, "frontier")]
    assert len(suite("paper20").scenes()) == 20
    with pytest.raises(ConfigError, match="unknown suite 'paper21'"):
        suite("paper21")


def test_a_preset_runs_from_python_in_three_lines(tmp_path):
    outcome = run_suite("tiny", out=tmp_path / "tiny", planners=["random"], max_steps=1)
    assert len(outcome.records) == outcome.total == 2 and not outcome.errors
    assert "| random | 2 |" in outcome.markdown and (tmp_path / "tiny" / "planners.csv").is_file()


@pytest.mark.slow
def test_ray_gives_the_same_table_as_local_processes(tmp_path):
    """A real local Ray instance (in its own process, as a user's script would start it)."""
    pytest.importorskip("ray")
    common = ["benchmark", "--suite", "tiny", "--planners", "frontier", "oracle", "--max-steps", "1"]
    local = [sys.executable, "-m", "prednbv.cli", *common, "--jobs", "2", "--out", str(tmp_path / "local")]
    ray = [sys.executable, "-m", "prednbv.cli", *common, "--executor", "ray", "--out", str(tmp_path / "ray")]
    for argv in (local, ray):
        proc = subprocess.run(argv, capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0, proc.stderr[-2000:]
    table = (tmp_path / "local" / "table2_oracle_frontier.csv").read_text()
    assert table == (tmp_path / "ray" / "table2_oracle_frontier.csv").read_text() and "mean of 2" in table


def test_a_sensor_round_trips_through_json_and_an_old_camera_entry_reads_as_one():
    lidar = SensorConfig(kind="lidar", lidar_channels=32, lidar_fov=40.0, lidar_step=0.4, lidar_tilt=10.0,
                         range_noise=0.01, dropout=0.05, pose_error=(0.1, 1.0))
    exp = Experiment(SceneConfig(object_class="rocket"), sensor=lidar)
    assert Experiment.from_json(exp.to_json()) == exp
    assert exp.to_json()["sensor"]["pose_error"] == [0.1, 1.0] and exp.to_json()["sensor"]["kind"] == "lidar"
    assert SensorConfig.from_json({"camera": [64, 48], "fov": 70.0}) == SensorConfig((64, 48), 70.0)
    built = lidar.build()
    assert (built.channels, built.level, built.tilt_deg, built.noise.range_fraction) == (32, True, 10.0, 0.01)
    assert lidar.label == "lidar 32ch 40° 0.4° tilt 10°, noise 1%, dropout 5%, pose error 0.1 m 1°"


@pytest.mark.parametrize("kwargs, message", [
    (dict(kind="sonar"), "sensor kind must be one of camera, lidar, got 'sonar'"),
    (dict(kind="lidar", lidar_channels=0), "at least 1 channel"),
    (dict(kind="lidar", lidar_tilt=120.0), "tilt_deg"),
    (dict(dropout=1.0), "dropout"),
    (dict(range_noise=-0.1), "range_fraction"),
    (dict(pose_error=(0.1,)), "pose_error must be"),
    (dict(pose_error=(-1.0, 0.0)), "position_std"),
])
def test_bad_sensors_are_refused_in_one_line(kwargs, message):
    from prednbv.errors import PredNBVError

    with pytest.raises(PredNBVError, match=message.replace("(", r"\(").replace(")", r"\)")) as caught:
        SensorConfig(**kwargs)
    assert "\n" not in str(caught.value)


def test_sensor_suites_and_flags():
    from argparse import ArgumentParser

    from prednbv.experiments import arguments

    assert SUITES["paper20-lidar"].sensor.kind == "lidar" and SUITES["real-dev-lidar"].sensor.kind == "lidar"
    noisy = SUITES["paper20-noisy"].sensor
    assert (noisy.kind, noisy.range_noise, noisy.dropout, noisy.pose_error) == ("camera", 0.01, 0.05, (0.1, 1.0))
    assert SUITES["real-dev-noisy"].sensor == noisy and SUITES["paper20-lidar-noisy"].sensor.kind == "lidar"
    assert len(SUITES["paper20-lidar"].scenes()) == 20
    parser = ArgumentParser()
    arguments.add_sensor_arguments(parser)
    args = parser.parse_args(["--sensor", "lidar", "--lidar-channels", "32", "--pose-error", "0.1,2"])
    sensor = arguments.sensor_from_args(args, SensorConfig())
    assert (sensor.kind, sensor.lidar_channels, sensor.pose_error) == ("lidar", 32, (0.1, 2.0))
    with pytest.raises(ConfigError, match="--lidar-tilt set a LiDAR; add --sensor lidar"):
        arguments.sensor_from_args(parser.parse_args(["--lidar-tilt", "5"]), SensorConfig())
    with pytest.raises(ConfigError, match="--pose-error must be METRES,DEGREES"):
        arguments.sensor_from_args(parser.parse_args(["--pose-error", "0.1"]), SensorConfig())
