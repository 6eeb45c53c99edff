"""Every bad input a user can give the CLI: exit status 2, one stderr line saying what is wrong and what would be
right, no traceback, and nothing written.

One row per case: an id, the command line (``{out}`` a fresh path, ``{file}`` an existing file, ``{folder}`` an
existing folder, ``{partial}`` a small point cloud), and a piece of the message. Add rows for new commands here.
"""

import os
import pickle
import re
import socket

import numpy as np
import pytest
import torch

from prednbv.cli import main
from prednbv.completion.shipped import DEFAULT_CHECKPOINT
from prednbv.outputs import write_marker

SCAN = ["scan", "--object", "rocket", "--size", "10", "--views", "1"]
MAKE_DATA = ["--objects-per-class", "3", "--classes", "rocket", "--camera-views", "1", "--lidar-views", "0"]
RUN = ["run", "--object", "rocket", "--size", "10", "--planner", "random", "--camera", "32x24"]
BENCH = ["benchmark", "--suite", "tiny", "--planners", "random"]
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

PROGRESS = re.compile(r"\d+%\|.*\| *\d+/\d+ \[")  # a tqdm bar a command drew before it failed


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


def snapshot(folder):
    """Every path under ``folder`` with its bytes (None for a folder)."""
    return {p: (None if p.is_dir() else p.read_bytes()) for p in sorted(folder.rglob("*"))}


def one_line(err: str) -> list[str]:
    return [line for line in re.split(r"[\r\n]", err) if line.strip() and not PROGRESS.search(line)]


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


# --- under a 2 GB address-space limit, in a subprocess ---------------------------------------------------------------

LIMITED = """import resource, sys
resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))
from prednbv.cli import main
sys.exit(main(sys.argv[1:]))
"""

MEMORY_CASES = [
    ("run --camera 8000x8000", RUN + ["--camera", "8000x8000", "--out", "{out}"], "at most 4096x4096"),
    ("complete --num-input 1e8", ["complete", "{partial}", "-o", "{out}.ply", "--num-input", "100000000"],
     "--num-input must be a whole number from 512"),
    ("benchmark --seeds 1e9", BENCH + ["--seeds", "1000000000", "--out", "{out}"],
     "--seeds must be a whole number from 1 to 1_000"),
    ("scan --obstacles 100000", SCAN + ["--obstacles", "100000", "--out", "{out}"],
     "--obstacles must be a whole number from 0 to 64"),
    ("make-data --objects-per-class 1e9", ["make-data", "{out}"] + MAKE_DATA + ["--objects-per-class", "1000000000"],
     "--objects-per-class"),
    ("benchmark --address notahost:99999", BENCH + ["--executor", "ray", "--address", "notahost:99999", "--out",
                                                    "{out}"], "'notahost:99999' is not a Ray address"),
]


def run_limited(argv, timeout=30):
    import subprocess
    import sys

    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    return subprocess.run([sys.executable, "-c", LIMITED, *argv], capture_output=True, text=True, timeout=timeout,
                          env=env)


@pytest.mark.parametrize("argv, message", [pytest.param(*c[1:], id=c[0]) for c in MEMORY_CASES])
def test_unbounded_requests_fail_fast_within_2_gb(tmp_path, places, argv, message):
    before = snapshot(tmp_path)
    done = run_limited([a.format(**places) for a in argv])
    lines = one_line(done.stderr)
    assert done.returncode == 2 and len(lines) == 1 and message in lines[0], done.stderr
    assert snapshot(tmp_path) == before


def test_benchmark_jobs_1000_runs_clamped_to_the_cores_within_2_gb(tmp_path):
    done = run_limited(BENCH + ["--jobs", "1000", "--max-steps", "0", "--out", str(tmp_path / "bench")], timeout=60)
    lines = one_line(done.stderr)
    assert done.returncode == 0 and len(lines) == 1 and lines[0].startswith("warning: --jobs 1000 is more than the "), \
        done.stderr
    assert "2/2 episodes done" in done.stdout


def test_benchmark_jobs_beyond_the_cores_are_clamped_with_one_warning(capsys):
    from prednbv.limits import clamp_jobs

    assert clamp_jobs(3, cores=2) == 2 and clamp_jobs(2, cores=2) == 2
    assert capsys.readouterr().err == "warning: --jobs 3 is more than the 2 cores here; running 2\n"


# --- a full disk ----------------------------------------------------------------------------------------------------

@pytest.fixture
def small_disk(tmp_path):
    import subprocess

    mount = tmp_path / "small"
    mount.mkdir()
    made = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(mount)], capture_output=True)
    if made.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs here (needs root and CAP_SYS_ADMIN): {made.stderr.decode().strip()}")
    yield mount
    subprocess.run(["umount", str(mount)], check=False)


def test_a_full_disk_is_one_line_and_leaves_nothing(small_disk, capsys):
    assert main(SCAN[:3] + ["--size", "10", "--views", "8", "--out", str(small_disk / "scan")]) == 2
    lines = one_line(capsys.readouterr().err)
    assert len(lines) == 1 and "the disk is full" in lines[0], lines
    assert list(small_disk.iterdir()) == []


# --- two writers of one benchmark folder ------------------------------------------------------------------------------

def test_a_second_benchmark_writer_is_refused_while_the_first_holds_the_folder(tmp_path, capsys):
    from prednbv.outputs import lock

    out = tmp_path / "bench"
    out.mkdir()
    write_marker(out, "benchmark", {"objects": ["rocket-0", "tower-1"]})
    with lock(out, "benchmark"):
        assert main(BENCH + ["--max-steps", "0", "--out", str(out)]) == 2
    lines = one_line(capsys.readouterr().err)
    assert len(lines) == 1 and "is being written by another prednbv benchmark" in lines[0], lines
    assert not (out / "episodes").exists()


