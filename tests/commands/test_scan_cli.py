import numpy as np
import pytest
import trimesh

from prednbv.cli import main
from prednbv.io import read_points


def test_scan_writes_points_snapshot_and_view(tmp_path):
    box = trimesh.creation.box((4.0, 2.0, 2.0))
    box.export(tmp_path / "box.stl")
    assert main(["scan", "--mesh", str(tmp_path / "box.stl"), "--views", "4", "--out", str(tmp_path / "out")]) == 0
    out = tmp_path / "out"
    target = read_points(out / "target.ply")
    np.testing.assert_allclose(read_points(out / "target.pcd"), target, atol=1e-5)
    # every point lies on the box, which load_mesh put on the ground at the origin
    assert (target.min(axis=0) >= [-2 - 1e-4, -1 - 1e-4, -1e-4]).all()
    assert (target.max(axis=0) <= [2 + 1e-4, 1 + 1e-4, 2 + 1e-4]).all()
    assert (out / "snapshot.png").read_bytes()[:4] == b"\x89PNG"
    assert "plotly" in (out / "scene.html").read_text()[:200000].lower()


def test_scan_is_deterministic(tmp_path):
    args = ["scan", "--object", "rocket", "--views", "2", "--sensor", "lidar", "--seed", "5"]
    assert main(args + ["--out", str(tmp_path / "a")]) == 0
    assert main(args + ["--out", str(tmp_path / "b")]) == 0
    assert (tmp_path / "a" / "scene.pcd").read_bytes() == (tmp_path / "b" / "scene.pcd").read_bytes()


@pytest.mark.parametrize("make, message", [
    (lambda d: d / "missing.obj", "no such file"),
    (lambda d: _write(d / "bad.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), "NaN"),
    (lambda d: _write(d / "empty.ply", "ply\nformat ascii 1.0\nelement vertex 0\nend_header\n"), "mesh"),
    (lambda d: _write(d / "mesh.dae", "<xml/>"), "unknown mesh extension"),
])
def test_bad_mesh_gives_one_line_error(tmp_path, capsys, make, message):
    path = make(tmp_path)
    assert main(["scan", "--mesh", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err and "Traceback" not in err


def test_unknown_class_and_zero_size(tmp_path, capsys):
    assert main(["scan", "--object", "submarine", "--out", str(tmp_path)]) == 2
    assert "airplane" in capsys.readouterr().err  # names the known classes
    assert main(["scan", "--object", "tower", "--size", "0", "--out", str(tmp_path)]) == 2
    assert "size" in capsys.readouterr().err


def _write(path, text):
    path.write_text(text)
    return path


def test_a_successful_scan_prints_its_one_line_and_nothing_from_open3d_or_mesa(tmp_path, capfd, monkeypatch):
    monkeypatch.setenv("XDG_RUNTIME_DIR", str(tmp_path / "missing"))  # what makes GLFW and Mesa complain
    assert main(["scan", "--object", "rocket", "--size", "10", "--views", "1", "--out", str(tmp_path / "o")]) == 0
    out, err = capfd.readouterr()  # file-descriptor level: what native code prints shows up here too
    assert err == "" and len(out.splitlines()) == 1 and out.startswith("rocket-0: ")
    assert (tmp_path / "o" / "snapshot.png").read_bytes()[:4] == b"\x89PNG"


def test_a_mesh_at_a_path_that_is_not_utf8_scans(tmp_path, capsys):
    import os

    folder = tmp_path / os.fsdecode(b"caf\xe9")
    folder.mkdir()
    trimesh.creation.box((4.0, 2.0, 2.0)).export(folder / os.fsdecode(b"b\xe9x.obj"))
    assert main(["scan", "--mesh", str(folder / os.fsdecode(b"b\xe9x.obj")), "--views", "1",
                 "--out", str(tmp_path / "o")]) == 0
    assert capsys.readouterr().out.startswith("b\\xe9x: ")  # the name, printable
    assert len(read_points(tmp_path / "o" / "target.ply")) > 0
