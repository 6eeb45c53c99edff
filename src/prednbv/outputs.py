"""Output folders a command owns: it writes only into a new (or empty) folder or one it marked as its own.

A command's folder holds :data:`MARKER` (``.prednbv-output.json``: the command, its settings, the files it wrote).
:func:`claim` refuses any other folder before work starts; :func:`output_folder` then writes it:

- ``mode="replace"`` (scan, run, demo, evaluate): everything is written into a hidden staging folder beside the
  output, which replaces it at the end; a failure leaves the disk as it was.
- ``mode="resume"`` (benchmark, train, make-data): written in place under an exclusive lock (a second writer is
  refused), hidden temporary files of an interrupted run are removed first, and a failed run into a folder it
  created removes that folder unless it saved something worth resuming (``keep``, a glob).

>>> with output_folder("runs/scan", "scan") as out:      # doctest: +SKIP
...     write_points(out / "target.ply", points)
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from prednbv.errors import OutputError
from prednbv.io import atomic_write_text, check_output_dir, display

MARKER = ".prednbv-output.json"
"""The file that says which command wrote a folder, with which settings."""
LOCK = ".prednbv-lock"
"""The file a resumable command holds an exclusive ``flock`` on while it writes."""
NAME_MAX = 200
"""Bytes in one name of an output path: file systems take 255, less what the staging folder's name adds."""
TEMPORARY = ".*.tmp*"
"""What :func:`prednbv.io.atomic_write` names its temporary files (left behind only by a killed process)."""


def read_marker(folder) -> dict | None:
    """The marker of ``folder`` (command, settings, files), or None when it has none or an unreadable one."""
    try:
        data = json.loads((Path(folder) / MARKER).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and isinstance(data.get("command"), str) else None


def claim(path, command: str, settings: dict | None = None, what: str = "--out") -> Path:
    """``path`` if ``command`` may write there: a new or empty folder, or one marked as ``command``'s output (with
    equal ``settings`` when given, and no file the marker does not list); OutputError saying why otherwise.
    Creates nothing."""
    if not isinstance(path, (str, os.PathLike)):
        raise OutputError(f"{what} must be a folder path, got {type(path).__name__}")
    path = check_output_dir(path, what)
    long = [part for part in path.parts if len(os.fsencode(part)) > NAME_MAX]
    if long:
        size = len(os.fsencode(long[0]))
        raise OutputError(f"{what} {display(path)}: the name {display(long[0][:24])}... is {size} bytes, more than the "
                          f"{NAME_MAX} bytes an output folder's name may have; pass a shorter path")
    names = sorted(p.name for p in path.iterdir()) if path.is_dir() else []
    if not names:
        return path
    label = f"{what} {display(path)}"
    marker = read_marker(path)
    if marker is None:
        raise OutputError(f"{label} holds files prednbv did not write ({_some(names)}); choose a new or empty "
                          "folder")
    if marker["command"] != command:
        raise OutputError(f"{label} is the output of prednbv {marker['command']}, not {command}; choose another "
                          "folder")
    if settings is not None and _canon(marker.get("settings")) != _canon(settings):
        raise OutputError(f"{label} was written with other settings ({_difference(marker.get('settings'), settings)})"
                          f"; use another {what} for other settings")
    if marker.get("files") is not None:
        foreign = sorted(set(names) - set(marker["files"]) - {MARKER, LOCK})
        if foreign:
            raise OutputError(f"{label} holds files prednbv {command} did not write ({_some(foreign)}); move them "
                              "or choose another folder")
    return path


def write_marker(folder, command: str, settings: dict | None = None, files=None) -> Path:
    """Write ``folder``'s marker (atomically)."""
    data = {"command": command, "settings": settings, "files": None if files is None else sorted(files)}
    return atomic_write_text(Path(folder) / MARKER, json.dumps(_canon(data), indent=1) + "\n")


@contextmanager
def output_folder(path, command: str, settings: dict | None = None, mode: str = "replace", what: str = "--out",
                  keep: str | None = None) -> Iterator[Path]:
    """Yield the folder to write ``command``'s output into (see the module docstring for the two modes)."""
    path = claim(path, command, settings, what)
    created = _missing_parents(path)
    if mode == "replace":
        with _staged(path, command, settings, created) as staging:
            yield staging
        return
    fresh = not path.exists()
    path.mkdir(parents=True, exist_ok=True)
    try:
        with lock(path, command, what):
            for tmp in path.rglob(TEMPORARY):
                tmp.unlink(missing_ok=True)
            write_marker(path, command, settings)
            yield path
    except BaseException:
        if fresh and not (keep and any(path.glob(keep))):
            shutil.rmtree(path, ignore_errors=True)
            _remove_empty(created)
        raise


@contextmanager
def lock(folder, command: str = "prednbv", what: str = "--out") -> Iterator[None]:
    """Hold an exclusive lock on ``folder`` (``flock`` on its :data:`LOCK` file); OutputError at once when another
    process holds it. Released on exit, and by the kernel when the process dies."""
    import fcntl

    fd = os.open(Path(folder) / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            other = os.pread(fd, 64, 0).decode("ascii", "replace").strip()
            raise OutputError(f"{what} {display(folder)} is being written by another prednbv {command}"
                              f"{f' (process {other})' if other else ''}; wait for it or use another {what}") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, str(os.getpid()).encode(), 0)
        yield
        os.ftruncate(fd, 0)
    finally:
        os.close(fd)


@contextmanager
def _staged(path: Path, command: str, settings, created: list[Path]) -> Iterator[Path]:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{path.name}.staging-", dir=path.parent))
    except OSError:
        _remove_empty(created)
        raise
    try:
        yield staging
        write_marker(staging, command, settings, files=[p.name for p in staging.iterdir()])
        replace_folder(staging, path)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        _remove_empty(created)
        raise


def replace_folder(new: Path, out: Path) -> None:
    """Rename ``new`` onto ``out`` (a previous output is moved aside first and removed after)."""
    old = None
    if out.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old.", dir=out.parent))
        os.replace(out, old / "run")
    os.replace(new, out)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def _missing_parents(path: Path) -> list[Path]:
    """The ancestors of ``path`` that do not exist yet, nearest first."""
    return [p for p in Path(path).absolute().parents if not p.exists()]


def _remove_empty(folders: list[Path]) -> None:
    for folder in folders:
        try:
            folder.rmdir()
        except OSError:
            return


def _some(names: list[str]) -> str:
    return ", ".join(display(n) for n in names[:3]) + (" ..." if len(names) > 3 else "")


def _canon(value):
    if isinstance(value, dict):
        return {str(k): _canon(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_canon(v) for v in value]
    if isinstance(value, Path):
        return str(value)
    return value


def _difference(saved, wanted) -> str:
    saved, wanted = _canon(saved) or {}, _canon(wanted) or {}
    for key in sorted(set(saved) | set(wanted)):
        if saved.get(key) != wanted.get(key):
            return f"{key}: {saved.get(key)!r} saved, {wanted.get(key)!r} asked for"
    return "none"
