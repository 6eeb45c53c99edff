"""Bounds on every number a user gives, shared by the commands and the Python API.

Each bound is what a 24 GB laptop holds with room to spare; a value beyond it is a :class:`LimitError` that names
the value, the range and why, before any work. A number of worker processes beyond the machine's cores is clamped
with a one-line warning (:func:`clamp_jobs`).

>>> check_count("--seeds", 5, MAX_SEEDS)
5
"""

from __future__ import annotations

import math
import numbers
import os

from prednbv.errors import ConfigError

MAX_PIXELS = 4096 * 4096
"""Rays of one capture (a camera's width x height, a LiDAR's channels x azimuth steps); every ray holds
its direction, hit and labels while cast, so the bound keeps one capture well under a GB or two."""
MAX_SIDE = 4096
"""Pixels along one side of a depth image."""
MAX_POINTS = 1_000_000
"""Points a user asks for at once (surface samples, observation rows)."""
MAX_NUM_INPUT = 16_384
"""Points fed to PoinTr (its FPS and kNN hold num_input² distances; PCN's complete clouds have 16384)."""
MAX_OBSTACLES = 64
"""Random obstacles around one target (placement tries grow with the count)."""
MAX_SEEDS = 1000
"""Seeds per planner and object in one benchmark."""
MAX_OBJECTS_PER_CLASS = 100_000
"""Objects per class in one generated dataset."""
MAX_SIZE = 100_000.0
"""Metres across one target (100 km; beyond, float32 ray casting loses the surface)."""
MAX_SEED = 2**63 - 1
"""Largest seed (numpy's SeedSequence takes any non-negative integer; 64 bits is what a file stores)."""
MAX_JOBS = 1024
"""Worker processes asked for at most; more than the cores are clamped to the cores."""


class LimitError(ConfigError):
    """A number is outside the range prednbv accepts (negative, not whole, not finite, or beyond a bound)."""


def check_count(name: str, value, high: int, low: int = 1, why: str = "", error=None) -> int:
    """``value`` as an int in ``low..high``; LimitError naming ``name``, the range and ``why`` otherwise."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value) \
            or not float(value).is_integer() or not low <= value <= high:
        reason = f" ({why})" if why else ""
        raise (error or LimitError)(f"{name} must be a whole number from {low} to {high:_}{reason}, got {value!r}")
    return int(value)


def check_seed(name: str, value, error=None) -> int:
    """A seed: a whole number from 0 to 2**63 - 1."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not 0 <= value <= MAX_SEED:
        raise (error or LimitError)(f"{name} must be a non-negative integer, got {value!r} (seeds are 0 to 2**63 - 1)")
    return int(value)


def check_size(name: str, value, error=None) -> float | None:
    """None, or a positive finite number of metres up to :data:`MAX_SIZE`."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not (
            math.isfinite(value) and 0 < value <= MAX_SIZE):
        raise (error or LimitError)(f"{name} must be a positive number of metres up to {MAX_SIZE:g}, got {value!r}")
    return float(value)


def check_rays(name: str, width, height, error=None) -> tuple[int, int]:
    """A capture of ``width`` x ``height`` rays: each from 1 to :data:`MAX_SIDE`, at most :data:`MAX_PIXELS`."""
    for v in (width, height):
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v) \
                or not float(v).is_integer() or v < 1:
            raise (error or LimitError)(f"{name}: need a resolution of at least 1x1 pixels, got {width}x{height}")
    if max(width, height) > MAX_SIDE or width * height > MAX_PIXELS:
        raise (error or LimitError)(f"{name} {int(width)}x{int(height)} is too large: at most {MAX_SIDE}x{MAX_SIDE} "
                         f"({MAX_PIXELS:_} rays per capture)")
    return int(width), int(height)


def check_type(name: str, value, kind: type, hint: str = ""):
    """``value`` if it is a ``kind``; ConfigError naming what was given (None, a dict, ...) and ``hint``."""
    if not isinstance(value, kind):
        raise ConfigError(f"{name} must be a {kind.__name__}, got {type(value).__name__}"
                          + (f"; {hint}" if hint else ""))
    return value


def clamp_jobs(jobs, warn=None, cores: int | None = None) -> int:
    """``jobs`` worker processes, clamped to the machine's cores (with a one-line ``warn``); LimitError for a
    value that is not a whole number from 1 to :data:`MAX_JOBS`."""
    jobs = check_count("--jobs", jobs, MAX_JOBS)
    cores = cores or _cores()
    if jobs > cores:
        (warn or _stderr)(f"warning: --jobs {jobs} is more than the {cores} cores here; running {cores}")
        return cores
    return jobs


def _cores() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def _stderr(message: str) -> None:
    import sys

    print(message, file=sys.stderr)
