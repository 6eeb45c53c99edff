"""Validation during training: Chamfer and F-score on the validation split (unperturbed, and perturbed for curriculum
runs), after the BatchNorm statistics are recomputed with the current weights; the best checkpoint kept."""

from __future__ import annotations

from pathlib import Path

import torch
from torch import nn

from prednbv.completion.checkpoint import unwrap_model
from prednbv.training import curriculum as cur
from prednbv.training.batches import collate, model_input, step_generator
from prednbv.training.config import TrainConfig
from prednbv.training.distributed import Dist
from prednbv.training.run_files import (
    CsvLog,
    save_training_checkpoint,
)


@torch.no_grad()
def evaluate_batch(model: nn.Module, batch: cur.Perturbed) -> list[dict[str, float]]:
    """Official per-sample metrics (batch size 1 semantics) in the canonical frame, for one input batch."""
    from prednbv.completion.metrics import compute_metrics

    _, fine = model(batch.partial)
    pred, gt = batch.norm.to_canonical(fine), batch.norm.to_canonical(batch.gt)
    return [compute_metrics(pred[i:i + 1], gt[i:i + 1]) for i in range(len(pred))]


#: Offset of the "step" of validation draws, far beyond any training step.
VALIDATION_STREAM = 2**40


@torch.no_grad()
def validate(model: nn.Module, dataset, cfg: TrainConfig, perturbed: bool, device: torch.device) -> dict[str, float]:
    """Mean metrics over ``val_samples`` items spread evenly over the split (so over its classes, which the
    split lists in order); ``perturbed`` uses the last curriculum stage."""
    import numpy as np

    was_training = model.training
    model.eval()
    n = min(cfg.val_samples, len(dataset))
    chosen = np.linspace(0, len(dataset) - 1, n).round().astype(int).tolist()
    rows: list[dict[str, float]] = []
    dataset.set_epoch(0)
    for start in range(0, n, cfg.val_batch):
        _, _, (partial, gt) = collate([dataset[i] for i in chosen[start:start + cfg.val_batch]])
        partial, gt = partial.to(device), gt.to(device)
        if perturbed:
            rot, trans = cfg.stages[-1]
            gen = step_generator(cfg.seed, VALIDATION_STREAM + start, 0)
            batch = cur.perturb(partial, gt, rot, trans, gen, cfg.input_frame)
        else:
            batch = cur.to_input_frame(partial, gt, cfg.input_frame)
        rows += evaluate_batch(model, batch)
    model.train(was_training)
    return {k: sum(r[k] for r in rows) / len(rows) for k in rows[0]}


def batchnorm_layers(model: nn.Module) -> list[nn.Module]:
    """Every BatchNorm layer of ``model``."""
    return [m for m in model.modules() if isinstance(m, nn.modules.batchnorm._BatchNorm)]


@torch.no_grad()
def recalibrate_batchnorm(model: nn.Module, inputs) -> None:
    """Precise BN: reset every BatchNorm's running statistics and recompute them as the plain (cumulative) mean of
    train-mode forwards over ``inputs`` (an iterable of (B, N, 3) network inputs); momentum and mode are restored."""
    layers = batchnorm_layers(model)
    momenta, was_training = [m.momentum for m in layers], model.training
    for m in layers:
        m.reset_running_stats()
        m.momentum = None
    model.train()
    for batch in inputs:
        model(batch)
    for m, momentum in zip(layers, momenta, strict=True):
        m.momentum = momentum
    model.train(was_training)


def recalibration_inputs(dataset, cfg: TrainConfig, step: int, device: torch.device):
    """The first ``bn_recalibration_batches`` training batches of epoch 0, in the network's frame at ``step``
    (perturbed by its curriculum stage); the dataset's epoch is restored after each batch is drawn."""
    epoch = dataset.epoch
    count = min(cfg.bn_recalibration_batches * cfg.batch_size, len(dataset))
    for start in range(0, count - cfg.batch_size + 1, cfg.batch_size):
        dataset.set_epoch(0)
        _, _, (partial, gt) = collate([dataset[i] for i in range(start, start + cfg.batch_size)])
        dataset.set_epoch(epoch)
        gen = step_generator(cfg.seed, VALIDATION_STREAM + step + start, 1)
        yield model_input(cfg, partial.to(device), gt.to(device), step, gen)[0].partial


def validate_and_keep_best(model, train_set, val_set, cfg: TrainConfig, dist: Dist, step: int, epoch: int, optimizer,
                scheduler, best: dict, val_log: CsvLog | None) -> tuple[dict, dict]:
    """Rank 0 recalibrates BatchNorm (precise BN), validates (unperturbed, and perturbed for curriculum runs), logs,
    and keeps ``ckpt-best.pth``."""
    metrics: dict = {}
    if dist.rank == 0:
        net = unwrap_model(model)
        if cfg.bn_recalibration_batches:
            recalibrate_batchnorm(net, recalibration_inputs(train_set, cfg, step, dist.device))
        for perturbed in ((False, True) if cfg.curriculum else (False,)):
            values = validate(net, val_set, cfg, perturbed, dist.device)
            val_log.write({"step": step, "perturbed": int(perturbed), **values})
            metrics = values  # the primary metric: perturbed for curriculum runs
        if not best or metrics["CDL1"] < best["CDL1"]:
            best = dict(metrics)
            save_training_checkpoint(Path(cfg.out_dir) / "ckpt-best.pth", model, optimizer, scheduler, step, epoch,
                                     metrics, best, cfg)
    if dist.world > 1:
        torch.distributed.barrier()
    return metrics, best
