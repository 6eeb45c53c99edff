import numpy as np
import pytest
import trimesh

from prednbv.errors import InputFileError, InvalidMesh, InvalidSceneConfig
from prednbv.scene.loading import load_mesh


@pytest.fixture
def box():
    return trimesh.creation.box((4.0, 2.0, 1.0))


@pytest.mark.parametrize("ext", ["obj", "ply", "stl", "off", "glb"])
def test_formats_load_onto_the_ground(tmp_path, box, ext):
    box.apply_translation([10, 20, 30])
    box.export(tmp_path / f"box.{ext}")
    mesh = load_mesh(tmp_path / f"box.{ext}")
    np.testing.assert_allclose(mesh.bounds, [[-2, -1, 0], [2, 1, 1]], atol=1e-6)


def test_size_rescales_the_largest_side(tmp_path, box):
    box.export(tmp_path / "box.obj")
    mesh = load_mesh(tmp_path / "box.obj", size=40.0)
    np.testing.assert_allclose(mesh.extents, [40, 20, 10], atol=1e-6)


def test_y_up_file_becomes_z_up(tmp_path):
    tall_in_y = trimesh.creation.box((1.0, 5.0, 2.0))
    tall_in_y.export(tmp_path / "m.obj")
    mesh = load_mesh(tmp_path / "m.obj", up="y")
    np.testing.assert_allclose(mesh.extents, [1, 2, 5], atol=1e-6)
    assert mesh.bounds[0, 2] == pytest.approx(0.0)


def test_x_up_file_becomes_z_up(tmp_path):
    trimesh.creation.box((7.0, 1.0, 2.0)).export(tmp_path / "m.obj")
    np.testing.assert_allclose(load_mesh(tmp_path / "m.obj", up="x").extents[2], 7.0, atol=1e-6)


def test_shapenet_folder(tmp_path, box):
    model = tmp_path / "02691156" / "abc123" / "models"
    model.mkdir(parents=True)
    box.export(model / "model_normalized.obj")
    mesh = load_mesh(tmp_path / "02691156" / "abc123", up="y")
    np.testing.assert_allclose(sorted(mesh.extents), [1, 2, 4], atol=1e-6)


def test_bad_inputs(tmp_path, box):
    with pytest.raises(InputFileError, match="no such file"):
        load_mesh(tmp_path / "missing.obj")
    (tmp_path / "m.xyz").write_text("1 2 3")
    with pytest.raises(InputFileError, match="unknown mesh extension"):
        load_mesh(tmp_path / "m.xyz")
    (tmp_path / "empty.obj").write_text("# nothing\n")
    with pytest.raises((InvalidMesh, InputFileError)):
        load_mesh(tmp_path / "empty.obj")
    (tmp_path / "corrupt.stl").write_bytes(b"\x00\x01garbage" * 3)
    with pytest.raises((InvalidMesh, InputFileError)):
        load_mesh(tmp_path / "corrupt.stl")
    (tmp_path / "nan.obj").write_text("v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    with pytest.raises(InvalidMesh, match="NaN"):
        load_mesh(tmp_path / "nan.obj")
    (tmp_path / "point.obj").write_text("v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\n")
    with pytest.raises(InvalidMesh, match="zero size"):
        load_mesh(tmp_path / "point.obj")
    (tmp_path / "folder").mkdir()
    with pytest.raises(InputFileError, match="ShapeNetCore"):
        load_mesh(tmp_path / "folder")
    box.export(tmp_path / "box.obj")
    with pytest.raises(InvalidSceneConfig, match="size"):
        load_mesh(tmp_path / "box.obj", size=0.0)
    with pytest.raises(InvalidSceneConfig, match="up axis"):
        load_mesh(tmp_path / "box.obj", up="w")


@pytest.mark.parametrize("ext", ["obj", "stl", "glb"])
def test_a_mesh_whose_path_is_not_utf8_loads(tmp_path, box, ext):
    import os

    folder = tmp_path / os.fsdecode(b"caf\xe9")  # Latin-1 bytes: not UTF-8, a str with surrogate escapes
    folder.mkdir()
    path = folder / os.fsdecode(b"b\xe9x." + ext.encode())
    box.export(tmp_path / f"box.{ext}")
    path.write_bytes((tmp_path / f"box.{ext}").read_bytes())
    np.testing.assert_allclose(load_mesh(path).extents, [4.0, 2.0, 1.0])
