"""Training: a two-step CPU run, exact resume, checkpoints that load_pointr reads, the official schedules."""

import csv

import pytest
import torch

from prednbv.cli import main
from prednbv.completion import build_pointr, load_pointr
from prednbv.completion.checkpoint import read_checkpoint, save_pointr_checkpoint
from prednbv.errors import ConfigError
from prednbv.training.config import load_config, preset
from prednbv.training.train import bn_momentum, lr_factor, param_groups, train


@pytest.fixture
def cfg(tiny_pcn, tmp_path):
    return preset("tiny", data_root=str(tiny_pcn), out_dir=str(tmp_path / "run"),
                  partial_dirs=("partial", "partial_lidar"))


def _losses(run_dir):
    with open(run_dir / "train_log.csv") as fh:
        return {int(r["step"]): (r["loss_coarse_x1000"], r["loss_fine_x1000"]) for r in csv.DictReader(fh)}


def test_two_step_run_finishes_and_reloads(cfg):
    result = train(cfg)
    assert result.step == 2 and torch.isfinite(torch.tensor(result.last_loss))
    ckpt = read_checkpoint(result.out_dir / "ckpt-last.pth")
    assert ckpt["step"] == 2 and set(ckpt) >= {"base_model", "optimizer", "epoch", "metrics", "best_metrics"}
    assert not any(k.startswith("module.") for k in ckpt["base_model"])
    model = load_pointr(result.out_dir / "ckpt-last.pth")
    assert not model.training and model.num_query == 16
    _, fine = model(torch.rand(1, 512, 3))
    assert fine.shape == (1, 256 + 512, 3) and torch.isfinite(fine).all()
    assert sorted(_losses(result.out_dir)) == [1, 2]


def test_two_step_run_on_the_shapenet55_layout(tmp_path, shapenet_tree):
    split, pc = shapenet_tree(tmp_path)
    cfg = preset("tiny", dataset="shapenet55", data_root=str(split), shapenet_pc_path=str(pc), val_split="test",
                 val_every=2, out_dir=str(tmp_path / "run"))
    result = train(cfg)
    assert result.step == 2 and torch.isfinite(torch.tensor(result.last_loss))
    _, fine = load_pointr(result.out_dir / "ckpt-last.pth")(torch.rand(1, 2048, 3))
    assert fine.shape == (1, 256 + 2048, 3)
    with open(result.out_dir / "val_log.csv") as fh:
        assert [r["step"] for r in csv.DictReader(fh)] == ["2"]


def test_resume_continues_exactly(cfg, tmp_path):
    straight = train(preset("tiny", **{**cfg.to_dict(), "steps": 3, "out_dir": str(tmp_path / "a")}))
    first = preset("tiny", **{**cfg.to_dict(), "steps": 1, "out_dir": str(tmp_path / "b")})
    assert train(first).step == 1
    resumed = train(preset("tiny", **{**first.to_dict(), "steps": 3}), resume=True)
    assert resumed.step == 3
    assert _losses(straight.out_dir) == _losses(resumed.out_dir)  # step 2 mid-epoch, step 3 in the next epoch
    a = read_checkpoint(straight.out_dir / "ckpt-last.pth")["base_model"]
    b = read_checkpoint(resumed.out_dir / "ckpt-last.pth")["base_model"]
    assert all(torch.equal(a[k], b[k]) for k in a)


