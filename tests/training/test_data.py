"""The generated dataset: PCN layout, normalisation, splits by object, determinism."""

import dataclasses
import json

import numpy as np

from prednbv.io import read_pcd
from prednbv.training.data import make_dataset, pc_norm, split_of


def test_layout_and_category_file(tiny_pcn):
    entries = json.loads((tiny_pcn / "PCN.json").read_text())
    assert [e["taxonomy_name"] for e in entries] == ["airplane", "rocket"]
    for e in entries:
        assert (len(e["train"]), len(e["val"]), len(e["test"])) == (2, 1, 1)
        for split in ("train", "val", "test"):
            for mid in e[split]:
                base = tiny_pcn / split
                assert (base / "complete" / e["taxonomy_id"] / f"{mid}.pcd").is_file()
                assert (base / "partial" / e["taxonomy_id"] / mid / "01.pcd").is_file()
                assert (base / "partial_lidar" / e["taxonomy_id"] / mid / "00.pcd").is_file()


def test_splits_are_by_object(tiny_pcn):
    entries = json.loads((tiny_pcn / "PCN.json").read_text())
    for e in entries:
        ids = e["train"] + e["val"] + e["test"]
        assert len(ids) == len(set(ids))


def test_complete_is_unit_sphere_and_partials_lie_on_it(tiny_pcn, tiny_spec):
    e = json.loads((tiny_pcn / "PCN.json").read_text())[0]
    mid = e["train"][0]
    complete = read_pcd(tiny_pcn / "train" / "complete" / e["taxonomy_id"] / f"{mid}.pcd")
    assert complete.shape == (4096, 3)
    np.testing.assert_allclose(complete.mean(axis=0), 0.0, atol=1e-5)
    assert abs(np.linalg.norm(complete, axis=1).max() - 1.0) < 1e-5
    partial = read_pcd(tiny_pcn / "train" / "partial" / e["taxonomy_id"] / mid / "00.pcd")
    assert len(partial) >= tiny_spec.min_partial_points
    assert np.linalg.norm(partial, axis=1).max() < 1.05  # on the surface, inside the complete cloud's sphere


def test_same_seed_same_bytes(tiny_pcn, tiny_spec, tmp_path):
    spec = dataclasses.replace(tiny_spec, classes=("rocket",))
    make_dataset(tmp_path, spec, progress=False)
    e = json.loads((tiny_pcn / "PCN.json").read_text())[1]
    rel = f"test/partial/{e['taxonomy_id']}/{e['test'][0]}/00.pcd"
    assert (tmp_path / rel).read_bytes() == (tiny_pcn / rel).read_bytes()


def test_pc_norm_and_split_rule():
    pts = np.array([[2.0, 0, 0], [4.0, 0, 0]])
    out, centre, scale = pc_norm(pts)
    np.testing.assert_allclose(out, [[-1, 0, 0], [1, 0, 0]])
    assert centre.tolist() == [3, 0, 0] and scale == 1.0
    splits = [split_of(i, 10, (0.8, 0.1, 0.1)) for i in range(10)]
    assert splits == ["train"] * 8 + ["val", "test"]


def test_shapenetcore_folder_builder(tmp_path, tiny_spec):
    import trimesh

    from prednbv.training.data import mesh_folder_jobs

    src = tmp_path / "ShapeNetCore"
    for i, mesh in enumerate([trimesh.creation.box((2, 1, 0.5)), trimesh.creation.capsule(1.0, 0.3),
                              trimesh.creation.icosphere(2)]):
        folder = src / "02691156" / f"m{i}" / "models"
        folder.mkdir(parents=True)
        mesh.export(folder / "model_normalized.obj")
    out = tmp_path / "rendered"
    spec = dataclasses.replace(tiny_spec, classes=())
    report = make_dataset(out, spec, jobs=mesh_folder_jobs(out, src, spec, up="y"), progress=False)
    assert not report.skipped
    entry = json.loads((out / "PCN.json").read_text())[0]
    assert entry["taxonomy_id"] == "02691156"
    assert (entry["train"], entry["val"], entry["test"]) == (["m0"], ["m1"], ["m2"])
    assert read_pcd(out / "test" / "complete" / "02691156" / "m2.pcd").shape == (4096, 3)
