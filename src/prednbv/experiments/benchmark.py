"""A benchmark: many experiments, each saved as its own episode file, run by local processes or Ray tasks.

Each finished episode is ``OUT/episodes/<object>/<planner>-s<seed>.json`` (:meth:`EpisodeRecord.save`, atomic),
so a rerun skips what is done; an episode saved with other settings (planner options, camera, view budget, ...)
is refused rather than silently reused, and an unreadable one (a run killed while writing) is run again.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import NamedTuple

from prednbv.errors import ConfigError, PredNBVError, RecordError, check_choice
from prednbv.experiments.config import Experiment, SensorConfig, json_equal
from prednbv.planning.episode import EpisodeConfig, EpisodeRecord
from prednbv.planning.episode.record import ImpossibleRecord

EXECUTORS = ("processes", "ray")


class Outcome(NamedTuple):
    """What running the benchmark's episodes gave: the saved records in experiment order, and failures."""

    records: list[EpisodeRecord]
    errors: list[str]
    total: int


def episode_path(out: Path, experiment: Experiment) -> Path:
    return Path(out) / "episodes" / experiment.scene.label / f"{experiment.planner.label}-s{experiment.seed}.json"


def run_one(experiment: Experiment) -> tuple[dict | None, str]:
    """Worker (a local process or a Ray task, anywhere on a cluster): run one episode and return its record as
    JSON, or None and a one-line error. The driver saves it, so workers need no shared file system."""
    from prednbv.experiments.runner import run_experiment

    try:
        return run_experiment(experiment, warn=lambda message: None).to_json(), ""
    except PredNBVError as exc:
        return None, f"{experiment.scene.label} {experiment.planner.label} s{experiment.seed}: {exc}"


def _save(out: Path, experiment: Experiment, result: tuple[dict | None, str]) -> str:
    record, error = result
    path = episode_path(out, experiment)
    if record is None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.with_suffix(".error.txt").write_text(error + "\n")
        return error
    EpisodeRecord.from_json(record).save(path)
    path.with_suffix(".error.txt").unlink(missing_ok=True)
    return ""


def is_done(out: Path, experiment: Experiment, warn=None) -> bool:
    """Whether ``experiment``'s episode is saved under ``out``; ConfigError if it was saved with other settings.
    An unreadable file is reported through ``warn`` and counts as not done (it will be run again)."""
    path = episode_path(out, experiment)
    if not path.is_file():
        return False
    try:
        saved = EpisodeRecord.load(path)
    except ImpossibleRecord as exc:  # a file someone edited: neither tabulated nor run over
        raise ImpossibleRecord(f"{exc}; correct or delete that file to run the episode again") from None
    except RecordError as exc:
        (warn or _stderr)(f"warning: {exc}: running that episode again")
        return False
    wanted = experiment.to_json()
    saved_json = _with_option_history(_with_team_defaults(_with_sensor_defaults(saved.experiment)), path)
    if not json_equal(saved_json, wanted):
        raise ConfigError(f"{path} was run with other settings ({_difference(saved_json, wanted)}); "
                          "use another --out for other settings")
    return True


def _with_sensor_defaults(saved: dict) -> dict:
    """A saved experiment with its sensor's fields completed by their defaults (an episode saved before the
    sensor had a kind, noise and pose error ran a noise-free camera, and resumes as one)."""
    if not isinstance(saved, dict) or not isinstance(saved.get("sensor"), dict):
        return saved
    try:
        return {**saved, "sensor": SensorConfig.from_json(saved["sensor"]).to_json()}
    except PredNBVError:
        return saved


def _with_team_defaults(saved: dict) -> dict:
    """A saved team experiment with the team fields added since completed as :meth:`EpisodeConfig.from_json`
    loads them (their defaults are what ran before them; a team without a schedule flew rounds)."""
    episode = saved.get("episode") if isinstance(saved, dict) else None
    if not isinstance(episode, dict) or episode.get("agents", 1) == 1:
        return saved
    try:
        return {**saved, "episode": EpisodeConfig.from_json(episode).to_json()}
    except PredNBVError:
        return saved


def _with_option_history(saved: dict, path: Path) -> dict:
    """A saved experiment's resolved planner options as today's planner would resolve what it ran: the options
    added since completed by the value it ran with (:data:`~prednbv.planning.prednbv.options.FIELDS_ADDED`), and
    without ``team_effort``, the team's gain per metre while it was a planner option. That never acted off or on a
    single agent; on a team it is the selection 'rate' now, and such an episode is a ConfigError."""
    from prednbv.planning.prednbv.options import FIELDS_ADDED

    planner = saved.get("planner") if isinstance(saved, dict) else None
    resolved = planner.get("resolved") if isinstance(planner, dict) else None
    if not isinstance(resolved, dict):
        return saved
    resolved = json.loads(json.dumps(resolved))
    for key, before in FIELDS_ADDED.items():
        *layers, field = key.split(".")
        node = resolved
        for layer in layers:
            node = node.get(layer) if isinstance(node, dict) else None
        if isinstance(node, dict):
            node.setdefault(field, before)
    episode = saved.get("episode")
    team = isinstance(episode, dict) and episode.get("agents", 1) != 1
    if resolved.pop("team_effort", False) is not False and team:
        raise ConfigError(f"{path} was run with prednbv's option team_effort, now the team selection 'rate' "
                          "(--team-selection rate); use another --out for it")
    return {**saved, "planner": {**planner, "resolved": resolved}}


