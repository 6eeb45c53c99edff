import numpy as np

from prednbv.cli import main
from prednbv.io import read_points


def test_complete_uses_the_shipped_pointr_c_without_a_checkpoint(tmp_path, capsys):
    partial = tmp_path / "partial.xyz"
    np.savetxt(partial, np.random.default_rng(0).normal(size=(600, 3)) * [4.0, 1.0, 1.0])
    assert main(["complete", str(partial), "-o", str(tmp_path / "out.ply"), "--num-input", "512"]) == 0
    assert len(read_points(tmp_path / "out.ply")) == 4096 + 512  # pointr_c_small's 4096 fine points + the input
    assert "completed 600 points -> 4608 points" in capsys.readouterr().out
