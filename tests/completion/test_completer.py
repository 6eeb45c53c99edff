"""PoinTrCompleter (normalise, resample, run, denormalise), the torch-free Completer interface and the CLI."""

import subprocess
import sys

import numpy as np
import pytest
import torch

from prednbv.cli import main
from prednbv.completion import Completer, IdentityCompleter, PoinTrCompleter, save_pointr_checkpoint
from prednbv.completion.completer import normalise, resample
from prednbv.completion.pointr import PoinTr
from prednbv.errors import ConfigError, InvalidPointCloud
from prednbv.io import read_points, write_points


@pytest.fixture(scope="module")
def completer():
    with torch.random.fork_rng():
        torch.manual_seed(0)
        model = PoinTr(trans_dim=24, num_query=16, num_pred=144)
    return PoinTrCompleter(model, num_input=512)


@pytest.fixture(scope="module")
def cloud():
    rng = np.random.default_rng(5)
    pts = rng.normal(size=(700, 3)) * [1.0, 0.5, 0.25]
    return pts + [10.0, -3.0, 2.0]


def test_output_is_in_the_world_frame_and_ends_with_the_input(completer, cloud):
    out = completer.complete(cloud)
    assert out.shape == (144 + 512, 3) and out.dtype == np.float64
    tail = out[144:]  # the 512 resampled input points, mapped back to the world
    dist = np.linalg.norm(tail[:, None] - cloud[None], axis=-1).min(1)
    assert dist.max() < 1e-5


def test_similarity_equivariance(completer, cloud):
    base = completer.complete(cloud)
    moved = completer.complete(cloud * 4.0 + [100.0, 50.0, -20.0])
    np.testing.assert_allclose(moved, base * 4.0 + [100.0, 50.0, -20.0], atol=1e-4 * 4)


def test_batch_equals_single(completer, cloud):
    other = cloud[:300] * 2.0
    batch = completer.complete_batch([cloud, other])
    np.testing.assert_allclose(batch[0], completer.complete(cloud), atol=1e-5)
    np.testing.assert_allclose(batch[1], completer.complete(other), atol=1e-5)


def test_resample_down_by_fps_and_up_by_tiling(cloud):
    model_pts, norm = normalise(cloud)
    assert np.linalg.norm(model_pts, axis=1).max() == pytest.approx(1.0)
    np.testing.assert_allclose(norm.to_world(model_pts), cloud)
    down = resample(model_pts, 512)
    assert down.shape == (512, 3) and len(np.unique(down, axis=0)) == 512
    np.testing.assert_array_equal(down[0], model_pts[0].astype(np.float32))  # FPS starts at index 0
    up = resample(model_pts[:200], 512)
    np.testing.assert_array_equal(up[:200], up[200:400])
    np.testing.assert_array_equal(up[400:], model_pts[:112].astype(np.float32))


@pytest.mark.parametrize("points,message", [
    (np.zeros((0, 3)), "empty"),
    (np.array([[0.0, np.nan, 1.0], [1.0, 2.0, 3.0]]), "NaN or inf"),
    (np.array([[0.0, np.inf, 1.0], [1.0, 2.0, 3.0]]), "NaN or inf"),
    (np.zeros((10, 2)), "shape"),
    (np.ones((5, 3)), "coincide"),
])
def test_bad_input_is_refused(completer, points, message):
    with pytest.raises(InvalidPointCloud, match=message):
        completer.complete(points)


def test_too_few_model_inputs_is_a_config_error(completer):
    with pytest.raises(ConfigError, match="from 512 to 16_384"):
        PoinTrCompleter(completer.model, num_input=100)


def test_a_completer_needs_a_module():
    with pytest.raises(ConfigError, match="needs a torch.nn.Module .* got NoneType"):
        PoinTrCompleter(None)


@pytest.mark.parametrize("kwargs,message", [({"rotations": 0}, "rotations"), ({"agreement_radius": -0.1}, "radius")])
def test_bad_rotation_options_are_config_errors(completer, kwargs, message):
    with pytest.raises(ConfigError, match=message):
        PoinTrCompleter(completer.model, num_input=512, **kwargs)


def test_complete_many_rotations(completer, cloud):
    turned = PoinTrCompleter(completer.model, num_input=512, rotations=4)
    many = turned.complete_many(cloud)
    assert len(many.clouds) == 4 and all(c.shape == (144 + 512, 3) and c.dtype == np.float64 for c in many.clouds)
    assert many.agreement.shape == (656,) and ((many.agreement >= 0) & (many.agreement <= 1)).all()
    np.testing.assert_allclose(many.cloud, completer.complete(cloud), atol=1e-5)  # the unturned one, batched
    np.testing.assert_array_equal(turned.complete(cloud), completer.complete(cloud))  # complete() unchanged
    for back in many.clouds[1:]:  # the resampled input (the tail of fine) turns back onto the observed cloud
        assert np.linalg.norm(back[144:, None] - cloud[None], axis=-1).min(1).max() < 1e-4
    again = turned.complete_many(cloud)
    assert all(np.array_equal(a, b) for a, b in zip(many.clouds, again.clouds, strict=True))
    np.testing.assert_array_equal(many.agreement, again.agreement)
    single = completer.complete_many(cloud)  # rotations=1: one prediction that agrees with itself
    assert len(single.clouds) == 1 and (single.agreement == 1).all()


def test_completer_interface_does_not_import_torch():
    code = ("import sys; from prednbv.completion.base import Completer; from prednbv.completion import Completer; "
            "assert 'torch' not in sys.modules, 'torch imported'")
    subprocess.run([sys.executable, "-c", code], check=True)
    assert issubclass(PoinTrCompleter, Completer)
    pts = np.arange(6.0).reshape(2, 3)
    np.testing.assert_array_equal(IdentityCompleter().complete(pts), pts)


def test_cli_complete_writes_prediction_and_html(tmp_path, completer, cloud, capsys):
    ckpt = save_pointr_checkpoint(tmp_path / "tiny.pth", completer.model)
    write_points(tmp_path / "in.npy", cloud)
    args = ["complete", "--checkpoint", str(ckpt), str(tmp_path / "in.npy"), "-o", str(tmp_path / "out.ply"),
            "--html", str(tmp_path / "view.html"), "--num-input", "512"]
    assert main(args) == 0
    np.testing.assert_allclose(read_points(tmp_path / "out.ply"), completer.complete(cloud), atol=1e-4)
    html = (tmp_path / "view.html").read_text()
    assert "plotly" in html and "prediction" in html and "input" in html
    assert main(["complete", "--checkpoint", str(tmp_path / "in.npy"), str(tmp_path / "in.npy"),
                 "-o", str(tmp_path / "x.ply")]) == 2
    assert "not a PyTorch checkpoint" in capsys.readouterr().err
    assert main(args[:1] + ["--config", "pointr_small"] + args[1:]) == 2  # checkpoint of another config
    assert "shape mismatches" in capsys.readouterr().err
