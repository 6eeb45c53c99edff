"""What a training run writes in its folder: config.yaml, the train and validation CSV logs, and the checkpoints it
resumes from."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

import torch
from torch import nn

from prednbv.completion.checkpoint import unwrap_model
from prednbv.errors import CheckpointError
from prednbv.training.config import TrainConfig


def save_training_checkpoint(path: Path, model: nn.Module, optimizer, scheduler, step: int, epoch: int,
                             metrics: dict, best_metrics: dict, cfg: TrainConfig) -> Path:
    """The official checkpoint dict plus what an exact resume needs, written to a temp file and renamed.

    Keys: official ``base_model`` (no ``module.`` prefix), ``optimizer``, ``epoch``, ``metrics``, ``best_metrics``;
    the completion package's ``config`` (official model keys); ours ``scheduler``, ``step``, ``train_config``,
    ``torch_rng``. :func:`prednbv.completion.load_pointr` and the official ``builder.load_model`` read it.
    """
    from prednbv.completion.checkpoint import save_pointr_checkpoint

    extra = {"scheduler": scheduler.state_dict(), "step": int(step), "train_config": cfg.to_dict(),
             "torch_rng": torch.get_rng_state()}
    return save_pointr_checkpoint(path, model, optimizer, epoch, metrics, best_metrics, extra=extra)


def restore(path: Path, model: nn.Module, optimizer, scheduler) -> tuple[int, dict]:
    """Load a training checkpoint into model/optimizer/scheduler; returns (step, best_metrics)."""
    from prednbv.completion.checkpoint import read_checkpoint
    from prednbv.completion.pointr import checkpoint_filter_fn

    ckpt = read_checkpoint(path)
    missing = [k for k in ("optimizer", "scheduler", "step") if k not in ckpt]
    if missing:
        raise CheckpointError(f"{path}: cannot resume, the checkpoint lacks {missing} (not written by prednbv train)")
    unwrap_model(model).load_state_dict(checkpoint_filter_fn(ckpt), strict=True)
    optimizer.load_state_dict(ckpt["optimizer"])
    scheduler.load_state_dict(ckpt["scheduler"])
    if "torch_rng" in ckpt:
        torch.set_rng_state(ckpt["torch_rng"])
    return int(ckpt["step"]), dict(ckpt.get("best_metrics") or {})


TRAIN_COLUMNS = ("step", "epoch", "stage", "max_rotation_deg", "max_translation", "lr", "loss_coarse_x1000",
                 "loss_fine_x1000", "step_seconds", "samples_per_second")


VAL_COLUMNS = ("step", "perturbed", "F-Score", "CDL1", "CDL2")


class CsvLog:
    """Append-only CSV with a header; rows at or after ``resume_step`` are dropped on reopen (exact resume)."""

    def __init__(self, path: Path, columns: tuple[str, ...], resume_step: int | None = None):
        self.path, self.columns = path, columns
        rows = []
        if resume_step is not None and path.is_file():
            with open(path, newline="") as fh:
                rows = [r for r in csv.DictReader(fh) if int(r["step"]) <= resume_step]
        with open(path, "w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=columns)
            writer.writeheader()
            writer.writerows(rows)

    def write(self, row: dict[str, Any]) -> None:
        with open(self.path, "a", newline="") as fh:
            csv.DictWriter(fh, fieldnames=self.columns).writerow(
                {k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})


def write_config(cfg: TrainConfig, out: Path) -> None:
    import yaml

    data = {k: (list(v) if isinstance(v, tuple) else v) for k, v in cfg.to_dict().items()}
    data["stages"] = [list(s) for s in cfg.stages]
    (out / "config.yaml").write_text(yaml.safe_dump(data, sort_keys=False))
