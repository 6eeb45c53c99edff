"""Files: point clouds (PCD ascii/binary/binary_compressed, PLY, NPY, plain text), atomic writes, output checks.

Every reader returns ``(N, 3) float64`` points and raises :class:`~prednbv.errors.InputFileError` for a file that
is missing, unreadable or in an unknown format, and :class:`~prednbv.errors.InvalidPointCloud` for one that holds
no points or non-finite values. :func:`atomic_write` makes a file appear whole or not at all;
:func:`check_output_dir` and :func:`check_output_file` let a command refuse an output it cannot write before it
does any work (:class:`~prednbv.errors.OutputError`).
"""

from __future__ import annotations

import os
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from prednbv.errors import InputFileError, InvalidPointCloud, OutputError

POINT_FORMATS = (".ply", ".pcd", ".npy", ".xyz", ".txt")
DTYPE_KINDS = {"U": "strings", "S": "bytes", "b": "booleans", "c": "complex numbers", "V": "structured records",
               "O": "Python objects", "M": "dates", "m": "time spans"}
"""What an array of each numpy dtype kind holds, for the error when points are not numbers."""


def validate_points(points, what: str = "point cloud", allow_empty: bool = False) -> np.ndarray:
    """Return ``points`` as (N, 3) float64, or raise InvalidPointCloud saying what is wrong."""
    raw = np.asarray(points)
    if raw.dtype.kind not in "fiu":
        kind = DTYPE_KINDS.get(raw.dtype.kind, "non-numeric values")
        raise InvalidPointCloud(f"{what} holds {kind} (dtype {raw.dtype}): need a float (N, 3) array of x, y, z "
                                "coordinates")
    arr = raw.astype(np.float64, copy=False)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise InvalidPointCloud(f"{what} must have shape (N, 3), got {arr.shape}")
    if len(arr) == 0 and not allow_empty:
        raise InvalidPointCloud(f"{what} is empty: need at least one point")
    bad = ~np.isfinite(arr).all(axis=1)
    if bad.any():
        raise InvalidPointCloud(f"{what} has {int(bad.sum())} points with NaN or inf coordinates: all must be finite")
    return arr


def read_points(path) -> np.ndarray:
    """Read a point cloud file (.ply, .pcd, .npy, .xyz, .txt). Returns (N, 3) float64."""
    path = _existing(path)
    suffix = path.suffix.lower()
    readers = {".pcd": read_pcd, ".ply": _read_ply, ".npy": _read_npy, ".xyz": _read_text, ".txt": _read_text}
    if suffix not in readers:
        raise InputFileError(f"{path}: unknown point-cloud extension {suffix!r}; use one of {', '.join(POINT_FORMATS)}")
    with library_warnings_captured():
        points = readers[suffix](path)
    return validate_points(points, what=str(path))


@contextmanager
def library_warnings_captured() -> Iterator[list]:
    """Collect the Python warnings libraries raise while reading an input (numpy's "empty input file", torch's
    pickle notes) instead of printing them: the error that follows says what was wrong, on one line. Yields the
    list of caught ``warnings.WarningMessage``."""
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        yield caught


def atomic_write(path, write) -> Path:
    """Call ``write(tmp_path)`` on a hidden file beside ``path``, then rename it onto ``path``: the file appears
    whole or not at all (a crash or Ctrl-C leaves the old file, never half a new one). Creates parent folders.

    The temporary name is unique (two writers never share it) and keeps ``path``'s suffix, so writers that pick a
    format by suffix work; the data is synced before the rename and the file gets the usual permissions (0666 less
    the umask).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=f".tmp{path.suffix}", dir=path.parent)
    os.close(fd)
    tmp = Path(name)
    try:
        write(tmp)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def atomic_write_text(path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; see :func:`atomic_write`."""
    return atomic_write(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))


