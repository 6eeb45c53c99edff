"""Tiny datasets the training tests write: a generated PCN tree and hand-written PCN / ShapeNet-55 trees."""

from __future__ import annotations

import json

import numpy as np
import pytest

from prednbv.io import write_pcd
from prednbv.training.data import DataSpec
from prednbv.training.jobs import make_dataset

TINY_SPEC = DataSpec(classes=("airplane", "rocket"), objects_per_class=4, complete_points=4096, camera_views=2,
                     lidar_views=1, width=40, height=30, lidar_azimuth_step_deg=2.0, min_partial_points=16,
                     min_lidar_points=8, seed=3)


@pytest.fixture(scope="session")
def tiny_pcn(tmp_path_factory):
    """A generated PCN tree: 2 classes x 4 objects (2 train, 1 val, 1 test each), 4096-point completes."""
    root = tmp_path_factory.mktemp("procedural")
    report = make_dataset(root, TINY_SPEC, progress=False)
    assert not report.skipped, report.skipped
    return root


@pytest.fixture(scope="session")
def tiny_spec():
    """The DataSpec of :func:`tiny_pcn`."""
    return TINY_SPEC


@pytest.fixture
def shapenet_tree():
    """The :func:`write_shapenet_tree` function."""
    return write_shapenet_tree


@pytest.fixture
def pcn_tree():
    """The :func:`write_pcn_tree` function."""
    return write_pcn_tree


def write_pcn_tree(root, complete_points=16384, partial_sizes=(700, 3000), binary_complete=True):
    """A hand-written PCN tree with one class ``02691156``: train ids a, b (8 views), val id c, test id d (view 00).

    Train partial ``a`` view ``v`` has ``partial_sizes[v % 2]`` points, ascii for even views, binary for odd ones.
    """
    rng = np.random.default_rng(0)
    tid = "02691156"
    splits = {"train": ["a", "b"], "val": ["c"], "test": ["d"]}
    json.dump([{"taxonomy_id": tid, "taxonomy_name": "airplane", **splits}], open(root / "PCN.json", "w"))
    for split, ids in splits.items():
        for mid in ids:
            views = 8 if split == "train" else 1
            for v in range(views):
                path = root / split / "partial" / tid / mid / f"{v:02d}.pcd"
                path.parent.mkdir(parents=True, exist_ok=True)
                write_pcd(path, rng.uniform(-0.5, 0.5, (partial_sizes[v % 2], 3)) + 0.01, binary=bool(v % 2))
            path = root / split / "complete" / tid / f"{mid}.pcd"
            path.parent.mkdir(parents=True, exist_ok=True)
            write_pcd(path, rng.uniform(-0.5, 0.5, (complete_points, 3)), binary=binary_complete)
    return root


def write_shapenet_tree(root, n=3):
    """A hand-written ShapeNet-55 tree: ``n`` off-centre 8192-point ``.npy`` clouds, all in train.txt, the first
    in test.txt. Returns (split folder, cloud folder)."""
    rng = np.random.default_rng(0)
    pc = root / "shapenet_pc"
    pc.mkdir()
    names = [f"0269115{i}-model{i}x.npy" for i in range(n)]
    for name in names:
        np.save(pc / name, (rng.normal(size=(8192, 3)) * 3 + 5).astype(np.float32))  # off-centre, scaled
    split = root / "ShapeNet-55"
    split.mkdir()
    (split / "train.txt").write_text("\n".join(names) + "\n")
    (split / "test.txt").write_text(names[0] + "\n")
    return split, pc
