"""prednbv run / benchmark / demo on tiny scenes; bad input exits 2 with one line on stderr."""

import json
import subprocess
import sys

import numpy as np
import pytest
import trimesh

from prednbv import cli

TINY = ["--size", "10", "--camera", "32x24", "--max-steps", "2"]
STEP_FIELDS = {"step", "pose", "waypoints", "path_length", "distance", "points_seen", "coverage", "index", "gain",
               "max_gain", "candidates", "reachable", "collisions", "timings"}


def test_run_writes_result_report_and_plots(tmp_path, capsys):
    out = tmp_path / "out"
    assert cli.main(["run", "--object", "rocket", "--planner", "random", *TINY, "--seed", "1", "--out", str(out)]) == 0
    result = json.loads((out / "result.json").read_text())
    for key in ("schema", "planner", "experiment", "seed", "points_seen", "coverage", "distance", "views",
                "collisions", "wall_s", "stop_reason", "completer", "object_name", "object_class", "observed_points"):
        assert key in result
    assert result["planner"] == "random" and result["seed"] == 1 and result["collisions"] == 0
    assert result["experiment"]["scene"] == dict(object_class="rocket", mesh=None, size=10.0, up="z", obstacles=0,
                                                 seed=1, family=None, name=None, category=None)
    assert result["experiment"]["sensor"]["camera"] == [32, 24] and result["object_name"] == "rocket-1"
    assert 1 <= len(result["steps"]) == result["views"] <= 3
    assert STEP_FIELDS <= set(result["steps"][0])
    assert set(result["steps"][-1]["timings"]) == {"capture", "map_update", "prediction", "scoring", "path_planning",
                                                        "acquisition"}
    assert result["steps"][-1]["distance"] == pytest.approx(result["distance"])
    assert "plotly" in (out / "report.html").read_text()[:200_000]
    for png in ("points_seen.png", "distance.png", "coverage_vs_distance.png", "predicted_vs_realised.png"):
        assert (out / png).read_bytes()[:4] == b"\x89PNG"
    assert "points seen" in capsys.readouterr().out


def test_planner_options_reach_the_planner():
    from prednbv.experiments import Experiment, PlannerConfig, SceneConfig, SensorConfig
    from prednbv.experiments.arguments import parse_planner_options
    from prednbv.experiments.runner import build

    options = parse_planner_options(["revisit_radius=5", "gain=pixels"], release=False)
    assert options == (("revisit_radius", 5), ("gain", "pixels"))
    scene = SceneConfig(object_class="rocket", size=10.0)
    setup = build(Experiment(scene, PlannerConfig("oracle", options), SensorConfig((8, 6))))
    assert setup.planner.options.revisit_radius == 5.0 and setup.planner.options.gain == "pixels"
    release = build(Experiment(scene, PlannerConfig("observed", (("release", True),))))
    assert release.planner.options.cost == "straight" and release.planner.options.threshold == "release"


def test_look_ahead_reaches_the_episode_and_its_record_only_when_asked(tmp_path):
    argv = ["run", "--object", "rocket", "--planner", "random", *TINY, "--max-steps", "1", "--seed", "1"]
    for flags, field in (([], None), (["--look-ahead"], True)):
        out = tmp_path / str(len(flags))
        assert cli.main([*argv, *flags, "--out", str(out)]) == 0
        result = json.loads((out / "result.json").read_text())
        assert result["experiment"]["episode"].get("look_ahead") == field  # records before it stay as they were


def test_run_on_a_mesh_file_with_the_observed_fallback(tmp_path, capsys):
    mesh = tmp_path / "box.obj"
    trimesh.creation.box(extents=(2, 3, 4)).export(mesh)
    out = tmp_path / "out"
    assert cli.main(["run", "--mesh", str(mesh), "--planner", "prednbv", "--up", "y", *TINY,
                     "--checkpoint", str(tmp_path / "none.pth"), "--out", str(out)]) == 2
    assert "none.pth: no such checkpoint" in capsys.readouterr().err
    assert cli.main(["run", "--mesh", str(mesh), "--planner", "observed", *TINY, "--out", str(out)]) == 0
    assert json.loads((out / "result.json").read_text())["experiment"]["scene"]["mesh"] == str(mesh)