def check_output_dir(path, what: str = "--out") -> Path:
    """Raise OutputError unless ``path`` is a folder that can be written, or one that can be created.

    Creates nothing: a command calls it before any work, so it fails in a second rather than after an hour.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise OutputError(f"{what} {display(path)} is an existing file, not a folder; pass a folder path")
    _check_writable(path, f"{what} {display(path)}")
    return path


def check_output_file(path, suffixes=(), what: str = "output") -> Path:
    """Raise OutputError unless ``path`` can be written as a file, ending in one of ``suffixes`` if given.

    Creates nothing (see :func:`check_output_dir`).
    """
    path = Path(path)
    suffixes = tuple(suffixes)
    if path.is_dir():
        raise OutputError(f"{what} {display(path)} is an existing folder; pass a file path")
    if suffixes and path.suffix.lower() not in suffixes:
        raise OutputError(f"{what} {display(path)} must end in {' or '.join(suffixes)}, got {path.suffix!r}")
    _check_writable(path.parent, f"{what} {display(path)}")
    return path


def _check_writable(folder: Path, what: str) -> None:
    """The nearest existing ancestor of ``folder`` must be a folder in which a file can be created."""
    existing = folder.absolute()
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        raise OutputError(f"{what}: {display(existing)} is a file, so no folder can be made there; pass a path "
                          "under a folder")
    try:
        fd, probe = tempfile.mkstemp(prefix=".write-test-", dir=existing)
    except OSError as exc:
        raise OutputError(f"{what}: cannot write in {display(existing)} ({exc.strerror}); pass a folder you can "
                          "write to") from None
    os.close(fd)
    os.unlink(probe)


def display(text) -> str:
    """``text`` (a path or a message) printable on any terminal: bytes of a name that are not UTF-8 show as \\xNN."""
    return str(text).encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def native_output_silenced() -> Iterator[None]:
    """Silence what libraries print while inside (Open3D's visualizer log, Mesa's ``XDG_RUNTIME_DIR`` line): both
    what reaches file descriptors 1 and 2 from native code and what Open3D's bindings print through Python's
    ``sys.stdout``. Output printed before is flushed first; C stdio buffers are flushed before leaving."""
    import contextlib
    import ctypes

    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            os.dup2(null.fileno(), 2)
            with contextlib.redirect_stdout(null), contextlib.redirect_stderr(null):
                yield
    finally:
        ctypes.CDLL(None).fflush(None)
        for fd, copy in zip((1, 2), saved, strict=True):
            os.dup2(copy, fd)
            os.close(copy)


def write_points(path, points, binary: bool = True) -> Path:
    """Write (N, 3) points to .ply, .pcd or .npy, creating parent folders. Returns the path.

    The file appears whole or not at all: it is written beside its destination and renamed.
    """
    path = Path(path)
    points = validate_points(points, what="points to write", allow_empty=True)
    suffix = path.suffix.lower()
    writers = {".pcd": lambda p, x: write_pcd(p, x, binary=binary), ".ply": _write_ply, ".npy": _write_npy}
    if suffix not in writers:
        raise InputFileError(f"{path}: cannot write {suffix!r}; use .ply, .pcd or .npy")
    return atomic_write(path, lambda tmp: writers[suffix](tmp, points))


# --- PCD -------------------------------------------------------------------------------------------------------

_PCD_TYPES = {("F", 4): "<f4", ("F", 8): "<f8", ("I", 1): "<i1", ("I", 2): "<i2", ("I", 4): "<i4", ("I", 8): "<i8",
              ("U", 1): "<u1", ("U", 2): "<u2", ("U", 4): "<u4", ("U", 8): "<u8"}


def write_pcd(path, points, binary: bool = False) -> None:
    """Write a PCD v0.7 file with float32 x y z fields, ``DATA ascii`` or ``DATA binary``."""
    points = np.asarray(points, dtype=np.float32).reshape(-1, 3)
    n = len(points)
    header = ("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
              f"COUNT 1 1 1\nWIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\n"
              f"DATA {'binary' if binary else 'ascii'}\n")
    with open(path, "wb") as f:
        f.write(header.encode("ascii"))
        if binary:
            f.write(points.astype("<f4").tobytes())
        else:
            np.savetxt(f, points, fmt="%.8g")


def read_pcd(path) -> np.ndarray:
    """Read the x y z fields of a PCD file (ascii, binary or binary_compressed). Returns (N, 3) float64."""
    path = _existing(path)
    raw = path.read_bytes()
    header, offset = _pcd_header(raw, path)
    fields, n = header["FIELDS"], int(header["POINTS"][0])
    if not {"x", "y", "z"} <= set(fields):
        raise InputFileError(f"{path}: PCD has fields {fields}, need x, y and z")
    dtype = _pcd_dtype(header, path)
    kind = header["DATA"][0].lower()
    body = raw[offset:]
    if kind == "ascii":
        table = _ascii_rows(body, path)
        cols = [_ascii_column(dtype, name) for name in ("x", "y", "z")]
        xyz = table[:n, cols] if table.size else np.zeros((0, 3))
    elif kind == "binary":
        if len(body) < n * dtype.itemsize:
            raise InputFileError(f"{path}: PCD binary data is truncated ({len(body)} bytes for {n} points)")
        rec = np.frombuffer(body, dtype=dtype, count=n)
        xyz = np.column_stack([rec[c] for c in ("x", "y", "z")])
    elif kind == "binary_compressed":
        xyz = _read_with_open3d(path)
    else:
        raise InputFileError(f"{path}: PCD DATA {kind!r} is unknown; expected ascii, binary or binary_compressed")
    return np.asarray(xyz, dtype=np.float64).reshape(-1, 3)


def _pcd_header(raw: bytes, path: Path):
    header, offset = {}, 0
    for line in raw.split(b"\n"):
        offset += len(line) + 1
        text = line.decode("ascii", errors="replace").strip()
        if not text or text.startswith("#"):
            continue
        key, *values = text.split()
        header[key.upper()] = values
        if key.upper() == "DATA":
            break
    required = ("FIELDS", "SIZE", "TYPE", "POINTS", "DATA")
    missing = [k for k in required if k not in header]
    if missing:
        raise InputFileError(f"{path}: not a PCD file (header lacks {', '.join(missing)})")
    return header, offset


def _pcd_dtype(header, path: Path) -> np.dtype:
    counts = [int(c) for c in header.get("COUNT", ["1"] * len(header["FIELDS"]))]
    parts = []
    for name, size, typ, count in zip(header["FIELDS"], header["SIZE"], header["TYPE"], counts, strict=True):
        key = (typ.upper(), int(size))
        if key not in _PCD_TYPES:
            raise InputFileError(f"{path}: PCD field {name} has unsupported TYPE {typ} SIZE {size}")
        parts.append((name if name != "_" else f"_pad{len(parts)}", _PCD_TYPES[key], (count,) if count > 1 else ()))
    return np.dtype(parts)


def _ascii_column(dtype: np.dtype, name: str) -> int:
    col = 0
    for field in dtype.names:
        if field == name:
            return col
        col += int(np.prod(dtype[field].shape or (1,)))
    raise KeyError(name)


def _ascii_rows(body: bytes, path: Path) -> np.ndarray:
    if not body.strip():
        return np.zeros((0, 0))
    try:
        return np.loadtxt(body.decode("ascii").splitlines(), dtype=np.float64, ndmin=2)
    except (ValueError, UnicodeDecodeError) as exc:
        raise InputFileError(f"{path}: PCD ascii data is corrupt ({exc})") from None


# --- PLY, NPY, text ------------------------------------------------------------------------------------------

def _read_ply(path: Path) -> np.ndarray:
    head = path.read_bytes()[:3]
    if head != b"ply":
        raise InputFileError(f"{path}: not a PLY file (it does not start with 'ply')")
    return _read_with_open3d(path)


def _read_with_open3d(path: Path) -> np.ndarray:
    import open3d as o3d

    with _utf8_name(path) as name, native_output_silenced():  # Open3D's "[Open3D WARNING] Read PLY failed" lines
        points = np.asarray(o3d.io.read_point_cloud(name).points)
        if len(points) == 0:
            points = np.asarray(o3d.io.read_triangle_mesh(name).vertices)
    if len(points) == 0:
        raise InvalidPointCloud(f"{path}: no points could be read (empty or corrupt file)")
    return points


@contextmanager
def _utf8_name(path: Path) -> Iterator[str]:
    """A name of ``path`` that Open3D can take (it needs UTF-8): the path itself, or a temporary copy's."""
    if display(path) == str(path):
        yield str(path)
        return
    with tempfile.TemporaryDirectory() as folder:
        copy = Path(folder) / f"copy{path.suffix}"
        copy.write_bytes(path.read_bytes())
        yield str(copy)


