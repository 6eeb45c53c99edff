"""Checkpoints: the official format both ways, strict loading with named differences, safe refusal of bad files."""

import os

import numpy as np
import pytest
import torch

from prednbv.completion.checkpoint import load_pointr, read_checkpoint, save_pointr_checkpoint
from prednbv.completion.pointr import PoinTr
from prednbv.errors import CheckpointError, ConfigError

TINY = {"NAME": "PoinTr", "num_pred": 144, "num_query": 16, "knn_layer": 1, "trans_dim": 24}
OFFICIAL_KEYS = {"base_model", "optimizer", "epoch", "metrics", "best_metrics"}


class Payload:
    """A custom class: unpickling it needs code from this module."""

    def __reduce__(self):
        return (os.makedirs, ("/tmp/prednbv-pickle-ran",))


@pytest.fixture(scope="module")
def trained():
    """A tiny PoinTr after one optimiser step (non-trivial BN statistics and optimiser state)."""
    with torch.random.fork_rng():
        torch.manual_seed(0)
        model = PoinTr(trans_dim=24, num_query=16, num_pred=144)
        opt = torch.optim.AdamW(model.parameters(), lr=1e-3)
        xyz = torch.randn(2, 512, 3)
        model.train()
        coarse, fine = model(xyz)
        (coarse.square().mean() + fine.square().mean()).backward()
        opt.step()
    return model.eval(), opt, xyz[:1]


def outputs(model, xyz):
    with torch.no_grad():
        return model(xyz)


def test_save_writes_the_official_format_atomically(tmp_path, trained):
    model, opt, _ = trained
    path = save_pointr_checkpoint(tmp_path / "ckpt-last.pth", model, opt, epoch=7, metrics={"CDL1": 8.4},
                                  best_metrics={"CDL1": np.float64(8.3)})
    save_pointr_checkpoint(path, model, opt, epoch=8, extra={"step": 80})  # overwrite in place
    ckpt = torch.load(path, weights_only=True)
    assert OFFICIAL_KEYS <= set(ckpt) and ckpt["epoch"] == 8 and ckpt["config"] == TINY and ckpt["step"] == 80
    assert list(ckpt["base_model"]) == list(model.state_dict())  # no 'module.' prefix
    assert ckpt["optimizer"]["state"]  # the AdamW moments
    assert sorted(os.listdir(tmp_path)) == ["ckpt-last.pth"]  # no temporary file left behind


@pytest.mark.parametrize("wrap", ["base_model", "model", "module.base_model", "module.model", "bare"])
def test_official_layouts_reload_to_equal_outputs(tmp_path, trained, wrap):
    model, opt, xyz = trained
    state = model.state_dict()
    if wrap.startswith("module."):
        state = {f"module.{k}": v for k, v in state.items()}  # as nn.DataParallel saves
    key = wrap.removeprefix("module.")
    payload = state if key == "bare" else {key: state, "optimizer": opt.state_dict(), "epoch": 3, "metrics": {}}
    torch.save(payload, tmp_path / "official.pth")
    loaded = load_pointr(tmp_path / "official.pth", TINY)
    assert not loaded.training
    for a, b in zip(outputs(model, xyz), outputs(loaded, xyz), strict=True):
        torch.testing.assert_close(a, b, rtol=0, atol=1e-5)


def test_own_checkpoint_rebuilds_from_its_config_and_fp16_halves_size(tmp_path, trained):
    model, _, xyz = trained
    full = save_pointr_checkpoint(tmp_path / "full.pth", model)
    half = save_pointr_checkpoint(tmp_path / "half.pth", model, fp16=True)
    assert half.stat().st_size < 0.6 * full.stat().st_size
    ref = outputs(model, xyz)
    for path, tol in ((full, 1e-5), (half, 5e-2)):
        loaded = load_pointr(path)  # config from the checkpoint
        assert all(p.dtype == torch.float32 for p in loaded.parameters())
        torch.testing.assert_close(outputs(loaded, xyz)[1], ref[1], rtol=0, atol=tol)


def test_official_checkpoint_without_config_needs_one(tmp_path, trained):
    torch.save({"base_model": trained[0].state_dict()}, tmp_path / "c.pth")
    with pytest.raises(ConfigError, match="pass config="):
        load_pointr(tmp_path / "c.pth")


