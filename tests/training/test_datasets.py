"""PCN and ShapeNet-55 loaders on tiny trees: official semantics and clear errors on bad data."""

import numpy as np
import pytest
import torch

from prednbv.errors import DatasetError
from prednbv.io import write_pcd
from prednbv.training.datasets import PCNDataset, RandomMirrorPoints, RandomSamplePoints, UpSamplePoints
from prednbv.training.shapenet55 import SHAPENET_TEST_CENTRES, ShapeNet55Dataset, seprate_point_cloud


def test_pcn_items_zero_padding_and_views(tmp_path, pcn_tree):
    root = pcn_tree(tmp_path)
    train = PCNDataset(root, "train", mirror_axes=None)
    assert len(train) == 2
    seen = set()
    for epoch in range(12):
        train.set_epoch(epoch)
        tid, mid, (partial, gt) = train[0]
        assert (tid, mid) == ("02691156", "a") and partial.shape == (2048, 3) and gt.shape == (16384, 3)
        zeros = int((partial.abs().sum(dim=1) == 0).sum())
        seen.add(zeros)
    assert seen == {2048 - 700, 0}  # ascii views of 700 points are zero-padded, binary views of 3000 are cut


def test_pcn_val_reads_view_00_only(tmp_path, pcn_tree):
    root = pcn_tree(tmp_path)
    val = PCNDataset(root, "val")
    assert val.n_renderings == 1 and val.mirror is None
    a, b = val[0][2][0], val[0][2][0]
    assert torch.equal(a, b)  # same epoch, same draw: reproducible


def test_pcn_complete_must_have_16384_points(tmp_path, pcn_tree):
    root = pcn_tree(tmp_path, complete_points=16383)
    with pytest.raises(DatasetError, match="16384 points, got 16383"):
        PCNDataset(root, "train")[0]


def test_pcn_missing_files_are_listed(tmp_path, pcn_tree):
    root = pcn_tree(tmp_path)
    (root / "train" / "partial" / "02691156" / "b" / "03.pcd").unlink()
    with pytest.raises(DatasetError, match="(?s)1 file.*b/03.pcd"):
        PCNDataset(root, "train")


def test_pcn_bad_files(tmp_path, pcn_tree):
    root = pcn_tree(tmp_path)
    with pytest.raises(DatasetError, match="PCN.json"):
        PCNDataset(tmp_path / "nowhere", "train")
    empty = root / "val" / "partial" / "02691156" / "c" / "00.pcd"
    write_pcd(empty, np.zeros((0, 3)))
    with pytest.raises(DatasetError, match="00.pcd.*empty"):
        PCNDataset(root, "val")[0]
    empty.write_bytes(b"not a pcd")
    with pytest.raises(DatasetError, match="cannot read"):
        PCNDataset(root, "val")[0]


def test_pcn_nan_policy(tmp_path, pcn_tree):
    root = pcn_tree(tmp_path)
    pts = np.random.default_rng(1).uniform(-0.5, 0.5, (100, 3))
    pts[:7, 1] = np.nan
    write_pcd(root / "test" / "partial" / "02691156" / "d" / "00.pcd", pts)
    test = PCNDataset(root, "test")
    partial = test[0][2][0]
    assert int((partial.abs().sum(dim=1) > 0).sum()) == 93 and test.dropped_points == 7
    gt = np.random.default_rng(2).uniform(-0.5, 0.5, (16384, 3))
    gt[5] = np.inf
    write_pcd(root / "test" / "complete" / "02691156" / "d.pcd", gt)
    with pytest.raises(DatasetError, match="NaN or inf"):
        test[0]


def test_transforms():
    rng = np.random.default_rng(0)
    pts = rng.normal(size=(10, 3)).astype(np.float32)
    out = RandomSamplePoints(16)(pts, rng)
    assert out.shape == (16, 3) and np.all(out[10:] == 0)
    up = UpSamplePoints(25)(pts, rng)
    assert up.shape == (25, 3) and {tuple(p) for p in up} == {tuple(p) for p in pts}
    mirror = RandomMirrorPoints((0, 2))
    counts = {}
    for _ in range(400):
        counts[tuple(mirror.signs(rng))] = counts.get(tuple(mirror.signs(rng)), 0) + 1
    assert set(counts) == {(-1, 1, -1), (-1, 1, 1), (1, 1, -1), (1, 1, 1)}


def test_shapenet_parsing_and_pc_norm(tmp_path, shapenet_tree):
    split, pc = shapenet_tree(tmp_path)
    data = ShapeNet55Dataset(split, pc, "train")
    tid, mid, gt = data[1]
    assert (tid, mid) == ("02691151", "model1x") and gt.shape == (8192, 3)
    np.testing.assert_allclose(gt.mean(dim=0).numpy(), 0.0, atol=1e-5)
    assert abs(float(gt.norm(dim=1).max()) - 1.0) < 1e-6


def test_seprate_point_cloud_counts_and_nearest_removed():
    rng = np.random.default_rng(0)
    xyz = torch.from_numpy(rng.uniform(-1, 1, (2, 8192, 3)).astype(np.float32))
    inp, crop = seprate_point_cloud(xyz, 2048, rng, fixed_points=SHAPENET_TEST_CENTRES[0])
    assert inp.shape == (2, 8192 - 2048, 3) and crop.shape == (2, 2048, 3)
    centre = torch.tensor([1.0, 1.0, 1.0])
    assert (crop[0] - centre).norm(dim=1).max() <= (inp[0] - centre).norm(dim=1).min()
    inp, crop = seprate_point_cloud(xyz, (2048, 6144), rng)
    assert inp.shape == (2, 2048, 3) and crop.shape == (2, 2048, 3)
    padded, _ = seprate_point_cloud(xyz[:1], 4096, rng, padding_zeros=True)
    assert padded.shape == (1, 8192, 3) and int((padded[0].abs().sum(dim=1) == 0).sum()) == 4096


def test_shapenet_partials_and_errors(tmp_path, shapenet_tree):
    split, pc = shapenet_tree(tmp_path)
    _, _, (partial, gt) = ShapeNet55Dataset(split, pc, "test", partial="hard")[0]
    assert partial.shape == (2048, 3) and gt.shape == (8192, 3)
    (split / "test.txt").write_text("02691156-missing.npy\n")
    with pytest.raises(DatasetError, match="missing.npy"):
        ShapeNet55Dataset(split, pc, "test")
    (pc / "02691150-model0x.npy").write_bytes(b"garbage")
    with pytest.raises(DatasetError, match="cannot read"):
        ShapeNet55Dataset(split, pc, "train")[0]
