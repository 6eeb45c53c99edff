"""Requests no machine can serve (memory, cores, disk): refused in one line before they start, nothing written."""

import os

import pytest
from cli_errors import BENCH, MAKE_DATA, RUN, SCAN, one_line, snapshot

from prednbv.cli import main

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