def test_official_checkpoint_takes_the_yaml_of_its_stem(tmp_path, trained):
    torch.save({"base_model": trained[0].state_dict()}, tmp_path / "c.pth")
    (tmp_path / "c.yaml").write_text("model:\n" + "".join(f"  {k}: {v}\n" for k, v in TINY.items()))
    torch.testing.assert_close(outputs(load_pointr(tmp_path / "c.pth"), trained[2])[1],
                               outputs(trained[0], trained[2])[1], rtol=0, atol=1e-5)


def test_no_arguments_load_the_shipped_pointr_c():
    from prednbv.completion import DEFAULT_CHECKPOINT, default_completer
    from prednbv.completion.pointr import model_config

    model = load_pointr()
    assert DEFAULT_CHECKPOINT.name == "pointr_c_small.pth" and DEFAULT_CHECKPOINT.with_suffix(".yaml").is_file()
    assert not model.training and (model.trans_dim, model.num_query) == (96, 64)
    expected = dict(load_pointr(DEFAULT_CHECKPOINT, str(DEFAULT_CHECKPOINT.with_suffix(".yaml"))).state_dict())
    for name, value in model.state_dict().items():
        torch.testing.assert_close(value, expected[name], rtol=0, atol=0)
    with torch.no_grad():
        _, fine = model(torch.rand(1, 2048, 3))
    assert fine.shape == (1, 4096 + 2048, 3) and torch.isfinite(fine).all()
    assert default_completer().description == "PoinTr-C (pointr_c_small.pth)"
    assert model_config(DEFAULT_CHECKPOINT.with_suffix(".yaml"))["num_pred"] == 4096


def test_mismatched_config_lists_keys_and_shapes(tmp_path, trained):
    path = save_pointr_checkpoint(tmp_path / "c.pth", trained[0])
    with pytest.raises(CheckpointError) as err:
        load_pointr(path, dict(TINY, num_query=32, num_pred=288))
    assert "base_model.coarse_pred.2.weight (checkpoint [48, 1024], model [96, 1024])" in str(err.value)
    assert "trans_dim=24, num_query=16" in str(err.value)  # the hint of what the checkpoint is
    state = dict(trained[0].state_dict())
    state.pop("reduce_map.bias")
    state["extra.weight"] = torch.zeros(1)
    torch.save({"base_model": state}, tmp_path / "d.pth")
    with pytest.raises(CheckpointError, match=r"missing keys: reduce_map.bias.*unexpected keys: extra.weight"):
        load_pointr(tmp_path / "d.pth", TINY)


def test_files_that_are_not_checkpoints(tmp_path):
    (tmp_path / "a.txt").write_text("not a checkpoint\n")
    np.save(tmp_path / "b.npy", np.zeros((3, 3)))
    torch.save(torch.zeros(3), tmp_path / "c.pth")
    torch.save({"weights": [1, 2]}, tmp_path / "d.pth")
    for name, message in (("a.txt", "not a PyTorch checkpoint"), ("b.npy", "not a PyTorch checkpoint"),
                          ("c.pth", "not a checkpoint dict"), ("d.pth", "expected 'base_model' or 'model'"),
                          ("missing.pth", "does not exist")):
        with pytest.raises(CheckpointError, match=message):
            load_pointr(tmp_path / name, TINY)


def test_pickled_custom_object_is_refused_without_running_it(tmp_path, trained):
    marker = "/tmp/prednbv-pickle-ran"
    if os.path.isdir(marker):
        os.rmdir(marker)
    torch.save({"base_model": trained[0].state_dict(), "extra": Payload()}, tmp_path / "evil.pth")
    with pytest.raises(CheckpointError, match="arbitrary code"):
        load_pointr(tmp_path / "evil.pth", TINY)
    assert not os.path.exists(marker)


def test_numpy_scalars_in_metrics_load_safely(tmp_path, trained):
    torch.save({"base_model": trained[0].state_dict(), "metrics": {"CDL1": np.float64(8.38)}}, tmp_path / "n.pth")
    assert float(read_checkpoint(tmp_path / "n.pth")["metrics"]["CDL1"]) == 8.38
    load_pointr(tmp_path / "n.pth", TINY)


def test_devices_this_machine_lacks_are_named_before_the_checkpoint_is_read(tmp_path):
    from prednbv.completion.checkpoint import check_device

    assert check_device("cpu") == torch.device("cpu")
    with pytest.raises(ConfigError, match="not a torch device"):
        check_device("banana")
    count = torch.cuda.device_count() if torch.cuda.is_available() else 0
    with pytest.raises(ConfigError, match="no CUDA device" if count == 0 else "CUDA device"):
        load_pointr(tmp_path / "missing.pth", map_location=f"cuda:{count}")