def test_curriculum_run_validates_perturbed(cfg):
    run = preset("tiny", **{**cfg.to_dict(), "curriculum": True, "input_frame": "partial", "sampling": "upsample",
                            "stage_steps": 1, "val_every": 2})
    result = train(run)
    with open(result.out_dir / "val_log.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["perturbed"] for r in rows] == ["0", "1"]
    assert 0.0 <= float(rows[1]["F-Score"]) <= 1.0
    stages = [r["stage"] for r in csv.DictReader(open(result.out_dir / "train_log.csv"))]
    assert stages == ["0", "1"]
    assert (result.out_dir / "ckpt-best.pth").is_file()


def test_fine_tune_starts_from_the_init_checkpoint(cfg, tmp_path):
    init = build_pointr("pointr_tiny", seed=123)  # not the run's own seed: ignoring the file gives other weights
    save_pointr_checkpoint(tmp_path / "init.pth", init)
    tuned = train(preset("tiny", **{**cfg.to_dict(), "steps": 1, "lr": 1e-12, "out_dir": str(tmp_path / "ft"),
                                    "init_checkpoint": str(tmp_path / "init.pth")}))
    assert tuned.step == 1
    weights = dict(load_pointr(tuned.out_dir / "ckpt-last.pth").named_parameters())
    fresh = dict(build_pointr("pointr_tiny", seed=cfg.seed).named_parameters())
    for name, value in init.named_parameters():  # one step at lr 1e-12 moves no weight measurably
        torch.testing.assert_close(weights[name], value, atol=1e-7, rtol=0)
    assert not all(torch.allclose(fresh[name], value) for name, value in init.named_parameters())


def test_official_schedules():
    assert lr_factor(0) == 1.0 and lr_factor(21) == pytest.approx(0.9) and lr_factor(10**4) == 0.02
    assert bn_momentum(0) == 0.9 and bn_momentum(21) == pytest.approx(0.45) and bn_momentum(10**4) == 0.01
    net = torch.nn.Sequential(torch.nn.Linear(3, 4), torch.nn.BatchNorm1d(4))
    no_decay, decay = param_groups(net, 5e-4)
    assert no_decay["weight_decay"] == 0 and len(no_decay["params"]) == 3  # linear bias, BN weight and bias
    assert decay["weight_decay"] == 5e-4 and len(decay["params"]) == 1


def test_config_errors(tmp_path):
    with pytest.raises(ConfigError, match="unknown training preset"):
        preset("nope")
    with pytest.raises(ConfigError, match="unknown training config field"):
        preset("tiny", stepz=3)
    with pytest.raises(ConfigError, match="PoinTr variant|registered"):
        preset("tiny", model="pointr_huge")
    yml = tmp_path / "c.yaml"
    yml.write_text("preset: tiny\nsteps: 7\npartial_dirs: [partial]\n")
    assert load_config(str(yml)).steps == 7 and load_config(str(yml)).partial_dirs == ("partial",)


def test_cli_train(cfg, capsys):
    assert main(["train", "--config", "tiny", "--data", cfg.data_root, "--out", cfg.out_dir, "--set", "steps=1"]) == 0
    assert "step 1" in capsys.readouterr().out
    assert main(["train", "--config", "tiny", "--data", cfg.data_root, "--set", "model=nope"]) == 2


def test_more_steps_per_epoch_than_batches_is_refused_not_an_endless_loop(cfg):
    import dataclasses

    with pytest.raises(ConfigError, match="steps_per_epoch 1000 exceeds"):
        train(dataclasses.replace(cfg, steps_per_epoch=1000))


def test_recalibrated_batchnorm_makes_eval_mode_match_the_batch_statistics():
    from prednbv.training.validation import batchnorm_layers, recalibrate_batchnorm

    model = build_pointr("pointr_tiny", seed=0)
    for m in batchnorm_layers(model):  # stale statistics, as a small momentum leaves them
        m.running_mean.fill_(3.0)
        m.running_var.fill_(0.01)
    batch = torch.rand(4, 512, 3, generator=torch.Generator().manual_seed(0)) - 0.5
    with torch.no_grad():
        train_fine = model.train()(batch)[1]
        stale = model.eval()(batch)[1]
        recalibrate_batchnorm(model, [batch])
        assert not model.training and all(m.momentum == 0.1 for m in batchnorm_layers(model))
        fine = model(batch)[1]
    stale_gap, gap = (float((f - train_fine).abs().mean()) for f in (stale, fine))
    assert gap < 0.05 * stale_gap and gap < 1e-2


def test_a_validated_run_recalibrates_batchnorm(cfg):
    import dataclasses

    result = train(dataclasses.replace(cfg, val_every=1, bn_recalibration_batches=1))
    assert result.step == 2 and result.metrics
