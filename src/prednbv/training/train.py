"""Training PoinTr and PoinTr-C: the official recipe, step-based, exactly resumable, DDP-ready.

The recipe (official ``tools/runner.py`` + ``builder.py``): AdamW with weight decay except on 1-D parameters and
biases; ``LambdaLR`` factor ``max(lr_decay ** (epoch / 21), 0.02)``; BatchNorm momentum
``max(0.9 * 0.5 ** (epoch / 21), 0.01)``; gradient-norm clip 10; loss ``CDL1(coarse, gt) + CDL1(fine, gt)``.
Here the schedules are pure functions of the step (``epoch = step // steps_per_epoch``).

Exact resume: the sample order is ``DistributedSampler(seed).set_epoch(epoch)`` and the run position is the
step, so a resumed run skips the batches already used in the current epoch; every random draw comes from
generators seeded by ``(seed, epoch, index)`` (samples) or ``(seed, step, rank)`` (perturbations, loss subsets).
A checkpoint holds model, optimizer, scheduler, step and torch RNG state; ``ckpt-last.pth`` is replaced atomically.

Distributed: under ``torchrun --nproc_per_node N`` (env ``WORLD_SIZE > 1``) the model is wrapped in
DistributedDataParallel on the gloo backend (CPU) or nccl (CUDA); rank 0 alone validates and writes files.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any, NamedTuple

import torch
from torch import nn

from prednbv.errors import ConfigError
from prednbv.training.batches import build_datasets, epoch_batches, model_input, step_generator, subsample
from prednbv.training.config import TrainConfig
from prednbv.training.distributed import Dist, StopRequest, init_distributed, mean_over_ranks, past_deadline
from prednbv.training.run_files import (
    TRAIN_COLUMNS,
    VAL_COLUMNS,
    CsvLog,
    restore,
    save_training_checkpoint,
    write_config,
)
from prednbv.training.validation import validate_and_keep_best

__all__ = ["train", "lr_factor", "bn_momentum", "param_groups", "TrainResult"]


# ------------------------------------------------------------------------------------------------------------------
# Schedules (pure functions)
# ------------------------------------------------------------------------------------------------------------------


def lr_factor(epoch: int, decay: float = 0.9, decay_epochs: float = 21.0, floor: float = 0.02) -> float:
    """Official LambdaLR factor ``max(decay ** (epoch / decay_epochs), floor)``."""
    return max(decay ** (epoch / decay_epochs), floor)


def bn_momentum(epoch: int, start: float = 0.9, decay_epochs: float = 21.0, floor: float = 0.01) -> float:
    """Official BN-momentum schedule ``max(start * 0.5 ** (epoch / decay_epochs), floor)``."""
    return max(start * 0.5 ** (epoch / decay_epochs), floor)


def set_bn_momentum(model: nn.Module, momentum: float) -> None:
    """Set ``momentum`` on every BatchNorm layer (the official BNMomentumScheduler)."""
    for m in model.modules():
        if isinstance(m, nn.modules.batchnorm._BatchNorm):
            m.momentum = momentum


def param_groups(model: nn.Module, weight_decay: float) -> list[dict[str, Any]]:
    """Official ``add_weight_decay``: no decay for 1-D parameters and ``*.bias``."""
    decay, no_decay = [], []
    for name, p in model.named_parameters():
        if not p.requires_grad:
            continue
        (no_decay if p.ndim == 1 or name.endswith(".bias") else decay).append(p)
    return [{"params": no_decay, "weight_decay": 0.0}, {"params": decay, "weight_decay": weight_decay}]


# ------------------------------------------------------------------------------------------------------------------
# Data
# ------------------------------------------------------------------------------------------------------------------


# ------------------------------------------------------------------------------------------------------------------
# Validation
# ------------------------------------------------------------------------------------------------------------------


# ------------------------------------------------------------------------------------------------------------------
# Checkpoints
# ------------------------------------------------------------------------------------------------------------------


def build_model(cfg: TrainConfig) -> nn.Module:
    """A fresh PoinTr of ``cfg.model`` (seeded), or the weights of ``cfg.init_checkpoint`` (fine-tuning)."""
    from prednbv.completion import build_pointr, load_pointr

    if cfg.init_checkpoint:
        return load_pointr(cfg.init_checkpoint, cfg.model).train()
    return build_pointr(cfg.model, seed=cfg.seed).train()


# ------------------------------------------------------------------------------------------------------------------
# Logs
# ------------------------------------------------------------------------------------------------------------------


# ------------------------------------------------------------------------------------------------------------------
# The loop
# ------------------------------------------------------------------------------------------------------------------


class TrainResult(NamedTuple):
    """End of a run: the step reached, the last loss, last validation metrics, where the checkpoints are."""

    step: int
    last_loss: float
    metrics: dict
    best_metrics: dict
    out_dir: Path


def train(cfg: TrainConfig, resume: bool = False) -> TrainResult:
    """Run a training run to ``cfg.steps`` steps (see the module docstring) and return its :class:`TrainResult`;
    with ``resume``, continue from ``cfg.out_dir/ckpt-last.pth`` where it exists (model, optimizer, scheduler, step,
    RNG)."""
    from tqdm import tqdm

    if cfg.num_threads:
        torch.set_num_threads(cfg.num_threads)
    dist = init_distributed()
    if cfg.batch_size % dist.world:
        raise ConfigError(f"batch_size {cfg.batch_size} must be divisible by the {dist.world} processes")
    per_rank = cfg.batch_size // dist.world
    out = Path(cfg.out_dir)
    train_set, val_set = build_datasets(cfg)
    steps_per_epoch = _steps_per_epoch(cfg, len(train_set), dist.world, per_rank)

    last_path = out / "ckpt-last.pth"
    model, optimizer, scheduler, step, best = _start(cfg, dist, steps_per_epoch, last_path if resume else None)
    rank0 = dist.rank == 0
    train_log, val_log = _logs(cfg, out, step if resume else None) if rank0 else (None, None)

    metrics: dict = {}
    loss_value = math.nan
    deadline = time.monotonic() + cfg.time_limit_minutes * 60 if cfg.time_limit_minutes else math.inf
    stop = StopRequest()
    final = False
    bar = tqdm(total=cfg.steps, initial=step, desc="train", unit="step", disable=not (cfg.progress and rank0),
               dynamic_ncols=True)
    try:
        while step < cfg.steps:
            epoch, offset = divmod(step, steps_per_epoch)
            set_bn_momentum(model, bn_momentum(epoch, cfg.bn_momentum, cfg.decay_epochs, cfg.bn_floor))
            for _, _, (partial, gt) in epoch_batches(train_set, epoch, offset, per_rank, dist.rank, dist.world,
                                                    cfg.seed, cfg.num_workers):
                done = _train_step(model, optimizer, scheduler, cfg, dist, partial, gt, step)
                step, loss_value = step + 1, done.loss_coarse + done.loss_fine
                if rank0:
                    bar.update()
                    bar.set_postfix(loss=f"{loss_value * 1000:.2f}", stage=done.stage.index if done.stage else "-")
                    if step % cfg.log_every == 0:
                        train_log.write(_log_row(cfg, done, step, epoch))
                final = step == cfg.steps or past_deadline(True if stop.requested else deadline, dist)
                if cfg.val_every and (step % cfg.val_every == 0 or final):
                    metrics, best = validate_and_keep_best(model, train_set, val_set, cfg, dist, step, epoch, optimizer,
                                                scheduler, best, val_log)
                if rank0 and (step % cfg.ckpt_every == 0 or final):
                    save_training_checkpoint(last_path, model, optimizer, scheduler, step, epoch, metrics, best, cfg)
                if final:
                    break
            if final:
                break
    finally:
        stop.restore()
        bar.close()
    if dist.world > 1:
        torch.distributed.barrier()
    return TrainResult(step, loss_value, metrics, best, out)


def _logs(cfg: TrainConfig, out: Path, resumed_at: int | None) -> tuple[CsvLog, CsvLog]:
    """Rank 0's run folder: config.yaml written, the train and validation logs opened (cut back to ``resumed_at``)."""
    out.mkdir(parents=True, exist_ok=True)
    write_config(cfg, out)
    return (CsvLog(out / "train_log.csv", TRAIN_COLUMNS, resumed_at), CsvLog(out / "val_log.csv", VAL_COLUMNS,
                                                                               resumed_at))


