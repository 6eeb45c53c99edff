"""What the CLI tests of bad input share: the commands they start from and how they read stderr and the disk."""

import re

SCAN = ["scan", "--object", "rocket", "--size", "10", "--views", "1"]
MAKE_DATA = ["--objects-per-class", "3", "--classes", "rocket", "--camera-views", "1", "--lidar-views", "0"]
RUN = ["run", "--object", "rocket", "--size", "10", "--planner", "random", "--camera", "32x24"]
BENCH = ["benchmark", "--suite", "tiny", "--planners", "random"]

PROGRESS = re.compile(r"\d+%\|.*\| *\d+/\d+ \[")  # a tqdm bar a command drew before it failed


def snapshot(folder):
    """Every path under ``folder`` with its bytes (None for a folder)."""
    return {p: (None if p.is_dir() else p.read_bytes()) for p in sorted(folder.rglob("*"))}


def one_line(err: str) -> list[str]:
    return [line for line in re.split(r"[\r\n]", err) if line.strip() and not PROGRESS.search(line)]
