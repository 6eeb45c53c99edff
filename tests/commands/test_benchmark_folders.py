"""A benchmark or training folder that is not as the run left it: another writer, other settings, a hand-edited
record, a killed run's leftovers, a SIGTERM."""

import os

import numpy as np
import pytest
from cli_errors import BENCH, one_line

from prednbv.cli import main
from prednbv.outputs import write_marker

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