def _write_ply(path: Path, points: np.ndarray) -> None:
    """Binary little-endian PLY of double x y z (what Open3D writes; also for no points, which Open3D refuses)."""
    header = (f"ply\nformat binary_little_endian 1.0\nelement vertex {len(points)}\nproperty double x\n"
              "property double y\nproperty double z\nend_header\n")
    with open(path, "wb") as fh:
        fh.write(header.encode("ascii"))
        fh.write(np.ascontiguousarray(points, dtype="<f8").tobytes())


def _read_npy(path: Path) -> np.ndarray:
    try:
        arr = np.load(path, allow_pickle=False)
    except (ValueError, OSError) as exc:
        raise InputFileError(f"{path}: not a readable .npy array ({exc})") from None
    if arr.ndim == 2 and arr.shape[1] > 3:
        arr = arr[:, :3]
    return arr


def _write_npy(path: Path, points: np.ndarray) -> None:
    with open(path, "wb") as f:
        np.save(f, points.astype(np.float32))


def _read_text(path: Path) -> np.ndarray:
    try:
        arr = np.loadtxt(path, dtype=np.float64, ndmin=2)
    except ValueError as exc:
        raise InputFileError(f"{path}: not a table of numbers ({exc})") from None
    if arr.size == 0:
        raise InvalidPointCloud(f"{path}: holds no points (an empty file); need rows of x y z")
    return arr[:, :3] if arr.shape[1] >= 3 else arr


def _existing(path) -> Path:
    path = Path(path)
    if not path.is_file():
        raise InputFileError(f"{path}: no such file")
    return path


def pyplot():
    """``matplotlib.pyplot`` on the Agg backend (files only, no display), imported when a figure is first drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path, **savefig) -> Path:
    """Write a matplotlib figure to ``path`` (its folder made first) and close it. savefig : keyword arguments of
    ``Figure.savefig`` (``dpi=...``). Returns ``Path(path)``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, **savefig)
    pyplot().close(fig)
    return path
