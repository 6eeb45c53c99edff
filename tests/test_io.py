import numpy as np
import pytest

from prednbv.errors import InputFileError, InvalidPointCloud
from prednbv.io import read_pcd, read_points, write_pcd, write_points


@pytest.fixture
def points():
    return np.random.default_rng(0).normal(size=(100, 3)).astype(np.float32).astype(np.float64)


@pytest.mark.parametrize("name", ["a.ply", "a.pcd", "a.npy"])
def test_round_trip(tmp_path, points, name):
    write_points(tmp_path / name, points)
    np.testing.assert_allclose(read_points(tmp_path / name), points, atol=1e-6)


@pytest.mark.parametrize("binary", [False, True])
def test_pcd_ascii_and_binary(tmp_path, points, binary):
    write_pcd(tmp_path / "a.pcd", points, binary=binary)
    text = (tmp_path / "a.pcd").read_bytes()
    assert (b"DATA binary" in text) == binary
    np.testing.assert_allclose(read_pcd(tmp_path / "a.pcd"), points, atol=1e-6)


def test_pcd_with_extra_fields(tmp_path):
    body = "1 2 3 0.5\n4 5 6 0.7\n"
    header = ("VERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 1\n"
              "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n")
    (tmp_path / "b.pcd").write_text(header + body)
    np.testing.assert_allclose(read_pcd(tmp_path / "b.pcd"), [[1, 2, 3], [4, 5, 6]])


def test_pcd_binary_compressed_is_read(tmp_path, points):
    import open3d as o3d

    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    o3d.io.write_point_cloud(str(tmp_path / "c.pcd"), cloud, compressed=True)
    assert b"binary_compressed" in (tmp_path / "c.pcd").read_bytes()[:400]
    np.testing.assert_allclose(read_points(tmp_path / "c.pcd"), points, atol=1e-6)


def test_missing_file(tmp_path):
    with pytest.raises(InputFileError, match="no such file"):
        read_points(tmp_path / "nope.ply")


def test_unknown_extension(tmp_path):
    (tmp_path / "a.xyzw").write_text("1 2 3\n")
    with pytest.raises(InputFileError, match="unknown point-cloud extension"):
        read_points(tmp_path / "a.xyzw")


def test_not_a_pcd(tmp_path):
    (tmp_path / "a.pcd").write_text("hello\n")
    with pytest.raises(InputFileError, match="not a PCD"):
        read_points(tmp_path / "a.pcd")


def test_empty_and_nan(tmp_path):
    np.save(tmp_path / "e.npy", np.zeros((0, 3)))
    with pytest.raises(InvalidPointCloud, match="empty"):
        read_points(tmp_path / "e.npy")
    np.save(tmp_path / "n.npy", np.array([[0.0, np.nan, 1.0]]))
    with pytest.raises(InvalidPointCloud, match="NaN"):
        read_points(tmp_path / "n.npy")


def test_wrong_shape(tmp_path):
    np.save(tmp_path / "w.npy", np.zeros((4, 2)))
    with pytest.raises(InvalidPointCloud, match=r"\(N, 3\)"):
        read_points(tmp_path / "w.npy")


def test_truncated_binary_pcd(tmp_path, points):
    write_pcd(tmp_path / "t.pcd", points, binary=True)
    data = (tmp_path / "t.pcd").read_bytes()
    (tmp_path / "t.pcd").write_bytes(data[:-50])
    with pytest.raises(InputFileError, match="truncated"):
        read_points(tmp_path / "t.pcd")


def test_atomic_write_leaves_the_old_file_when_the_writer_fails(tmp_path):
    from prednbv.io import atomic_write, atomic_write_text

    target = atomic_write_text(tmp_path / "a.json", "old")

    def broken(tmp):
        tmp.write_text("half")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        atomic_write(target, broken)
    assert target.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["a.json"]
    atomic_write_text(target, "new")
    assert target.read_text() == "new" and (target.stat().st_mode & 0o777) != 0o600  # not mkstemp's mode


def test_output_checks_refuse_files_and_unwritable_places_and_create_nothing(tmp_path):
    from prednbv.errors import OutputError
    from prednbv.io import check_output_dir, check_output_file

    (tmp_path / "file").write_text("x")
    assert check_output_dir(tmp_path / "new" / "run") == tmp_path / "new" / "run"
    assert check_output_file(tmp_path / "new" / "out.ply", (".ply",)) == tmp_path / "new" / "out.ply"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]
    with pytest.raises(OutputError, match="is an existing file, not a folder"):
        check_output_dir(tmp_path / "file")
    with pytest.raises(OutputError, match="is a file, so no folder can be made there"):
        check_output_dir(tmp_path / "file" / "run")
    with pytest.raises(OutputError, match="cannot write in /proc"):
        check_output_dir("/proc/prednbv-run")
    with pytest.raises(OutputError, match="is an existing folder"):
        check_output_file(tmp_path)
    with pytest.raises(OutputError, match=r"must end in \.ply or \.pcd, got '\.xyz'"):
        check_output_file(tmp_path / "out.xyz", (".ply", ".pcd"))