def _start(cfg: TrainConfig, dist: Dist, steps_per_epoch: int, resume_from: Path | None):
    """The model, AdamW, the learning-rate schedule, the step and the best metrics: fresh, or restored from
    ``resume_from`` where it exists; wrapped in DistributedDataParallel on several ranks."""
    model = build_model(cfg).to(dist.device)
    optimizer = torch.optim.AdamW(param_groups(model, cfg.weight_decay), lr=cfg.lr)
    scheduler = torch.optim.lr_scheduler.LambdaLR(
        optimizer, lambda s: lr_factor(s // steps_per_epoch, cfg.lr_decay, cfg.decay_epochs, cfg.lr_floor))
    step, best = 0, {}
    if resume_from is not None and resume_from.is_file():
        step, best = restore(resume_from, model, optimizer, scheduler)
    if dist.world > 1:
        # the geometry (knn) maps of blocks >= knn_layer exist for strict loading but take no part in the forward
        model = nn.parallel.DistributedDataParallel(model, find_unused_parameters=True)
    return model, optimizer, scheduler, step, best


def _steps_per_epoch(cfg: TrainConfig, items: int, world: int, per_rank: int) -> int:
    """Optimiser steps per epoch (``cfg.steps_per_epoch``, or one pass over the data); ConfigError where an epoch
    would run out of batches or the split holds less than one batch."""
    batches = items // world // per_rank
    steps = cfg.steps_per_epoch or max(1, batches)
    if steps > batches:
        raise ConfigError(f"steps_per_epoch {steps} exceeds the {batches} batches of {cfg.batch_size} an "
                          f"epoch of {items} items holds; an epoch would run out of batches and the run "
                          "would never end (use 0 for one pass over the data)")
    if items < cfg.batch_size:
        raise ConfigError(f"the training split has {items} items, fewer than batch_size {cfg.batch_size}")
    return steps


class StepDone(NamedTuple):
    """One optimiser step: its losses (averaged over the ranks), learning rate, curriculum stage and seconds."""

    loss_coarse: float
    loss_fine: float
    lr: float
    stage: object
    seconds: float


def _train_step(model, optimizer, scheduler, cfg: TrainConfig, dist: Dist, partial, gt, step: int) -> StepDone:
    """Perturb the batch (curriculum), forward, Chamfer-L1 on the coarse and fine points, clip, step."""
    from prednbv.completion.losses import chamfer_l1

    tic = time.perf_counter()
    gen = step_generator(cfg.seed, step, dist.rank)
    batch, stage = model_input(cfg, partial.to(dist.device), gt.to(dist.device), step, gen)
    target = subsample(batch.gt, cfg.loss_gt_points, gen)
    coarse, fine = model(batch.partial)
    loss_coarse, loss_fine = chamfer_l1(coarse, target), chamfer_l1(fine, target)
    optimizer.zero_grad(set_to_none=True)
    (loss_coarse + loss_fine).backward()
    nn.utils.clip_grad_norm_(model.parameters(), cfg.grad_clip)
    optimizer.step()
    lr = optimizer.param_groups[0]["lr"]
    scheduler.step()
    lc, lf = mean_over_ranks(loss_coarse, dist), mean_over_ranks(loss_fine, dist)
    return StepDone(lc, lf, lr, stage, time.perf_counter() - tic)


def _log_row(cfg: TrainConfig, done: StepDone, step: int, epoch: int) -> dict:
    """The train log's row of one step."""
    stage = done.stage
    return {"step": step, "epoch": epoch, "stage": stage.index if stage else "",
            "max_rotation_deg": stage.max_rotation_deg if stage else 0.0,
            "max_translation": stage.max_translation if stage else 0.0, "lr": done.lr,
            "loss_coarse_x1000": done.loss_coarse * 1000, "loss_fine_x1000": done.loss_fine * 1000,
            "step_seconds": done.seconds, "samples_per_second": cfg.batch_size / done.seconds}


