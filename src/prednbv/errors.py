"""The project's exceptions.

Every error a user can cause raises a subclass of :class:`PredNBVError` whose message says what was wrong and
what would be right. The command-line interface prints it on one line and exits with status 2.
"""


class PredNBVError(Exception):
    """Base class of every error a user of prednbv can cause."""


class InputFileError(PredNBVError):
    """A file is missing, unreadable, corrupt, empty or in an unknown format."""


class InvalidMesh(PredNBVError):
    """A mesh is empty, degenerate, or has non-finite vertices."""


class InvalidPointCloud(PredNBVError):
    """A point cloud is empty, has NaN/inf, or is not (N, 3)."""


class OutputError(PredNBVError):
    """An output path cannot be written: an existing file where a folder is wanted, a read-only place, ..."""


class InvalidPose(PredNBVError):
    """A pose is not a finite rigid transform (4, 4): rotation orthonormal with determinant +1, last row 0 0 0 1."""


class InvalidSensorConfig(PredNBVError):
    """A sensor configuration is impossible (e.g. min_range >= max_range, zero resolution)."""


class InvalidSceneConfig(PredNBVError):
    """A scene or object request is impossible (unknown class, zero size, unknown up axis)."""


class CheckpointError(PredNBVError):
    """A checkpoint cannot be loaded: not a checkpoint, unsafe to load, or for another configuration."""


class ConfigError(PredNBVError):
    """A model, training or planner configuration names something unknown or holds an invalid value."""


class DatasetError(PredNBVError):
    """A dataset file or split list is missing, unreadable or inconsistent."""


class PlanningError(PredNBVError):
    """Planning cannot go on: the sensor never sees the target, a prediction is degenerate, ..."""


class RecordError(PredNBVError):
    """An episode record (``result.json``, a benchmark episode file) that is truncated, of another schema or
    otherwise not what prednbv writes."""


def check_choice(name: str, value, allowed, error: type[PredNBVError] = ConfigError):
    """``value`` if it is one of ``allowed``; else raise ``error`` saying so.

    The message reads ``f"{name} must be one of {', '.join(map(str, allowed))}, got {value!r}"``: what was wrong
    and what would be right, as every error of prednbv does. ``allowed``: any container (a tuple, a registry dict).
    """
    if value in allowed:
        return value
    raise error(f"{name} must be one of {', '.join(map(str, allowed))}, got {value!r}")
