"""Every bad input a user can give the CLI: exit status 2, one stderr line saying what is wrong and what would be
right, no traceback, and nothing written.

One row per case: an id, the command line (``{out}`` a fresh path, ``{file}`` an existing file, ``{folder}`` an
existing folder, ``{partial}`` a small point cloud), and a piece of the message. Add rows for new commands here.
"""

import re

import numpy as np
import pytest
import torch

from prednbv.cli import main
from prednbv.completion.shipped import DEFAULT_CHECKPOINT

SCAN = ["scan", "--object", "rocket", "--size", "10", "--views", "1"]
MAKE_DATA = ["--objects-per-class", "3", "--classes", "rocket", "--camera-views", "1", "--lidar-views", "0"]
CHECKPOINT = str(DEFAULT_CHECKPOINT)
NO_CUDA = not torch.cuda.is_available()

CASES = [
    ("scan --seed -1", SCAN + ["--seed", "-1", "--out", "{out}"], "--seed must be a non-negative integer, got -1"),
    ("scan --voxel -1", SCAN + ["--voxel", "-1", "--out", "{out}"], "--voxel must be a positive number of metres"),
    ("scan --voxel nan", SCAN + ["--voxel", "nan", "--out", "{out}"], "--voxel must be a positive number"),
    ("scan --voxel 0", SCAN + ["--voxel", "0", "--out", "{out}"], "--voxel must be a positive number"),
    ("scan --views 1000000", SCAN + ["--views", "1000000", "--out", "{out}"], "--views must be a whole number from 1 "
                                                                             "to 3600"),
    ("scan --views 0", SCAN + ["--views", "0", "--out", "{out}"], "--views must be a whole number from 1 to 3600"),
    ("scan --size 1e9", ["scan", "--object", "rocket", "--size", "1e9", "--views", "1", "--out", "{out}"],
     "--size must be a positive number of metres up to 100000, got 1000000000.0"),
    ("scan --size 5e4", ["scan", "--object", "rocket", "--size", "5e4", "--views", "1", "--out", "{out}"],
     "the camera saw no point of the target (5e+04 m across) from 1 views: its surface is"),
    ("scan --out FILE", SCAN + ["--out", "{file}"], "is an existing file, not a folder; pass a folder path"),
    ("scan --out FILE/run", SCAN + ["--out", "{file}/run"], "is a file, so no folder can be made there"),
    ("scan --out /proc", SCAN + ["--out", "/proc/prednbv-scan"], "cannot write in /proc"),
    ("make-data FILE", ["make-data", "{file}"] + MAKE_DATA, "ROOT {file} is an existing file, not a folder"),
    ("make-data --resolution 0 5", ["make-data", "{out}", "--resolution", "0", "5"] + MAKE_DATA,
     "need a resolution of at least 1x1 pixels, got 0x5"),
    ("make-data --resolution 16 12", ["make-data", "{out}", "--resolution", "16", "12"] + MAKE_DATA,
     "no object could be rendered: 3 object(s) had fewer than 1 of 40 random camera views that saw "
     "--min-view-points 128 target points at 16x12 pixels"),
    ("complete -o FOLDER", ["complete", "{partial}", "-o", "{folder}"], "is an existing folder; pass a file path"),
    ("complete -o out.xyz", ["complete", "{partial}", "-o", "{out}.xyz"], "must end in .ply or .pcd or .npy, got "
                                                                         "'.xyz'"),
    ("complete -o FILE/out.ply", ["complete", "{partial}", "-o", "{file}/out.ply"], "is a file, so no folder"),
    ("complete --html out.png", ["complete", "{partial}", "-o", "{out}.ply", "--html", "{out}.png"],
     "--html {out}.png must end in .html"),
    pytest.param(["complete", "{partial}", "-o", "{out}.ply", "--device", "cuda"],
                 "device 'cuda': torch sees no CUDA device on this machine", id="complete --device cuda",
                 marks=pytest.mark.skipif(not NO_CUDA, reason="this machine has a CUDA device")),
    ("complete --device banana", ["complete", "{partial}", "-o", "{out}.ply", "--device", "banana"],
     "device 'banana' is not a torch device"),
    ("complete --checkpoint missing", ["complete", "{partial}", "-o", "{out}.ply", "--checkpoint", "{out}.pth"],
     "no such checkpoint file"),
    ("train --set lr=abc", ["train", "--config", "tiny", "--set", "lr=abc"],
     "training config field lr must be a finite number, got 'abc'"),
    ("train --set steps=1.5", ["train", "--config", "tiny", "--set", "steps=1.5"], "steps must be a whole number"),
    ("train --out FILE", ["train", "--config", "tiny", "--out", "{file}"], "--out {file} is an existing file"),
    ("evaluate --max-per-class -1", ["evaluate", "--checkpoint", CHECKPOINT, "--max-per-class", "-1", "-o", "{out}"],
     "--max-per-class must be a whole number >= 0, got -1"),
    ("evaluate --processes 0", ["evaluate", "--checkpoint", CHECKPOINT, "--processes", "0", "-o", "{out}"],
     "--processes must be at least 1, got 0"),
    ("evaluate -o FILE", ["evaluate", "--checkpoint", CHECKPOINT, "-o", "{file}"], "-o {file} is an existing file"),
]

PROGRESS = re.compile(r"\d+%\|.*\| *\d+/\d+ \[")  # a tqdm bar a command drew before it failed


@pytest.fixture
def places(tmp_path):
    (tmp_path / "inputs").mkdir()
    file = tmp_path / "inputs" / "a-file.txt"
    file.write_text("not a folder")
    partial = tmp_path / "inputs" / "partial.xyz"
    np.savetxt(partial, np.random.default_rng(0).normal(size=(600, 3)))
    return {"out": str(tmp_path / "out"), "file": str(file), "folder": str(tmp_path / "inputs"),
            "partial": str(partial)}


@pytest.mark.parametrize("argv, message", [c if hasattr(c, "values") else pytest.param(*c[1:], id=c[0]) for c in CASES])
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, places, capsys, argv, message):
    before = sorted(tmp_path.rglob("*"))
    assert main([arg.format(**places) for arg in argv]) == 2
    err = capsys.readouterr().err
    lines = [line for line in re.split(r"[\r\n]", err) if line.strip() and not PROGRESS.search(line)]
    assert len(lines) == 1, err
    assert lines[0].startswith(f"prednbv {argv[0]}: error: ") and message.format(**places) in lines[0], lines[0]
    assert "Traceback" not in err
    assert sorted(tmp_path.rglob("*")) == before  # nothing half-written, not even an empty folder
