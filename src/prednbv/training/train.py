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

import csv
import math
import os
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any, NamedTuple

import torch
from torch import nn
from torch.utils.data import DataLoader, DistributedSampler

from prednbv.completion.checkpoint import unwrap_model
from prednbv.errors import CheckpointError, ConfigError
from prednbv.training import curriculum as cur
from prednbv.training.config import TrainConfig

__all__ = ["train", "lr_factor", "bn_momentum", "param_groups", "TrainResult", "build_datasets", "evaluate_batch"]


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


def build_datasets(cfg: TrainConfig):
    """(train, val) datasets of the config; items ``(tid, mid, (partial, gt))``."""
    from prednbv.training.datasets import PCNDataset
    from prednbv.training.shapenet55 import ShapeNet55Dataset

    if cfg.dataset == "shapenet55":
        if not cfg.shapenet_pc_path:
            raise ConfigError("dataset 'shapenet55' needs shapenet_pc_path (the folder of .npy clouds)")
        train = ShapeNet55Dataset(cfg.data_root, cfg.shapenet_pc_path, "train", partial="random", seed=cfg.seed)
        val = ShapeNet55Dataset(cfg.data_root, cfg.shapenet_pc_path, cfg.val_split, partial="median", seed=cfg.seed)
        return train, val
    common = dict(n_points=cfg.n_points, partial_dirs=cfg.partial_dirs, sampling=cfg.sampling,
                  mirror_axes=tuple(cfg.mirror_axes) if cfg.mirror_axes else None,
                  complete_points=cfg.complete_points, classes=cfg.classes or None, seed=cfg.seed)
    return PCNDataset(cfg.data_root, "train", **common), PCNDataset(cfg.data_root, cfg.val_split, **common)


def collate(items):
    """Official-style batches: (taxonomy ids, model ids, (partial (B, N, 3), gt (B, G, 3)))."""
    tids, mids, pairs = zip(*items, strict=True)
    return list(tids), list(mids), (torch.stack([p[0] for p in pairs]), torch.stack([p[1] for p in pairs]))


def epoch_batches(dataset, epoch: int, first_batch: int, per_rank: int, rank: int, world: int,
                  seed: int, num_workers: int) -> Iterator:
    """Batches of one epoch from ``first_batch`` on: DistributedSampler order, last incomplete batch dropped."""
    sampler = DistributedSampler(dataset, num_replicas=world, rank=rank, shuffle=True, seed=seed, drop_last=True)
    sampler.set_epoch(epoch)
    dataset.set_epoch(epoch)
    order = list(sampler)
    batches = [order[i:i + per_rank] for i in range(0, len(order) - per_rank + 1, per_rank)][first_batch:]
    return iter(DataLoader(dataset, batch_sampler=batches, collate_fn=collate, num_workers=num_workers))


def step_generator(seed: int, step: int, rank: int) -> torch.Generator:
    """The torch Generator of one step on one rank (perturbations and loss subsets)."""
    import numpy as np

    value = int(np.random.SeedSequence([seed, step, rank]).generate_state(1, dtype=np.uint64)[0] >> 1)
    return torch.Generator().manual_seed(value)


def subsample(gt: torch.Tensor, count: int, generator: torch.Generator) -> torch.Tensor:
    """(B, G, 3) -> (B, count, 3): an independent random subset per sample (all of gt when count is 0 or >= G)."""
    if not count or count >= gt.shape[1]:
        return gt
    idx = torch.stack([torch.randperm(gt.shape[1], generator=generator)[:count] for _ in range(gt.shape[0])])
    return torch.gather(gt, 1, idx.to(gt.device)[..., None].expand(-1, -1, 3))


def model_input(cfg: TrainConfig, partial: torch.Tensor, gt: torch.Tensor, step: int,
                generator: torch.Generator) -> tuple[cur.Perturbed, cur.Stage | None]:
    """The batch in the network's frame, perturbed with the step's curriculum stage when the config has one."""
    if not cfg.curriculum:
        return cur.to_input_frame(partial, gt, cfg.input_frame), None
    stage = cur.stage_at(step, cfg.stages, cfg.curriculum_steps)
    return cur.perturb(partial, gt, stage.max_rotation_deg, stage.max_translation, generator,
                       cfg.input_frame), stage


