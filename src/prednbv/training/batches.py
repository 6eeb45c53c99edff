"""Batches of a training run: the datasets a config names, each rank's batches of an epoch, the seeded generator of a
step, the curriculum's perturbed input and the subsampled target."""

from __future__ import annotations

from collections.abc import Iterator

import torch
from torch.utils.data import DataLoader, DistributedSampler

from prednbv.errors import ConfigError
from prednbv.training import curriculum as cur
from prednbv.training.config import TrainConfig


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