@pytest.mark.parametrize("argv, message", [
    (["--mesh", "missing.obj"], "missing.obj: no such file"),
    (["--object", "blimp"], "unknown object class 'blimp'"),
    (["--object", "rocket", "--planner", "astar"], "unknown planner 'astar'"),
    (["--object", "rocket", "--camera", "big"], "--camera must be WIDTHxHEIGHT"),
    (["--object", "rocket", "--max-steps", "-1"], "--max-steps must be >= 0"),
    (["--object", "rocket", "--obstacles", "many"], "--obstacles must be a number"),
    (["--object", "rocket", "--size", "-3"], "size must be a positive"),
    (["--object", "rocket", "--option", "speed=3"], "unknown planner option 'speed'"),
    (["--object", "rocket", "--option", "tau"], "--option must be KEY=VALUE"),
    (["--object", "rocket", "--option", "tau=2"], "tau must be in (0, 1]"),
    (["--object", "rocket", "--option", "tau=abc"], "PredNBVOptions.tau must be float or none, got 'abc'"),
    (["--object", "rocket", "--option", "tau=true"], "PredNBVOptions.tau must be float or none, got True"),
    (["--object", "rocket", "--option", "tau=[1]"], "PredNBVOptions.tau must be float or none, got [1]"),
    (["--object", "rocket", "--option", "hpr_exponent=abc"], "PredNBVOptions.hpr_exponent must be float"),
    (["--object", "rocket", "--option", 'revisit_radius="5"'], "revisit_radius must be float or none, got '5'"),
    (["--object", "rocket", "--option", "hpr_points=1000.5"], "hpr_points must be int or none, got 1000.5"),
    (["--object", "rocket", "--option", "prediction_obstacles=maybe"],
     "PredNBVOptions.prediction_obstacles must be bool, got 'maybe'"),
    (["--object", "rocket", "--planner", "frontier", "--option", "tau=0.5"], "planner frontier takes no options"),
    (["--object", "rocket", "--seed", "-1"], "--seed must be a non-negative integer, got -1"),
    (["--object", "rocket", "--family", "zeppelin"], "unknown family 'zeppelin' of object class 'rocket'"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, argv, message):
    assert cli.main(["run", *argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err and err.startswith("prednbv run: error:")


@pytest.mark.parametrize("command", [["run", "--object", "rocket"], ["benchmark", "--suite", "tiny"], ["demo"]])
@pytest.mark.parametrize("where, message", [("file", "is an existing file, not a folder"),
                                            ("under_file", "is a file, so no folder can be made there")])
def test_an_unusable_out_is_refused_before_any_work(tmp_path, capsys, command, where, message):
    (tmp_path / "file").write_text("keep me")
    out = tmp_path / "file" if where == "file" else tmp_path / "file" / "sub"
    assert cli.main([*command, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err and (tmp_path / "file").read_text() == "keep me"


@pytest.mark.parametrize("argv, message", [
    (["--jobs", "0"], "--jobs must be a whole number from 1 to 1_024"),
    (["--seeds", "0"], "--seeds must be a whole number from 1 to 1_000"),
    (["--address", "auto"], "--address needs --executor ray"), (["--max-steps", "-2"], "--max-steps must be >= 0"),
    (["--planners", "astar"], "unknown planner 'astar'"), (["--option", "tau=abc"], "tau must be float or none"),
])
def test_bad_benchmark_input_is_one_line_and_exit_2(tmp_path, capsys, argv, message):
    assert cli.main(["benchmark", "--suite", "tiny", *argv, "--out", str(tmp_path / "b")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err and err.startswith("prednbv benchmark: error:")


@pytest.mark.parametrize("argv", [["--object", "rocket"], ["--object", "a", "--mesh", "b", "--out", "o"],
                                  ["--object", "rocket", "--seed", "x", "--out", "o"]])
def test_bad_options_are_one_line_and_exit_2(capsys, argv):
    with pytest.raises(SystemExit) as exit_:
        cli.main(["run", *argv])
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and err.count("\n") == 1 and err.startswith("prednbv run: error:")


def test_the_installed_command_reports_errors_in_one_line(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "prednbv.cli", "run", "--object", "blimp", "--out", str(tmp_path)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "blimp" in proc.stderr


def test_benchmark_tiny_suite_resumes(tmp_path, capsys):
    out = tmp_path / "bench"
    argv = ["benchmark", "--suite", "tiny", "--planners", "prednbv", "frontier", "oracle", "--out", str(out)]
    assert cli.main(argv) == 0
    episodes = sorted((out / "episodes").rglob("*.json"))
    assert [p.relative_to(out / "episodes").as_posix() for p in episodes] == [
        f"{model}/{planner}-s0.json" for model in ("rocket-0", "tower-1") for planner in ("frontier", "oracle",
                                                                                         "prednbv")]
    table = (out / "table2_frontier.md").read_text()  # table2.md is vs basic_nbv (the paper's), not run here
    assert "| rocket | rocket-0 |" in table and "| **all** | mean of 2 |" in table
    assert "Points seen Pred-NBV with the true surface" in (out / "table2_oracle_frontier.md").read_text()
    assert (out / "table2_frontier.csv").read_text().startswith("object_class,object_name,ours,baseline,improvement")
    assert (out / "equal_flight.md").is_file() and (out / "coverage_vs_distance.png").is_file()
    assert (out / "curves" / "tower-1.png").is_file() and "views to 90%" in (out / "planners.md").read_text()
    stamps = [p.stat().st_mtime_ns for p in episodes]
    capsys.readouterr()
    assert cli.main(argv) == 0  # resumes: nothing left to run, the tables are rebuilt from the saved episodes
    assert [p.stat().st_mtime_ns for p in episodes] == stamps
    assert "6/6 episodes done" in capsys.readouterr().out
    assert cli.main([*argv, "--max-steps", "1"]) == 2  # other settings: refused, not silently reused
    assert "max_steps: 2 saved, 1 asked for" in capsys.readouterr().err
    assert cli.main([*argv, "--camera", "16x12"]) == 2
    assert "camera: [32, 24] saved, [16, 12] asked for" in capsys.readouterr().err
    assert cli.main([*argv, "--sensor", "lidar"]) == 2  # another sensor, noise or pose error: refused too
    assert "kind: 'camera' saved, 'lidar' asked for" in capsys.readouterr().err
    assert cli.main([*argv, "--pose-error", "0.1,1"]) == 2
    assert "pose_error: [0.0, 0.0] saved, [0.1, 1.0] asked for" in capsys.readouterr().err
    episodes[0].write_text(episodes[0].read_text()[:100])  # truncated (killed while writing): run again
    assert cli.main(argv) == 0
    assert "running that episode again" in capsys.readouterr().err and episodes[0].stat().st_mtime_ns != stamps[0]


def test_benchmark_parallel_jobs_and_bad_suite(tmp_path, capsys):
    out = tmp_path / "bench"
    assert cli.main(["benchmark", "--suite", "tiny", "--planners", "random", "--jobs", "2", "--out", str(out)]) == 0
    assert len(list((out / "episodes").rglob("random-s0.json"))) == 2
    assert cli.main(["benchmark", "--suite", "paper21", "--out", str(out)]) == 2
    assert "unknown suite 'paper21'" in capsys.readouterr().err


def test_demo_small(tmp_path, capsys):
    out = tmp_path / "demo"
    assert cli.main(["demo", "--out", str(out), "--size", "10", "--camera", "32x24", "--max-steps", "1"]) == 0
    printed = capsys.readouterr().out
    assert "| prednbv |" in printed and "| frontier |" in printed and str(out / "prednbv" / "report.html") in printed
    assert "| prednbv-paper |" in printed and "| prednbv-tour |" in printed and "prednbv-tour vs frontier:" in printed
    assert "Coverage at equal flight:" in printed
    assert (out / "frontier" / "result.json").is_file() and (out / "coverage_vs_distance.png").is_file()
    assert "tour (view 1)" in (out / "prednbv-tour" / "report.html").read_text()


def hand_episode(planner, distances, coverages, seen):
    from prednbv.planning.episode import EpisodeRecord, StepRecord

    steps = [StepRecord(k, np.eye(4), np.zeros((2, 3)), 0.0, d, n, 0, c, None, None, None, 0, 0, 0, {}, 0.0)
             for k, (d, c, n) in enumerate(zip(distances, coverages, seen, strict=True))]
    return EpisodeRecord(planner, "plane", 0, points_seen=seen[-1], coverage=coverages[-1], distance=distances[-1],
                         views=len(steps), steps=steps)


def test_demo_summary_says_coverage_distance_and_coverage_at_equal_flight():
    from prednbv.commands.demo import summary

    text = summary([hand_episode("prednbv-tour", [0, 50, 250], [0.5, 0.9, 0.95], [100, 900, 1000]),
                    hand_episode("frontier", [0, 100, 1000], [0.5, 0.7, 0.958], [100, 700, 1100])])
    lines = text.splitlines()
    assert lines[0].startswith("| planner | coverage | distance [m] | coverage at 250.0 m |")
    assert lines[2].startswith("| prednbv-tour | 0.950 | 250.0 | 0.950 | 1000 | 3 | 0 |")
    assert lines[3].startswith("| frontier | 0.958 | 1000.0 | 0.700 | 1100 | 3 | 0 |")
    assert "after 250.0 m, the shortest flight (prednbv-tour's)" in lines[5]
    assert lines[6] == ("prednbv-tour vs frontier: coverage 0.950 vs 0.958 after 250 vs 1000 m (25 % of its flight); "
                        "at 250 m flown 0.950 vs 0.700; points seen -9.1 %")


def test_benchmark_on_a_mesh_folder(tmp_path):
    (tmp_path / "meshes" / "boxes").mkdir(parents=True)
    trimesh.creation.box(extents=(2, 3, 4)).export(tmp_path / "meshes" / "boxes" / "b1.obj")
    out = tmp_path / "bench"
    assert cli.main(["benchmark", "--meshes", str(tmp_path / "meshes"), "--planners", "random", "--camera", "32x24",
                     "--max-steps", "1", "--size", "10", "--out", str(out)]) == 0
    record = json.loads((out / "episodes" / "boxes_b1" / "random-s0.json").read_text())
    assert record["object_class"] == "boxes" and record["object_name"] == "boxes_b1"
    assert "| random | 1 |" in (out / "planners.md").read_text()


def test_default_completer_loads_a_checkpoint_and_its_yaml(tmp_path):
    import numpy as np
    import yaml

    import prednbv.training.config  # noqa: F401  (registers the pointr_tiny variant)
    from prednbv.completion import build_pointr, save_pointr_checkpoint
    from prednbv.completion.shipped import default_completer

    model = build_pointr("pointr_tiny", seed=0)
    path = save_pointr_checkpoint(tmp_path / "tiny.pth", model, config=dict(model.config))
    (tmp_path / "tiny.yaml").write_text(yaml.safe_dump({"input": {"n_points": 512}}))
    choice = default_completer(path)
    assert choice.description == "PoinTr (tiny.pth)" and choice.completer.num_input == 512
    cloud = np.random.default_rng(0).normal(size=(300, 3)) + [10.0, 0, 0]
    predicted = choice.completer.complete(cloud)
    assert predicted.shape == (256 + 512, 3) and np.isfinite(predicted).all()


def test_default_completer_falls_back_with_one_warning(tmp_path, monkeypatch):
    from prednbv.completion import shipped as _completer
    from prednbv.completion.base import IdentityCompleter

    monkeypatch.setattr(_completer, "DEFAULT_CHECKPOINT", tmp_path / "absent.pth")
    warnings = []
    choice = _completer.default_completer(warn=warnings.append)
    assert isinstance(choice.completer, IdentityCompleter) and choice.description.startswith("observed cloud")
    assert len(warnings) == 1 and "absent.pth" in warnings[0] and "\n" not in warnings[0]