# ------------------------------------------------------------------------------------------------------------------
# Validation
# ------------------------------------------------------------------------------------------------------------------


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


# ------------------------------------------------------------------------------------------------------------------
# Checkpoints
# ------------------------------------------------------------------------------------------------------------------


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


def build_model(cfg: TrainConfig) -> nn.Module:
    """A fresh PoinTr of ``cfg.model`` (seeded), or the weights of ``cfg.init_checkpoint`` (fine-tuning)."""
    from prednbv.completion import build_pointr, load_pointr

    if cfg.init_checkpoint:
        return load_pointr(cfg.init_checkpoint, cfg.model).train()
    return build_pointr(cfg.model, seed=cfg.seed).train()


# ------------------------------------------------------------------------------------------------------------------
# Logs
# ------------------------------------------------------------------------------------------------------------------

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


class _Dist(NamedTuple):
    rank: int
    world: int
    device: torch.device


def _init_distributed() -> _Dist:
    world = int(os.environ.get("WORLD_SIZE", "1"))
    device = torch.device("cuda", int(os.environ.get("LOCAL_RANK", "0"))) if torch.cuda.is_available() else \
        torch.device("cpu")
    if world > 1 and not torch.distributed.is_initialized():
        torch.distributed.init_process_group("nccl" if device.type == "cuda" else "gloo")
    rank = torch.distributed.get_rank() if world > 1 else 0
    return _Dist(rank, world, device)


def _mean_over_ranks(value: torch.Tensor, dist: _Dist) -> float:
    value = value.detach()
    if dist.world > 1:
        value = value.clone()
        torch.distributed.all_reduce(value)
        value /= dist.world
    return float(value)


def _past(deadline: float | bool, dist: _Dist) -> bool:
    """True once the wall-time limit has passed or a stop was requested (rank 0 decides for all ranks)."""
    flag = torch.tensor([deadline is True or time.monotonic() > deadline], dtype=torch.int32)
    if dist.world > 1:
        torch.distributed.broadcast(flag, 0)
    return bool(flag.item())


class _StopRequest:
    """SIGTERM/SIGINT set a flag; the loop finishes its step, validates, checkpoints and returns."""

    def __init__(self):
        import signal
        import threading

        self.requested = False
        self.previous = {}
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGTERM, signal.SIGINT):
                self.previous[sig] = signal.signal(sig, self._handle)

    def _handle(self, signum, frame):
        self.requested = True

    def restore(self) -> None:
        import signal

        for sig, handler in self.previous.items():
            signal.signal(sig, handler)


def _write_config(cfg: TrainConfig, out: Path) -> None:
    import yaml

    data = {k: (list(v) if isinstance(v, tuple) else v) for k, v in cfg.to_dict().items()}
    data["stages"] = [list(s) for s in cfg.stages]
    (out / "config.yaml").write_text(yaml.safe_dump(data, sort_keys=False))


