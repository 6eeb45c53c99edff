"""The ShapeNet-55 benchmark's dataset: complete clouds cropped on the fly around a viewpoint (seprate_point_cloud,
as the official code names it), at fixed test centres for evaluation."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from prednbv.errors import DatasetError, check_choice
from prednbv.training.data import pc_norm
from prednbv.training.datasets import _check_files, _EpochSeeded, read_cloud

#: The official test viewpoints (not unit vectors: the crop ranks points by distance to these exact points).
SHAPENET_TEST_CENTRES = np.array([[x, y, z] for x in (1, -1) for y in (1, -1) for z in (1, -1)], dtype=np.float32)


#: Crop ratios of the official test difficulties.
DIFFICULTY = {"easy": 1 / 4, "median": 1 / 2, "hard": 3 / 4}


def seprate_point_cloud(xyz: torch.Tensor, crop: int | tuple[int, int], rng: np.random.Generator,
                        fixed_points: np.ndarray | None = None, padding_zeros: bool = False,
                        fps_points: int = 2048) -> tuple[torch.Tensor, torch.Tensor]:
    """Cut each cloud of a batch into an input and a crop, as the official ``misc.seprate_point_cloud``.

    Parameters
    ----------
    xyz : (B, N, 3) float32
    crop : int or (low, high)
        Points removed; a pair draws ``num_crop`` uniformly in [low, high] (inclusive) per sample and then
        FPS-samples both parts to ``fps_points``.
    rng : numpy Generator
        Draws num_crop and the viewpoint ``normalize(randn(3))`` when ``fixed_points`` is None.
    fixed_points : (3,) or (K, 3), optional
        Viewpoint(s); with K rows one is picked at random per sample.
    padding_zeros : bool
        Zero the cropped points instead of removing them.

    Returns
    -------
    input : (B, N - num_crop, 3), or (B, fps_points, 3) with a range crop, or (B, N, 3) with ``padding_zeros``
    crop : (B, num_crop, 3) or (B, fps_points, 3)
        The ``num_crop`` points nearest the viewpoint are the crop; the rest is the input.
    """
    from prednbv.completion.ops import fps

    inputs, crops = [], []
    for points in xyz:
        num_crop = int(rng.integers(crop[0], crop[1] + 1)) if isinstance(crop, (tuple, list)) else int(crop)
        if fixed_points is None:
            centre = rng.standard_normal(3)
            centre = centre / max(np.linalg.norm(centre), 1e-12)
        else:
            fixed = np.asarray(fixed_points, dtype=np.float64).reshape(-1, 3)
            centre = fixed[int(rng.integers(len(fixed)))]
        dist = torch.linalg.norm(points - torch.as_tensor(centre, dtype=points.dtype), dim=-1)
        idx = torch.argsort(dist)
        if padding_zeros:
            inp = points.clone()
            inp[idx[:num_crop]] = 0.0
        else:
            inp = points[idx[num_crop:]]
        cut = points[idx[:num_crop]]
        if isinstance(crop, (tuple, list)):
            inp, cut = fps(inp[None].contiguous(), fps_points)[0], fps(cut[None].contiguous(), fps_points)[0]
        inputs.append(inp)
        crops.append(cut)
    return torch.stack(inputs).contiguous(), torch.stack(crops).contiguous()


class ShapeNet55Dataset(_EpochSeeded):
    """ShapeNet-55/34 (``datasets/ShapeNet55Dataset.py`` semantics).

    Parameters
    ----------
    data_path : path
        Folder with the split lists ``train.txt`` / ``test.txt`` (e.g. ``ShapeNet55-34/ShapeNet-55``).
    pc_path : path
        Folder with the ``{taxonomy}-{model}.npy`` clouds (``ShapeNet55-34/shapenet_pc``).
    split : {'train', 'test'}
    n_points : int
        Points per complete cloud (8192).
    partial : {None, 'random', 'easy', 'median', 'hard'}
        None returns the complete cloud only, as the official dataset (``(tid, mid, gt)``). 'random' cuts a
        training partial (crop uniform in [N/4, 3N/4] from a random unit viewpoint, FPS to 2048);
        a difficulty cuts ``int(N * ratio)`` from one of the 8 fixed centres (±1, ±1, ±1), FPS to 2048.
        With a partial, items are ``(tid, mid, (partial (2048, 3), gt (N, 3)))``.
    seed : int

    Raises
    ------
    DatasetError
        Missing split list, a list naming missing ``.npy`` files, an unreadable/empty/NaN cloud.
    """

    def __init__(self, data_path, pc_path, split: str = "train", n_points: int = 8192,
                 partial: str | None = None, seed: int = 0):
        check_choice("partial", partial, (None, "random", *DIFFICULTY), DatasetError)
        self.pc_path, self.split, self.n_points, self.partial, self.seed = Path(pc_path), split, n_points, partial, seed
        list_file = Path(data_path) / f"{split}.txt"
        if not list_file.is_file():
            raise DatasetError(f"{list_file}: no such split list; expected {split}.txt beside the other split lists")
        lines = [ln.strip() for ln in list_file.read_text().splitlines() if ln.strip()]
        self.items = [self.parse(line) for line in lines]
        _check_files([self.pc_path / line for line in lines], str(list_file))
        self.files = lines

    @staticmethod
    def parse(line: str) -> tuple[str, str]:
        """``'02691156-1a04e3.npy'`` -> ``('02691156', '1a04e3')`` (taxonomy before the first '-')."""
        if "-" not in line:
            raise DatasetError(f"split list entry {line!r} is not '<taxonomy>-<model>.npy'")
        taxonomy, rest = line.split("-", 1)
        return taxonomy, rest.split(".")[0]

    def __len__(self) -> int:
        return len(self.items)

    def __getitem__(self, index: int):
        path = self.pc_path / self.files[index]
        points, _ = read_cloud(path, finite="error")
        if len(points) < self.n_points:
            raise DatasetError(f"{path}: need at least {self.n_points} points, got {len(points)}")
        gt = torch.from_numpy(pc_norm(points[: self.n_points])[0].astype(np.float32))
        tid, mid = self.items[index]
        if self.partial is None:
            return tid, mid, gt
        rng = self.rng(index)
        if self.partial == "random":
            crop = (self.n_points // 4, self.n_points * 3 // 4)
            partial, _ = seprate_point_cloud(gt[None], crop, rng)
        else:
            from prednbv.completion.ops import fps

            partial, _ = seprate_point_cloud(gt[None], int(self.n_points * DIFFICULTY[self.partial]), rng,
                                             fixed_points=SHAPENET_TEST_CENTRES)
            partial = fps(partial, 2048)
        return tid, mid, (partial[0], gt)
