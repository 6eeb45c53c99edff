"""``prednbv benchmark``: every planner on every object of a suite (or a folder of meshes), the paper's Table II.

Each finished episode is kept as its own JSON file under ``OUT/episodes/<model>/<planner>-s<seed>.json``, so a
rerun skips what is done. Outputs: ``benchmark.md`` (everything below), ``table2.md/.csv`` (points seen by Pred-NBV
and the frontier baseline per model, improvement, per-class means; ``table2_oracle`` and ``table2_observed`` for
those planners), ``planners.md/.csv`` (all planners: coverage, its ratio to the oracle's, AUC of coverage over
views and over distance, views and metres to reach 80/90/95 %, collisions), ``episodes.csv`` and
``curves/<model>.png`` (coverage vs distance, every planner, seed 0).
"""

from __future__ import annotations

import json
import os
import sys
from dataclasses import dataclass
from pathlib import Path

from prednbv.commands.run import (
    DEFAULT_CAMERA,
    PLANNER_NAMES,
    PREDNBV_FAMILY,
    Job,
    add_scene_arguments,
    check_planner,
)

HELP = "run planners on a suite of objects (paper20, tiny) or a folder of meshes; write Table II, curves, AUCs"


@dataclass(frozen=True)
class Suite:
    """A set of procedural models and the episode settings they run with.

    models : (object_class, scene_seed, obstacles) per model; the model is named ``<class>-<scene_seed>``.
    size : largest side of every object in metres (None: each class's realistic scale).
    episode : overrides of :class:`~prednbv.planning.episode.EpisodeConfig` fields, (name, value) pairs.
    """

    models: tuple[tuple[str, int, int | str], ...]
    camera: tuple[int, int] = DEFAULT_CAMERA
    max_steps: int = 20
    size: float | None = None
    episode: tuple[tuple[str, object], ...] = ()


def _paper20() -> Suite:
    counts = {"airplane": 5, "rocket": 5, "tower": 5, "train": 2, "watercraft": 3}
    return Suite(tuple((cls, k, "airport" if cls == "airplane" else 2) for cls, n in counts.items()
                       for k in range(n)))


SUITES = {
    "paper20": _paper20(),
    "tiny": Suite((("rocket", 0, 0), ("tower", 1, 1)), camera=(32, 24), max_steps=2, size=10.0,
                  episode=(("surface_samples", 500), ("map_resolution", 0.5), ("max_free_range", 6.0),
                           ("plan_time", 0.2))),
}
"""``paper20``: the paper's 20 models (5 airplanes with a hangar and a tower, 5 rockets, 5 towers, 2 trains,
3 watercraft, two obstacles each); ``tiny``: two small objects and a 32x24 camera, for tests."""


def add_arguments(parser) -> None:
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--suite", default=None, help=f"a built-in suite: {', '.join(SUITES)} (default paper20)")
    source.add_argument("--meshes", type=Path, help="a folder of mesh files (sub-folder names become classes)")
    parser.add_argument("--planners", nargs="+", default=list(PLANNER_NAMES), metavar="NAME",
                        help=f"planners to compare (default all: {' '.join(PLANNER_NAMES)})")
    parser.add_argument("--seeds", type=int, default=1, help="episodes per planner and model, seeds 0..N-1")
    parser.add_argument("--jobs", type=int, default=1, help="episodes run in parallel processes")
    parser.add_argument("--max-steps", type=int, help="views after the first (default: the suite's)")
    parser.add_argument("--camera", metavar="WxH", help="depth-camera resolution (default: the suite's)")
    parser.add_argument("--checkpoint", type=Path, help="PoinTr checkpoint for prednbv (default: shipped PoinTr-C)")
    parser.add_argument("--release", action="store_true", help="Pred-NBV family: the authors' release settings")
    parser.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                        help="Pred-NBV family: one PredNBVOptions field, e.g. revisit_radius=5 (repeatable)")
    add_scene_arguments(parser)
    parser.set_defaults(obstacles=None)
    parser.add_argument("--out", required=True, type=Path, help="output folder (reruns resume in it)")


# ------------------------------------------------------------------------------------------------------- jobs


