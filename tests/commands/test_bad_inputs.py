"""Every bad input a user can give the CLI: exit status 2, one stderr line saying what is wrong and what would be
right, no traceback, and nothing written.

One row per case: an id, the command line (``{out}`` a fresh path, ``{file}`` an existing file, ``{folder}`` an
existing folder, ``{partial}`` a small point cloud), and a piece of the message. Add rows for new commands here.
"""

import numpy as np
import pytest
import torch
from cli_errors import BENCH, MAKE_DATA, RUN, SCAN, one_line, snapshot

from prednbv.cli import main
from prednbv.completion.shipped import DEFAULT_CHECKPOINT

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
    # numbers beyond what a laptop holds, negative seeds, impossible combinations (prednbv.limits)
    ("run --camera 100000x100000", RUN + ["--camera", "100000x100000", "--out", "{out}"],
     "--camera 100000x100000 is too large: at most 4096x4096"),
    ("benchmark --camera 8000x8000", BENCH + ["--camera", "8000x8000", "--out", "{out}"], "at most 4096x4096"),
    ("benchmark --seeds 1e9", BENCH + ["--seeds", "1000000000", "--out", "{out}"],
     "--seeds must be a whole number from 1 to 1_000"),
    ("benchmark --jobs 100000", BENCH + ["--jobs", "100000", "--out", "{out}"],
     "--jobs must be a whole number from 1 to 1_024"),
    ("benchmark --size 1e30", BENCH + ["--size", "1e30", "--out", "{out}"], "--size must be a positive number of "
                                                                           "metres up to 100000"),
    ("run --seed -1", RUN + ["--seed", "-1", "--out", "{out}"], "--seed must be a non-negative integer, got -1"),
    ("run --mesh --family", ["run", "--mesh", "{file}", "--family", "fighter", "--out", "{out}"],
     "--family fighter is for a procedural --object class, not a --mesh file"),
    ("run --obstacles 100000", RUN + ["--obstacles", "100000", "--out", "{out}"],
     "--obstacles must be a number from 0 to 64"),
    ("scan --obstacles 100000", SCAN + ["--obstacles", "100000", "--out", "{out}"],
     "--obstacles must be a whole number from 0 to 64"),
    ("scan --size 1e30", SCAN[:3] + ["--size", "1e30", "--out", "{out}"], "up to 100000, got 1e+30"),
    ("demo --seed -1", ["demo", "--seed", "-1", "--out", "{out}"], "--seed must be a non-negative integer"),
    ("make-data --data-seed -1", ["make-data", "{out}", "--data-seed", "-1"] + MAKE_DATA,
     "seed (--data-seed) must be a non-negative integer, got -1"),
    ("make-data --min-view-points -1", ["make-data", "{out}", "--min-view-points", "-1"] + MAKE_DATA,
     "(--min-view-points) must be a whole number from 0"),
    ("make-data --objects-per-class 1e9", ["make-data", "{out}"] + MAKE_DATA + ["--objects-per-class", "1000000000"],
     "(--objects-per-class) must be a whole number from 3 to 100_000"),
    ("make-data --resolution 9000 9000", ["make-data", "{out}", "--resolution", "9000", "9000"] + MAKE_DATA,
     "9000x9000 is too large"),
    ("complete --num-input 1e8", ["complete", "{partial}", "-o", "{out}.ply", "--num-input", "100000000"],
     "--num-input must be a whole number from 512 to 16_384"),
    ("evaluate --seed -1", ["evaluate", "--checkpoint", CHECKPOINT, "--seed", "-1", "-o", "{out}"],
     "--seed must be a non-negative integer, got -1"),
    # inputs whose libraries warn before prednbv's error: still one line
    ("complete empty.xyz", ["complete", "{empty_xyz}", "-o", "{out}.ply"], "holds no points"),
    ("complete corrupt.pcd", ["complete", "{corrupt_pcd}", "-o", "{out}.ply"], "no points could be read"),
    ("complete 0-vertex.ply", ["complete", "{zero_ply}", "-o", "{out}.ply"], "no points could be read"),
    ("complete strings.npy", ["complete", "{strings_npy}", "-o", "{out}.ply"],
     "holds strings (dtype <U3): need a float (N, 3) array"),
    ("complete bools.npy", ["complete", "{bools_npy}", "-o", "{out}.ply"], "holds booleans (dtype bool)"),
    # a Ray cluster that is not there: refused in seconds, before Ray retries for minutes (prednbv.experiments.cluster)
    ("benchmark --address garbage", BENCH + ["--executor", "ray", "--address", "garbage", "--out", "{out}"],
     "--address 'garbage' is not a Ray address: pass 'auto', HOST:PORT with a port from 1 to 65535"),
    ("benchmark --address notahost:99999", BENCH + ["--executor", "ray", "--address", "notahost:99999", "--out",
                                                    "{out}"], "'notahost:99999' is not a Ray address"),
    ("benchmark --address CLOSED-PORT", BENCH + ["--executor", "ray", "--address", "127.0.0.1:{closed}", "--out",
                                                 "{out}"],
     ":{closed} (Connection refused); start a cluster with `ray start --head`, or leave out --address"),
    ("complete --checkpoint raw-pickle", ["complete", "{partial}", "-o", "{out}.ply", "--checkpoint", "{pickle}"],
     "is not a readable PyTorch checkpoint"),
    # an output folder holding a user's file is never written into (prednbv.outputs)
    *[(f"{argv[0]} --out USER-FOLDER", [a.replace("{out}", "{user}") for a in argv], "prednbv did not write (mine.txt)")
      for argv in (SCAN + ["--out", "{out}"], RUN + ["--max-steps", "0", "--out", "{out}"],
                   ["make-data", "{out}"] + MAKE_DATA, ["train", "--config", "tiny", "--out", "{out}"],
                   ["evaluate", "--checkpoint", CHECKPOINT, "-o", "{out}"], ["demo", "--out", "{out}"],
                   BENCH + ["--out", "{out}"])],
    ("run --out REPORT-ONLY", RUN + ["--out", "{report_only}"], "prednbv did not write (report.html)"),
    ("scan --out RUN-FOLDER", SCAN + ["--out", "{run_folder}"], "is the output of prednbv run, not scan"),
    ("scan --out NAME-TOO-LONG", SCAN + ["--out", "{out}/" + "n" * 300], "more than the 200 bytes"),
]