def train(cfg: TrainConfig, resume: bool = False) -> TrainResult:
    """Run (or continue) a training run to ``cfg.steps`` steps; see the module docstring.

    Parameters
    ----------
    cfg : TrainConfig
    resume : bool
        Continue from ``cfg.out_dir/ckpt-last.pth`` when it exists (model, optimizer, scheduler, step, RNG); a fresh
        run otherwise.

    Returns
    -------
    TrainResult
    """
    from tqdm import tqdm

    from prednbv.completion.losses import chamfer_l1

    if cfg.num_threads:
        torch.set_num_threads(cfg.num_threads)
    dist = _init_distributed()
    if cfg.batch_size % dist.world:
        raise ConfigError(f"batch_size {cfg.batch_size} must be divisible by the {dist.world} processes")
    per_rank = cfg.batch_size // dist.world
    out = Path(cfg.out_dir)
    train_set, val_set = build_datasets(cfg)
    batches = len(train_set) // dist.world // per_rank
    steps_per_epoch = cfg.steps_per_epoch or max(1, batches)
    if steps_per_epoch > batches:
        raise ConfigError(f"steps_per_epoch {steps_per_epoch} exceeds the {batches} batches of {cfg.batch_size} an "
                          f"epoch of {len(train_set)} items holds; an epoch would run out of batches and the run "
                          "would never end (use 0 for one pass over the data)")
    if len(train_set) < cfg.batch_size:
        raise ConfigError(f"the training split has {len(train_set)} items, fewer than batch_size {cfg.batch_size}")

    model = build_model(cfg).to(dist.device)
    optimizer = torch.optim.AdamW(param_groups(model, cfg.weight_decay), lr=cfg.lr)
    scheduler = torch.optim.lr_scheduler.LambdaLR(
        optimizer, lambda s: lr_factor(s // steps_per_epoch, cfg.lr_decay, cfg.decay_epochs, cfg.lr_floor))
    step, best = 0, {}
    last_path = out / "ckpt-last.pth"
    if resume and last_path.is_file():
        step, best = restore(last_path, model, optimizer, scheduler)
    if dist.world > 1:
        # the geometry (knn) maps of blocks >= knn_layer exist for strict loading but take no part in the forward
        model = nn.parallel.DistributedDataParallel(model, find_unused_parameters=True)
    rank0 = dist.rank == 0
    if rank0:
        out.mkdir(parents=True, exist_ok=True)
        _write_config(cfg, out)
        train_log = CsvLog(out / "train_log.csv", TRAIN_COLUMNS, step if resume else None)
        val_log = CsvLog(out / "val_log.csv", VAL_COLUMNS, step if resume else None)

    metrics: dict = {}
    loss_value = math.nan
    deadline = time.monotonic() + cfg.time_limit_minutes * 60 if cfg.time_limit_minutes else math.inf
    stop = _StopRequest()
    final = False
    bar = tqdm(total=cfg.steps, initial=step, desc="train", unit="step", disable=not (cfg.progress and rank0),
               dynamic_ncols=True)
    try:
        while step < cfg.steps:
            epoch, offset = divmod(step, steps_per_epoch)
            set_bn_momentum(model, bn_momentum(epoch, cfg.bn_momentum, cfg.decay_epochs, cfg.bn_floor))
            for _, _, (partial, gt) in epoch_batches(train_set, epoch, offset, per_rank, dist.rank, dist.world,
                                                    cfg.seed, cfg.num_workers):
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
                step += 1
                lc, lf = _mean_over_ranks(loss_coarse, dist), _mean_over_ranks(loss_fine, dist)
                loss_value = lc + lf
                seconds = time.perf_counter() - tic
                if rank0:
                    bar.update()
                    bar.set_postfix(loss=f"{loss_value * 1000:.2f}", stage=stage.index if stage else "-")
                    if step % cfg.log_every == 0:
                        train_log.write({"step": step, "epoch": epoch, "stage": stage.index if stage else "",
                                         "max_rotation_deg": stage.max_rotation_deg if stage else 0.0,
                                         "max_translation": stage.max_translation if stage else 0.0, "lr": lr,
                                         "loss_coarse_x1000": lc * 1000, "loss_fine_x1000": lf * 1000,
                                         "step_seconds": seconds, "samples_per_second": cfg.batch_size / seconds})
                final = step == cfg.steps or _past(True if stop.requested else deadline, dist)
                if cfg.val_every and (step % cfg.val_every == 0 or final):
                    metrics, best = _validation(model, train_set, val_set, cfg, dist, step, epoch, optimizer,
                                                scheduler, best, val_log if rank0 else None)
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


def _validation(model, train_set, val_set, cfg: TrainConfig, dist: _Dist, step: int, epoch: int, optimizer,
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