def _difference(saved: dict, wanted: dict, prefix: str = "") -> str:
    """The first field where two experiment dicts differ, as 'field: saved -> wanted'."""
    for key in sorted(set(saved) | set(wanted)):
        if (key in saved) != (key in wanted):
            return f"{prefix}{key}: {'only in the saved episode' if key in saved else 'not in the saved episode'}"
        a, b = saved.get(key), wanted.get(key)
        if isinstance(a, dict) and isinstance(b, dict):
            if not json_equal(a, b):
                return _difference(a, b, f"{prefix}{key}.")
        elif not json_equal({"v": a}, {"v": b}):
            return f"{prefix}{key}: {a!r} saved, {b!r} asked for"
    return "none"


def run_benchmark(experiments: list[Experiment], out, executor: str = "processes", jobs: int = 1,
                  address: str | None = None, warn=None) -> Outcome:
    """Run every experiment whose episode is not saved under ``out`` (with a progress bar), then load them all.

    executor : 'processes' (``jobs`` local processes; 1 runs in this process) or 'ray' (Ray tasks on the cluster
        at ``address``, or a local Ray instance when None).
    """
    from tqdm import tqdm

    check_choice("executor", executor, EXECUTORS)
    jobs = check_jobs(jobs, warn)
    out = Path(out)
    todo = [e for e in experiments if not is_done(out, e, warn)]
    bar = tqdm(total=len(experiments), initial=len(experiments) - len(todo), desc="episodes", unit="ep",
               file=sys.stderr, dynamic_ncols=True)
    errors = []
    for experiment, result in (_ray_map(todo, address) if executor == "ray" else _process_map(todo, jobs)):
        errors.append(_save(out, experiment, result))
        bar.update()
    bar.close()
    paths = [episode_path(out, e) for e in experiments]
    return Outcome([EpisodeRecord.load(p) for p in paths if p.is_file()], [e for e in errors if e], len(experiments))


def check_jobs(jobs, warn=None) -> int:
    """``jobs`` clamped to the cores (:func:`prednbv.limits.clamp_jobs`)."""
    from prednbv.limits import clamp_jobs

    return clamp_jobs(jobs, warn)


def _init_worker() -> None:
    """Each worker: one thread, headless EGL, default SIGINT/SIGTERM (the driver ends them), and killed by the
    kernel when the driver dies (Linux ``PR_SET_PDEATHSIG``), so that no worker outlives its benchmark."""
    import signal

    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ.setdefault("EGL_PLATFORM", "surfaceless")
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the whole group; the driver ends the workers
    if sys.platform.startswith("linux"):
        import ctypes

        ctypes.CDLL(None).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG


def _process_map(todo: list[Experiment], jobs: int):
    """Yield (experiment, result of :func:`run_one`) as each finishes, ``jobs`` processes at a time."""
    if jobs == 1 or len(todo) <= 1:
        yield from ((e, run_one(e)) for e in todo)
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    pool = ProcessPoolExecutor(min(jobs, len(todo)), mp_context=multiprocessing.get_context("spawn"),
                               initializer=_init_worker)
    try:
        futures = {pool.submit(run_one, e): e for e in todo}
        yield from ((futures[f], f.result()) for f in as_completed(futures))
    except BaseException:  # an error, Ctrl-C, SIGTERM (prednbv.cli.Terminated), or the consumer stopped early
        _end_workers(pool)
        raise
    pool.shutdown()


def _end_workers(pool) -> None:
    """Kill ``pool``'s worker processes and wait for them, so none is left running."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.kill()
    for process in processes:
        process.join(timeout=10)


def _ray_map(todo: list[Experiment], address: str | None):
    """Yield (experiment, result of :func:`run_one`) as each Ray task finishes (one CPU per task)."""
    try:
        import ray
    except ImportError:
        raise ConfigError("--executor ray needs Ray: pip install 'prednbv[ray]'") from None
    if not ray.is_initialized():
        from prednbv.experiments.cluster import connect

        connect(address, include_dashboard=False, log_to_driver=False,
                runtime_env={"env_vars": {"OMP_NUM_THREADS": "1", "EGL_PLATFORM": "surfaceless"}})
    task = ray.remote(num_cpus=1)(run_one)
    pending = {task.remote(e): e for e in todo}
    while pending:
        done, _ = ray.wait(list(pending), num_returns=1)
        yield pending.pop(done[0]), ray.get(done[0])


def _stderr(message: str) -> None:
    print(message, file=sys.stderr)
