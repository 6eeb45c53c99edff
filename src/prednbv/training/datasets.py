"""Loaders for the PCN and ShapeNet-55 completion datasets, with the official code's semantics.

- :class:`PCNDataset` reads ``{split}/partial/{taxonomy}/{model}/{view:02d}.pcd`` and
  ``{split}/complete/{taxonomy}/{model}.pcd`` listed by ``PCN.json``: the real PCN dataset, and the one
  :mod:`prednbv.training.data` writes. Train picks one of 8 views at random; val and test read ``00.pcd`` only.
- :class:`~prednbv.training.shapenet55.ShapeNet55Dataset` reads ``shapenet_pc/{taxonomy}-{model}.npy`` listed by
  ``{train,test}.txt``,
  normalises with :func:`~prednbv.training.data.pc_norm` and, when asked, cuts partial clouds on the fly with
  :func:`seprate_point_cloud` (the official ``misc.seprate_point_cloud``).

Randomness never touches global state: sample ``i`` of epoch ``e`` draws from
``numpy.random.default_rng([seed, e, i])``, so an order of samples (and a resumed run) is reproducible.

Items are ``(taxonomy_id, model_id, (partial (n_points, 3) float32, gt (G, 3) float32))`` tensors, as the official
loaders return them.

Bad data raises :class:`~prednbv.errors.DatasetError` naming the file. NaN/inf policy: points with a non-finite
coordinate in a *partial* cloud are dropped and counted in ``dataset.dropped_points`` (a depth sensor's invalid
returns); a *complete* cloud with any is an error, since it is the ground truth.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import torch
from torch.utils.data import Dataset

from prednbv.errors import DatasetError, InputFileError, InvalidPointCloud, check_choice
from prednbv.training.data import CAMERA_DIR, LIDAR_DIR, SPLITS, complete_path, partial_path

__all__ = ["PCNDataset", "RandomSamplePoints", "UpSamplePoints", "RandomMirrorPoints", "read_cloud"]


# ------------------------------------------------------------------------------------------------------------------
# Reading
# ------------------------------------------------------------------------------------------------------------------


def read_cloud(path, finite: str = "error") -> tuple[np.ndarray, int]:
    """Read a ``.pcd`` or ``.npy`` point cloud as (N, 3) float32.

    Parameters
    ----------
    path : path
    finite : {'error', 'drop'}
        What to do with rows holding NaN/inf: raise, or drop them.

    Returns
    -------
    points : (N, 3) float32, N >= 1
    dropped : int, rows dropped for non-finite coordinates

    Raises
    ------
    DatasetError
        Missing, unreadable or empty file, wrong shape, or non-finite points with ``finite='error'``.
    """
    path = Path(path)
    try:
        if path.suffix.lower() == ".npy":
            points = np.load(path, allow_pickle=False)
        else:
            from prednbv.io import read_pcd

            points = read_pcd(path)
    except (InputFileError, InvalidPointCloud, OSError, ValueError) as exc:
        raise DatasetError(f"{path}: cannot read the point cloud ({exc})") from None
    points = np.asarray(points)
    if points.ndim != 2 or points.shape[1] != 3:
        raise DatasetError(f"{path}: a point cloud must have shape (N, 3), got {points.shape}")
    good = np.isfinite(points).all(axis=1)
    if not good.all() and finite == "error":
        raise DatasetError(f"{path}: {int((~good).sum())} points have NaN or inf coordinates; a ground-truth cloud "
                           "must be finite")
    points = points[good]
    if len(points) == 0:
        raise DatasetError(f"{path}: the point cloud is empty (no finite points)")
    return points.astype(np.float32), int((~good).sum())


def _check_files(paths: Sequence[Path], what: str) -> None:
    missing = [str(p) for p in paths if not p.is_file()]
    if missing:
        shown = "\n  ".join(missing[:5])
        more = f"\n  ... and {len(missing) - 5} more" if len(missing) > 5 else ""
        raise DatasetError(f"{what} names {len(missing)} file(s) that do not exist:\n  {shown}{more}")


# ------------------------------------------------------------------------------------------------------------------
# Transforms (official data_transforms semantics, drawing from a given Generator)
# ------------------------------------------------------------------------------------------------------------------


class RandomSamplePoints:
    """Random permutation, keep the first ``n_points``, zero-pad when there are fewer (official, PCN train/test)."""

    def __init__(self, n_points: int = 2048):
        self.n_points = n_points

    def __call__(self, points: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        points = points[rng.permutation(len(points))[: self.n_points]]
        pad = np.zeros((self.n_points - len(points), 3), dtype=points.dtype)
        return np.concatenate([points, pad]) if len(pad) else points


class UpSamplePoints:
    """Exactly ``n_points``: permute down, or tile and add random duplicates (official ``UpSamplePoints``, PCNv2)."""

    def __init__(self, n_points: int = 2048):
        self.n_points = n_points

    def __call__(self, points: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        n = len(points)
        if n >= self.n_points:
            return points[rng.permutation(n)[: self.n_points]]
        reps, rest = divmod(self.n_points, n)
        extra = points[rng.permutation(n)[:rest]]
        return np.concatenate([np.tile(points, (reps, 1)), extra])


class RandomMirrorPoints:
    """One uniform draw u per sample, shared by partial and gt: u <= 0.25 mirrors both axes, <= 0.5 the first,
    <= 0.75 the second, else nothing.

    ``axes`` are the mirrored coordinate indices: the official (0, 2) = x and z are horizontal in ShapeNet's
    Y-up frame; the project's Z-up data uses (0, 1).
    """

    def __init__(self, axes: tuple[int, int] = (0, 2)):
        self.axes = tuple(axes)

    def signs(self, rng: np.random.Generator) -> np.ndarray:
        """(3,) the per-axis signs of one draw."""
        u = rng.uniform(0.0, 1.0)
        first, second = u <= 0.5, u <= 0.25 or 0.5 < u <= 0.75
        signs = np.ones(3, dtype=np.float32)
        signs[self.axes[0]] = -1.0 if first else 1.0
        signs[self.axes[1]] = -1.0 if second else 1.0
        return signs

    def __call__(self, clouds: Sequence[np.ndarray], rng: np.random.Generator) -> list[np.ndarray]:
        signs = self.signs(rng)
        return [c * signs for c in clouds]


# ------------------------------------------------------------------------------------------------------------------
# PCN
# ------------------------------------------------------------------------------------------------------------------


class _EpochSeeded(Dataset):
    """A dataset whose sample ``i`` draws from ``default_rng([seed, epoch, i])``."""

    seed: int = 0
    epoch: int = 0

    def set_epoch(self, epoch: int) -> None:
        """Select the epoch whose random draws ``__getitem__`` makes (as ``DistributedSampler.set_epoch``)."""
        self.epoch = int(epoch)

    def rng(self, index: int) -> np.random.Generator:
        return np.random.default_rng([self.seed, self.epoch, int(index)])


class PCNDataset(_EpochSeeded):
    """The PCN completion dataset (``datasets/PCNDataset.py`` semantics).

    Parameters
    ----------
    root : path
        Folder holding ``PCN.json`` and the split folders.
    split : {'train', 'val', 'test'}
    n_points : int
        Input points per partial cloud (2048).
    n_renderings : int, sequence of int, or None
        Views per model in the train split, one count for all ``partial_dirs`` or one per folder (PCN: 8). None reads
        the counts from ``dataspec.json`` when the data was generated by :mod:`prednbv.training.data`, else 8.
        val/test use view 00 only, as the official loader.
    partial_dirs : sequence of str
        Partial-cloud folders to draw views from: ``('partial',)`` is PCN; the generated data adds
        ``'partial_lidar'``. With several, a train sample picks uniformly among all their views.
    sampling : {'zero_pad', 'upsample'}
        :class:`RandomSamplePoints` (official PCN) or :class:`UpSamplePoints` (official PCNv2 and inference).
    mirror_axes : (int, int) or None
        Axes for :class:`RandomMirrorPoints` in the train split (official (0, 2)); None for no mirroring.
    complete_points : int or None
        Required size of every complete cloud (16384; the official loader asserts it); None accepts any size.
    classes : sequence of str, optional
        Keep only these taxonomy ids or names.
    seed : int
        Seed of the per-sample draws.

    Raises
    ------
    DatasetError
        Missing or malformed ``PCN.json``, an unknown split, or files that the split lists but that do not exist.
    """

    def __init__(self, root, split: str = "train", n_points: int = 2048,
                 n_renderings: int | Sequence[int] | None = None,
                 partial_dirs: Sequence[str] = (CAMERA_DIR,), sampling: str = "zero_pad",
                 mirror_axes: tuple[int, int] | None = (0, 2), complete_points: int | None = 16384,
                 classes: Sequence[str] | None = None, seed: int = 0):
        if split not in SPLITS:
            raise DatasetError(f"unknown split {split!r}; PCN has {', '.join(SPLITS)}")
        check_choice("sampling", sampling, ("zero_pad", "upsample"), DatasetError)
        self.root, self.split, self.seed = Path(root), split, seed
        self.complete_points = complete_points
        self.partial_dirs = tuple(partial_dirs)
        self.views = self._view_counts(n_renderings) if split == "train" else (1,) * len(self.partial_dirs)
        self.sample = (RandomSamplePoints if sampling == "zero_pad" else UpSamplePoints)(n_points)
        self.mirror = RandomMirrorPoints(mirror_axes) if (split == "train" and mirror_axes) else None
        self.taxonomies = self._read_categories(classes)
        self.items = [(tid, mid) for tid, _, ids in self.taxonomies for mid in ids]
        _check_files([p for item in self.items for p in self._paths(*item)], f"{self.root / 'PCN.json'} ({split})")
        self.dropped_points = 0

    def _read_categories(self, classes) -> list[tuple[str, str, list[str]]]:
        path = self.root / "PCN.json"
        try:
            entries = json.loads(path.read_text())
            cats = [(str(e["taxonomy_id"]), str(e["taxonomy_name"]), [str(m) for m in e[self.split]]) for e in entries]
        except FileNotFoundError:
            raise DatasetError(f"{path}: no such file; a PCN dataset root holds PCN.json and train/val/test") from None
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise DatasetError(f"{path}: not a PCN category file (a list of {{taxonomy_id, taxonomy_name, train, "
                               f"val, test}}): {type(exc).__name__}: {exc}") from None
        if classes:
            wanted = set(classes)
            cats = [c for c in cats if c[0] in wanted or c[1] in wanted]
            if not cats:
                raise DatasetError(f"{path}: none of the classes {sorted(wanted)} is in the category file")
        return cats

    def _view_counts(self, n_renderings) -> tuple[int, ...]:
        if n_renderings is None:
            spec = self.root / "dataspec.json"
            counts = json.loads(spec.read_text()) if spec.is_file() else {}
            known = {CAMERA_DIR: counts.get("camera_views", 8), LIDAR_DIR: counts.get("lidar_views", 8)}
            return tuple(int(known.get(d, 8)) for d in self.partial_dirs)
        if isinstance(n_renderings, int):
            return (n_renderings,) * len(self.partial_dirs)
        if len(n_renderings) != len(self.partial_dirs):
            raise DatasetError(f"n_renderings {tuple(n_renderings)} needs one count per partial folder "
                               f"{self.partial_dirs}")
        return tuple(int(n) for n in n_renderings)

    @property
    def n_renderings(self) -> int:
        """Views per model in all partial folders (1 per folder outside train)."""
        return sum(self.views)

    def _paths(self, tid: str, mid: str) -> list[Path]:
        partials = [partial_path(self.root, self.split, tid, mid, v, kind)
                    for kind, n in zip(self.partial_dirs, self.views, strict=True) for v in range(n)]
        return [*partials, complete_path(self.root, self.split, tid, mid)]

    @property
    def taxonomy_names(self) -> dict[str, str]:
        """taxonomy id -> name."""
        return {tid: name for tid, name, _ in self.taxonomies}

    def __len__(self) -> int:
        return len(self.items)

    def load(self, index: int, view: int) -> tuple[np.ndarray, np.ndarray]:
        """Raw (partial (P, 3), complete (complete_points, 3)) float32 of item ``index``, view ``view``."""
        paths = self._paths(*self.items[index])
        partial, dropped = read_cloud(paths[view], finite="drop")
        self.dropped_points += dropped
        gt, _ = read_cloud(paths[-1], finite="error")
        if self.complete_points is not None and len(gt) != self.complete_points:
            raise DatasetError(f"{paths[-1]}: a complete cloud must have {self.complete_points} points, "
                               f"got {len(gt)}")
        return partial, gt

    def __getitem__(self, index: int):
        rng = self.rng(index)
        view = int(rng.integers(self.n_renderings)) if self.split == "train" else 0
        partial, gt = self.load(index, view)
        partial = self.sample(partial, rng)
        if self.mirror is not None:
            partial, gt = self.mirror([partial, gt], rng)
        tid, mid = self.items[index]
        return tid, mid, (torch.from_numpy(np.ascontiguousarray(partial, dtype=np.float32)),
                          torch.from_numpy(np.ascontiguousarray(gt, dtype=np.float32)))
