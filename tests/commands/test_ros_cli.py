"""`prednbv next-view`, `prednbv run --bag` and `prednbv replay` as the README shows them, on a small scene."""

import json

import numpy as np
from scipy.spatial.transform import Rotation

from prednbv import cli
from prednbv.geometry import look_at
from prednbv.io import write_points
from prednbv.scene.build import make_scene
from prednbv.sensors import DepthCamera


def test_next_view_from_a_cloud_file_and_a_tum_trajectory(tmp_path, capsys):
    scene = make_scene(object_class="rocket", size=10.0, seed=0, family="classic")
    pose = look_at(scene.target_center + [12.0, 0.0, 0.0], scene.target_center)
    frame = DepthCamera(48, 36).capture(scene, pose)
    write_points(tmp_path / "scan0.ply", frame.target_points)
    x, y, z, w = Rotation.from_matrix(pose[:3, :3]).as_quat()
    (tmp_path / "poses.tum").write_text("# timestamp tx ty tz qx qy qz qw\n0.0 " + " ".join(
        f"{v:.17g}" for v in [*pose[:3, 3], x, y, z, w]) + "\n")
    box = [*scene.target.bounds[0], *scene.target.bounds[1]]
    argv = ["next-view", str(tmp_path / "scan0.ply"), "--poses", str(tmp_path / "poses.tum"), "--box",
            *map(str, box), "--planner", "frontier", "--camera", "48x36", "--out", str(tmp_path / "next")]
    assert cli.main(argv) == 0
    answer = json.loads((tmp_path / "next" / "next_view.json").read_text())["answers"][0]
    assert np.shape(answer["next_view"]) == (4, 4) and not answer["stop"]
    np.testing.assert_allclose(answer["path"][0], pose[:3, 3], atol=1e-9)
    assert (tmp_path / "next" / "report.html").is_file() and "fly to" in capsys.readouterr().out


def test_a_run_bag_replays_to_the_runs_views(tmp_path, capsys):
    run = ["run", "--object", "rocket", "--size", "10", "--planner", "frontier", "--camera", "48x36",
           "--max-steps", "2", "--out", str(tmp_path / "run"), "--bag", str(tmp_path / "bag")]
    assert cli.main(run) == 0
    assert cli.main(["replay", str(tmp_path / "bag"), "--out", str(tmp_path / "replay")]) == 0
    steps = json.loads((tmp_path / "run" / "result.json").read_text())["steps"]
    answers = json.loads((tmp_path / "replay" / "replay.json").read_text())["answers"]
    assert [a["next_view"] for a in answers[:-1]] == [s["pose"] for s in steps[1:]]
    capsys.readouterr()
    assert cli.main(["replay", str(tmp_path / "bag"), "--cloud-topic", "/points", "--out", str(tmp_path / "r2")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "topic /points is absent" in err and "/prednbv/capture (PointCloud2)" in err


def test_next_view_refuses_poses_that_do_not_match_the_clouds(tmp_path, capsys):
    write_points(tmp_path / "a.ply", np.random.default_rng(0).normal(size=(50, 3)))
    (tmp_path / "poses.json").write_text(json.dumps([np.eye(4).tolist()] * 2))
    argv = ["next-view", str(tmp_path / "a.ply"), "--poses", str(tmp_path / "poses.json"), "--out",
            str(tmp_path / "o")]
    assert cli.main(argv) == 2
    assert "2 poses for 1 clouds; need one per cloud" in capsys.readouterr().err
