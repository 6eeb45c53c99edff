"""Where an episode ran: the CPU and the versions of the libraries its numbers depend on.

An episode is deterministic on one machine, not across machines: the same seed and code can see other points where
the CPU kernels round differently (benchmarks/HISTORY.md, "sixth sitting"). Episode records carry this so that a
comparison of two runs can tell whether they ran alike.

>>> describe(machine())   # e.g. 'AMD EPYC, Python 3.11.7, numpy 2.4.6, scipy 1.17.1, open3d-cpu 0.20.0, ...'
"""

from __future__ import annotations

import platform
from functools import lru_cache
from importlib import metadata
from pathlib import Path

PACKAGES = ("numpy", "scipy", "open3d-cpu", "open3d", "torch", "trimesh", "ompl", "octomap-python")
"""The distributions whose versions are recorded (those installed)."""


def machine() -> dict:
    """{'cpu': model name, 'python': version, 'packages': {distribution: version}} of this process."""
    cpu, python, packages = _machine()
    return {"cpu": cpu, "python": python, "packages": dict(packages)}


@lru_cache(maxsize=1)
def _machine() -> tuple[str, str, tuple]:
    packages = []
    for name in PACKAGES:
        try:
            packages.append((name, metadata.version(name)))
        except metadata.PackageNotFoundError:
            continue
    return _cpu(), platform.python_version(), tuple(packages)


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def describe(info: dict) -> str:
    """One line for a :func:`machine` dict: 'AMD EPYC, Python 3.11.2, numpy 2.4.6, ...'."""
    packages = ", ".join(f"{name} {version}" for name, version in info.get("packages", {}).items())
    return f"{info.get('cpu', '?')}, Python {info.get('python', '?')}" + (f", {packages}" if packages else "")