@pytest.mark.parametrize("argv, message", [c if hasattr(c, "values") else pytest.param(*c[1:], id=c[0]) for c in CASES])
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, places, capsys, argv, message):
    before = snapshot(tmp_path)
    assert main([arg.format(**places) for arg in argv]) == 2
    err = capsys.readouterr().err
    lines = one_line(err)
    assert len(lines) == 1, err
    assert lines[0].startswith(f"prednbv {argv[0]}: error: ") and message.format(**places) in lines[0], lines[0]
    assert "Traceback" not in err
    assert snapshot(tmp_path) == before  # nothing half-written, nothing replaced, not even an empty folder


# --- the Python API -----------------------------------------------------------------------------------------------

def test_python_api_refuses_bad_values_with_project_errors(tmp_path):
    from prednbv.errors import PredNBVError
    from prednbv.experiments import Experiment, SceneConfig, run_experiment
    from prednbv.scan import scan
    from prednbv.scene.build import make_scene
    from prednbv.sensors import DepthCamera

    scene = make_scene(object_class="rocket", size=10.0)
    (tmp_path / "a-file").write_text("mine")
    cases = [lambda: scene.surface_samples(-5), lambda: scene.surface_samples(10**12),
             lambda: scan(None, DepthCamera(8, 6), np.eye(4)[None], 0.1),
             lambda: scan(scene, None, np.eye(4)[None], 0.1),
             lambda: DepthCamera(8, 6).capture(None, np.eye(4)), lambda: Experiment({"object_class": "rocket"}),
             lambda: run_experiment({"scene": {}}), lambda: DepthCamera(100_000, 100_000),
             lambda: make_scene(object_class="rocket", size=1e30), lambda: SceneConfig(mesh="a.obj", family="x")]
    for case in cases:
        with pytest.raises(PredNBVError):
            case()
    from prednbv.envs.nbv import NBVEnv

    with pytest.raises(PredNBVError, match="max_points must be a whole number from 1 to 1_000_000"):
        NBVEnv(max_points=10**12)
    from prednbv.outputs import claim

    for out in (None, tmp_path / "a-file"):
        with pytest.raises(PredNBVError):
            claim(out, "run")
    assert (tmp_path / "a-file").read_text() == "mine"