def test_a_benchmark_folder_of_other_objects_is_refused(tmp_path, capsys):
    out = tmp_path / "bench"
    out.mkdir()
    write_marker(out, "benchmark", {"objects": ["airplane-0"]})
    assert main(BENCH + ["--out", str(out)]) == 2
    assert "was written with other settings (objects:" in capsys.readouterr().err


# --- a hand-edited episode record in a benchmark folder ---------------------------------------------------------------

def _set(path: str, value):
    """An edit of a record's JSON: ``path`` 'coverage' or 'steps.1.pose' set to ``value``."""
    def edit(record: dict) -> None:
        *parents, key = path.split(".")
        for part in parents:
            record = record[int(part) if part.isdigit() else part]
        record[int(key) if key.isdigit() else key] = value
    return edit


IMPOSSIBLE_EDITS = [
    ("coverage 1.5", _set("coverage", 1.5), "field coverage must be a number from 0 to 1, got 1.5"),
    ("points_seen -3", _set("points_seen", -3), "field points_seen must be a whole number >= 0, got -3"),
    ("distance nan", _set("distance", float("nan")), "field distance must be a finite number >= 0, got nan"),
    ("views 2.5", _set("views", 2.5), "field views must be a whole number >= 0, got 2.5"),
    ("collisions -1", _set("collisions", -1), "field collisions must be a whole number >= 0"),
    ("points_seen 'many'", _set("points_seen", "many"), "field points_seen must be a whole number >= 0, got 'many'"),
    ("step coverage -0.1", _set("steps.0.coverage", -0.1), "steps[0]: field coverage must be a number from 0 to 1"),
    ("step pose 3x3", _set("steps.1.pose", np.eye(3).tolist()), "steps[1]: field pose must be a finite 4x4 array"),
    ("step pose inf", _set("steps.0.pose.0.3", float("inf")), "steps[0]: field pose must be a finite 4x4 array"),
    ("step distance decreases", _set("steps.0.distance", 1.5),
     "steps[1]: field distance 1.0 is less than the step before's 1.5 (the distance flown only grows)"),
]


def _episode() -> dict:
    from prednbv.planning.episode import EpisodeRecord, StepRecord

    steps = [StepRecord(step=i, pose=np.eye(4), waypoints=np.zeros((i, 3)), path_length=float(i), distance=float(i),
                        points_seen=10 * (i + 1), new_points=10, coverage=0.1 * (i + 1), index=None, gain=None,
                        max_gain=None, candidates=0, reachable=0, collisions=0, timings={}, wall_s=0.0)
             for i in range(2)]
    record = EpisodeRecord(planner="random", scene="rocket-0", seed=0, points_seen=20, coverage=0.2, distance=1.0,
                           views=2, steps=steps)
    assert EpisodeRecord.from_json(record.to_json()).to_json() == record.to_json()  # the unedited record reads
    return record.to_json()


@pytest.mark.parametrize("edit, message", [pytest.param(*c[1:], id=c[0]) for c in IMPOSSIBLE_EDITS])
def test_a_hand_edited_episode_with_impossible_values_is_refused_naming_the_file(tmp_path, capsys, edit, message):
    import json

    out = tmp_path / "bench"
    episode = out / "episodes" / "rocket-0" / "random-s0.json"
    episode.parent.mkdir(parents=True)
    write_marker(out, "benchmark", {"objects": ["rocket-0", "tower-1"]})
    record = _episode()
    edit(record)
    episode.write_text(json.dumps(record))
    assert main(BENCH + ["--max-steps", "0", "--out", str(out)]) == 2
    lines = one_line(capsys.readouterr().err)
    assert len(lines) == 1 and f"{episode}: {message}" in lines[0] and "correct or delete that file" in lines[0], lines
    assert episode.read_text() == json.dumps(record)  # neither tabulated nor run over
    assert sorted(p.name for p in episode.parent.iterdir()) == ["random-s0.json"]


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


# --- signals and leftovers ------------------------------------------------------------------------------------------

def test_sigterm_ends_every_benchmark_worker(tmp_path):
    import signal
    import subprocess
    import sys
    import time

    psutil = pytest.importorskip("psutil")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    driver = subprocess.Popen([sys.executable, "-m", "prednbv.cli", *BENCH, "--seeds", "2", "--jobs", "2", "--out",
                               str(tmp_path / "bench")], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 20
    workers = []
    while time.monotonic() < deadline and len(workers) < 2:
        workers = [p for p in psutil.Process(driver.pid).children(recursive=True) if "spawn" in " ".join(p.cmdline())]
        time.sleep(0.2)
    assert workers, "the benchmark started no worker processes"
    driver.send_signal(signal.SIGTERM)
    assert driver.wait(timeout=15) == 143
    _, alive = psutil.wait_procs(workers, timeout=10)
    assert not alive, alive


def test_a_resumed_output_loses_the_temporaries_of_a_killed_run(tmp_path):
    from prednbv.outputs import output_folder

    out = tmp_path / "train"
    with output_folder(out, "train", {"model": "x"}, mode="resume"):
        (out / "ckpt-last.pth").write_bytes(b"saved")
    (out / ".ckpt-last.k3j2.tmp.pth").write_bytes(b"half")  # what SIGKILL during a save leaves
    with output_folder(out, "train", {"model": "x"}, mode="resume"):
        assert sorted(p.name for p in out.iterdir() if p.suffix == ".pth") == ["ckpt-last.pth"]
