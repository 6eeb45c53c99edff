"""Fixtures of the CLI tests: the files and folders a bad command line points at."""

import pickle
import socket

import numpy as np
import pytest

from prednbv.outputs import write_marker


@pytest.fixture
def places(tmp_path):
    inputs = tmp_path / "inputs"
    inputs.mkdir()
    file = inputs / "a-file.txt"
    file.write_text("not a folder")
    partial = inputs / "partial.xyz"
    np.savetxt(partial, np.random.default_rng(0).normal(size=(600, 3)))
    (inputs / "empty.xyz").write_text("")
    (inputs / "corrupt.pcd").write_bytes(b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 5\n"
                                         b"HEIGHT 1\nPOINTS 5\nDATA binary_compressed\ngarbage")
    (inputs / "zero.ply").write_text("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                                     "property float z\nend_header\n")
    (inputs / "raw.pth").write_bytes(pickle.dumps({"base_model": 1}))
    np.save(inputs / "strings.npy", np.full((600, 3), "1.5"))
    np.save(inputs / "bools.npy", np.ones((600, 3), bool))
    for name in ("user", "report_only", "run_folder"):
        (tmp_path / name).mkdir()
    (tmp_path / "user" / "mine.txt").write_text("a user's notes")
    (tmp_path / "report_only" / "report.html").write_text("<p>a user's report</p>")
    write_marker(tmp_path / "run_folder", "run", files=["result.json"])
    places = {"out": tmp_path / "out", "file": file, "folder": inputs, "partial": partial,
              "empty_xyz": inputs / "empty.xyz", "corrupt_pcd": inputs / "corrupt.pcd", "zero_ply": inputs / "zero.ply",
              "pickle": inputs / "raw.pth", "strings_npy": inputs / "strings.npy", "bools_npy": inputs / "bools.npy",
              "closed": closed_port()}
    return {k: str(v) for k, v in places.items()} | {k: str(tmp_path / k) for k in ("user", "report_only",
                                                                                     "run_folder")}


def closed_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on (bound, then released)."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]
