import numpy as np

from prednbv.cli import main
from prednbv.io import read_points


def test_complete_uses_the_shipped_pointr_c_without_a_checkpoint(tmp_path, capsys):
    partial = tmp_path / "partial.xyz"
    np.savetxt(partial, np.random.default_rng(0).normal(size=(600, 3)) * [4.0, 1.0, 1.0])
    assert main(["complete", str(partial), "-o", str(tmp_path / "out.ply"), "--num-input", "512"]) == 0
    assert len(read_points(tmp_path / "out.ply")) == 4096 + 512  # pointr_c_small's 4096 fine points + the input
    assert "completed 600 points -> 4608 points" in capsys.readouterr().out


def test_complete_by_name_with_the_symmetry_completer(tmp_path, capsys):
    angle = np.random.default_rng(0).uniform(0, np.pi, 800)  # half a cylinder of radius 1, seen from one side
    z = np.random.default_rng(1).uniform(0, 2, 800)
    partial = tmp_path / "half_cylinder.xyz"
    np.savetxt(partial, np.stack([np.cos(angle), np.sin(angle), z], axis=1))
    assert main(["complete", "--completer", "symmetry", str(partial), "-o", str(tmp_path / "out.ply")]) == 0
    out = read_points(tmp_path / "out.ply")
    assert len(out) == 4096 and (out[:, 1] < -0.5).mean() > 0.2  # the unseen half is predicted
    assert "completed 800 points -> 4096 points" in capsys.readouterr().out


def test_a_checkpoint_with_a_completer_that_reads_none_is_refused(tmp_path, capsys):
    partial = tmp_path / "p.xyz"
    np.savetxt(partial, np.random.default_rng(0).normal(size=(50, 3)))
    assert main(["complete", "--completer", "symmetry", "--checkpoint", str(partial), str(partial), "-o",
                 str(tmp_path / "out.ply")]) != 0
    assert "needs no checkpoint" in capsys.readouterr().err