def suite_jobs(args) -> list[Job]:
    """Every episode to run, models outermost so that a partial run covers whole models."""
    from prednbv.commands.run import parse_camera, parse_obstacles, parse_planner_options
    from prednbv.errors import ConfigError

    planners = [check_planner(p) for p in dict.fromkeys(args.planners)]
    for name, value in (("--seeds", args.seeds), ("--jobs", args.jobs)):
        if value < 1:
            raise ConfigError(f"{name} must be >= 1, got {value}")
    suite = _suite(args)
    camera = parse_camera(args.camera) if args.camera else suite.camera
    max_steps = suite.max_steps if args.max_steps is None else args.max_steps
    if max_steps < 0:
        raise ConfigError(f"--max-steps must be >= 0, got {max_steps}")
    checkpoint = None if args.checkpoint is None else str(args.checkpoint)
    obstacles = None if args.obstacles is None else parse_obstacles(args.obstacles)
    options = parse_planner_options(args.option, args.release)
    return [Job(planner, None if mesh else cls, mesh, args.size or suite.size, args.up,
                obs if obstacles is None else obstacles, scene_seed, seed, max_steps, camera, 90.0, checkpoint, model,
                suite.episode, cls, options)
            for cls, mesh, scene_seed, obs, model in _models(args, suite)
            for seed in range(args.seeds) for planner in planners]


def _suite(args) -> Suite:
    from prednbv.errors import ConfigError

    if args.meshes is not None:
        return Suite(())
    name = args.suite or "paper20"
    if name not in SUITES:
        raise ConfigError(f"unknown suite {name!r}; choose one of {', '.join(SUITES)} or pass --meshes DIR")
    return SUITES[name]


def _models(args, suite: Suite):
    """(object_class, mesh, scene_seed, obstacles, model name) per model."""
    if args.meshes is None:
        return [(cls, None, k, obs, f"{cls}-{k}") for cls, k, obs in suite.models]
    return [(cls, str(path), 0, 0, model) for cls, path, model in mesh_folder(args.meshes)]


def mesh_folder(folder: Path) -> list[tuple[str, Path, str]]:
    """(class, path, model name) of every mesh file under ``folder``; class = sub-folder name ('mesh' at the top)."""
    from prednbv.errors import InputFileError
    from prednbv.scene.loading import MESH_FORMATS

    if not folder.is_dir():
        raise InputFileError(f"{folder}: no such folder; --meshes needs a folder of mesh files")
    paths = sorted(p for p in folder.rglob("*") if p.is_file() and p.suffix.lower() in MESH_FORMATS)
    if not paths:
        raise InputFileError(f"{folder}: holds no mesh files ({', '.join(MESH_FORMATS)})")
    out = []
    for p in paths:
        rel = p.relative_to(folder)
        cls = rel.parts[0] if len(rel.parts) > 1 else "mesh"
        out.append((cls, p, "_".join(rel.with_suffix("").parts)))
    return out


def episode_path(out: Path, job: Job) -> Path:
    return out / "episodes" / job.model / f"{job.planner}-s{job.seed}.json"


# ---------------------------------------------------------------------------------------------------- running


def run_and_save(job: Job, out: str) -> tuple[str, str]:
    """Worker: run one episode and save its JSON (atomically). Returns (path, error message or '')."""
    from prednbv.commands.run import job_extra, run_job
    from prednbv.errors import PredNBVError

    path = episode_path(Path(out), job)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        record, setup = run_job(job, warn=lambda message: None)
    except PredNBVError as exc:
        path.with_suffix(".error.txt").write_text(f"{type(exc).__name__}: {exc}\n")
        return str(path), f"{job.model} {job.planner} s{job.seed}: {exc}"
    data = {**record.to_json(), **job_extra(job, setup)}
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(data))
    tmp.replace(path)
    path.with_suffix(".error.txt").unlink(missing_ok=True)
    return str(path), ""


def _done(out: Path, job: Job) -> bool:
    """Whether ``job``'s episode is saved; ConfigError if it was saved with other planner options."""
    from prednbv.errors import ConfigError

    path = episode_path(out, job)
    if not path.is_file():
        return False
    saved = json.loads(path.read_text()).get("planner_options") or {}
    if job.planner in PREDNBV_FAMILY and saved != dict(job.planner_options):
        raise ConfigError(f"{path} was run with planner options {saved}, not {dict(job.planner_options)}; "
                          "use another --out for other options")
    return True


def _init_worker() -> None:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ.setdefault("EGL_PLATFORM", "surfaceless")


