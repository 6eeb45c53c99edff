"""The generated dataset: PCN layout, normalisation, splits by object, determinism."""

import dataclasses
import json

import numpy as np
import pytest

from prednbv.errors import ConfigError
from prednbv.io import read_pcd
from prednbv.training.data import pc_norm, split_of
from prednbv.training.jobs import make_dataset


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

    from prednbv.training.jobs import mesh_folder_jobs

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


def test_families_are_recorded_and_classic_pins_the_original_objects(tiny_pcn, tiny_spec, tmp_path):
    from prednbv import objects

    families = json.loads((tiny_pcn / "families.json").read_text())
    assert set(families.values()) <= set(objects.families("airplane")) | set(objects.families("rocket"))
    assert len(families) == 8  # every airplane and rocket has a family
    spec = dataclasses.replace(tiny_spec, classes=("rocket",), objects_per_class=3, families="classic")
    make_dataset(tmp_path, spec, progress=False)
    assert set(json.loads((tmp_path / "families.json").read_text()).values()) == {"classic"}
    assert json.loads((tmp_path / "dataspec.json").read_text())["families"] == "classic"


def test_sensor_noise_moves_partials_not_completes(tiny_spec, tmp_path):
    spec = dataclasses.replace(tiny_spec, classes=("rocket",), objects_per_class=3, lidar_views=1)
    noisy = dataclasses.replace(spec, camera_noise=(0.05, 0.1), lidar_noise=(0.05, 0.0))
    make_dataset(tmp_path / "clean", spec, progress=False)
    make_dataset(tmp_path / "noisy", noisy, progress=False)
    make_dataset(tmp_path / "again", noisy, progress=False)
    mid = json.loads((tmp_path / "clean" / "PCN.json").read_text())[0]
    tid, model = mid["taxonomy_id"], mid["train"][0]
    rel = f"train/complete/{tid}/{model}.pcd"
    assert (tmp_path / "clean" / rel).read_bytes() == (tmp_path / "noisy" / rel).read_bytes()
    for kind in ("partial", "partial_lidar"):
        rel = f"train/{kind}/{tid}/{model}/00.pcd"
        assert (tmp_path / "noisy" / rel).read_bytes() == (tmp_path / "again" / rel).read_bytes()  # deterministic
        assert (tmp_path / "noisy" / rel).read_bytes() != (tmp_path / "clean" / rel).read_bytes()
    recorded = json.loads((tmp_path / "noisy" / "dataspec.json").read_text())
    assert recorded["camera_noise"] == [0.05, 0.1] and recorded["lidar_noise"] == [0.05, 0.0]


@pytest.mark.parametrize("field,value", [("camera_noise", (-0.1, 0.0)), ("lidar_noise", (0.0, 1.0)),
                                         ("camera_noise", (0.1,)), ("families", "some")])
def test_bad_noise_and_families_are_config_errors(tiny_spec, field, value):
    with pytest.raises(ConfigError, match=field):
        dataclasses.replace(tiny_spec, **{field: value})


def test_make_data_flags_reach_the_dataspec(tmp_path):
    import json

    from prednbv import cli

    argv = ["make-data", str(tmp_path / "d"), "--objects-per-class", "3", "--classes", "rocket", "--camera-views",
            "1", "--lidar-views", "0", "--families", "classic", "--camera-noise", "0.01", "0.05"]
    assert cli.main(argv) == 0
    spec = json.loads((tmp_path / "d" / "dataspec.json").read_text())
    assert spec["families"] == "classic" and spec["camera_noise"] == [0.01, 0.05] and spec["lidar_noise"] == [0, 0]