def run_jobs(jobs: list[Job], out: Path, workers: int) -> list[str]:
    """Run every job whose JSON is missing, ``workers`` at a time, with a progress bar; returns error lines."""
    from tqdm import tqdm

    todo = [j for j in jobs if not _done(out, j)]
    errors: list[str] = []
    bar = tqdm(total=len(jobs), initial=len(jobs) - len(todo), desc="episodes", unit="ep", file=sys.stderr,
               dynamic_ncols=True)
    if workers == 1:
        for job in todo:
            errors.append(run_and_save(job, str(out))[1])
            bar.update()
    else:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed

        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"),
                                 initializer=_init_worker) as pool:
            for future in as_completed([pool.submit(run_and_save, job, str(out)) for job in todo]):
                errors.append(future.result()[1])
                bar.update()
    bar.close()
    return [e for e in errors if e]


# ---------------------------------------------------------------------------------------------------- outputs


def load_records(out: Path, jobs: list[Job]) -> list[dict]:
    """The saved records of ``jobs`` (those that finished), in job order."""
    paths = [episode_path(out, j) for j in jobs]
    return [json.loads(p.read_text()) for p in paths if p.is_file()]


TABLE2_NAMES = {"prednbv": "Pred-NBV", "oracle": "Pred-NBV with the true surface (oracle)",
                "observed": "Pred-NBV with the observed cloud"}
"""Planners compared with the frontier baseline in a Table II each: ``table2.md`` for prednbv,
``table2_<planner>.md`` for the others (the paper's column is Pred-NBV with PoinTr-C)."""


def table2_files(out: Path, summaries) -> dict[str, str]:
    """Write a Table II (Markdown + CSV) for every Pred-NBV-family planner that ran; returns {planner: markdown}."""
    from prednbv import benchmarking as bm

    tables = {}
    for ours in TABLE2_NAMES:
        rows = bm.table2(summaries, ours=ours, baseline="frontier")
        if not rows:
            continue
        means = bm.class_means(rows)
        stem = "table2" if ours == "prednbv" else f"table2_{ours}"
        tables[ours] = bm.table2_markdown(rows, means, ours=TABLE2_NAMES[ours].split(" (")[0])
        (out / f"{stem}.md").write_text(tables[ours])
        bm.write_csv(out / f"{stem}.csv", rows + means)
    return tables


def write_outputs(out: Path, records: list[dict], errors: list[str], title: str) -> str:
    """Write every table, CSV and curve; return the Markdown summary."""
    from prednbv import benchmarking as bm
    from prednbv.reports import plot_comparison

    summaries = bm.summarize(records)
    planners = bm.planner_table(summaries)
    tables = table2_files(out, summaries)
    (out / "planners.md").write_text(bm.planner_markdown(planners))
    bm.write_csv(out / "planners.csv", planners)
    bm.write_csv(out / "episodes.csv", summaries)
    for model in dict.fromkeys(s.model for s in summaries):
        first = [r for r in records if bm.model_name(r) == model and int(r.get("seed", 0)) == 0]
        if first:
            plot_comparison(out / "curves" / f"{model}.png", first, title=model)
    text = f"# {title}\n\n"
    for ours, table in tables.items():
        text += f"## Table II: points seen, {TABLE2_NAMES[ours]} vs the frontier baseline\n\n{table}\n"
    if not tables:
        text += "(Table II needs frontier episodes and prednbv, oracle or observed ones.)\n\n"
    text += f"## All planners (means over episodes)\n\n{bm.planner_markdown(planners)}"
    if errors:
        text += "\n## Episodes that failed\n\n" + "".join(f"- {e}\n" for e in errors)
    (out / "benchmark.md").write_text(text)
    return text


def run(args) -> int:
    jobs = suite_jobs(args)
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    if "prednbv" in args.planners:
        from prednbv.commands._completer import default_completer

        print(f"prednbv planner completer: {default_completer(args.checkpoint).description}", file=sys.stderr)
    errors = run_jobs(jobs, out, min(args.jobs, len(jobs)) or 1)
    records = load_records(out, jobs)
    source = f"meshes in {args.meshes}" if args.meshes else f"suite {args.suite or 'paper20'}"
    text = write_outputs(out, records, errors, f"prednbv benchmark: {source}, {args.seeds} seed(s)")
    print(text)
    print(f"{len(records)}/{len(jobs)} episodes done; tables, CSVs and curves in {out}")
    return 0 if not errors else 1
