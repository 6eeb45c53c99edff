"""``prednbv run``: one NBV episode of one planner on one object; writes result.json, report.html and PNG plots.

The helpers here (scene/episode arguments, :func:`episode_setup`, :func:`run_job`) are shared by ``benchmark`` and
``demo``.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import NamedTuple

HELP = "fly one NBV episode around an object (mesh file or procedural class); write result.json, report.html, PNGs"

PLANNER_NAMES = ("prednbv", "frontier", "oracle", "random", "observed")
PREDNBV_FAMILY = ("prednbv", "observed", "oracle")
"""Planners built on Pred-NBV's scoring, which ``--option`` / ``--release`` configure."""
DEFAULT_CAMERA = (320, 240)
"""Depth-camera resolution of run, benchmark and demo: fine enough that one view samples every voxel it sees."""
"""Default depth-camera resolution (90° FOV): enough for planning, and an episode takes seconds on 2 cores."""


def add_arguments(parser) -> None:
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--mesh", help="a mesh file (OBJ, PLY, STL, OFF, GLB/GLTF) or a ShapeNetCore model folder")
    source.add_argument("--object", metavar="CLASS", help="a procedural object class, e.g. airplane")
    parser.add_argument("--planner", default="prednbv", metavar="NAME",
                        help=f"one of {', '.join(PLANNER_NAMES)} (default prednbv)")
    add_scene_arguments(parser)
    add_episode_arguments(parser)
    parser.add_argument("--seed", type=int, default=0, help="one seed for the scene and the episode")
    parser.add_argument("--out", required=True, type=Path, help="output folder")


def add_scene_arguments(parser) -> None:
    parser.add_argument("--size", type=float, help="rescale the object so its largest side is SIZE metres")
    parser.add_argument("--up", choices=("x", "y", "z"), default="z", help="which axis of the mesh file is up")
    parser.add_argument("--obstacles", default="0", metavar="N|airport",
                        help="number of random obstacles around the object, or 'airport' (hangar + tower)")


def add_episode_arguments(parser) -> None:
    parser.add_argument("--checkpoint", type=Path,
                        help="PoinTr checkpoint for the prednbv planner (default: the shipped PoinTr-C)")
    parser.add_argument("--max-steps", type=int, default=20, help="views after the first (default 20)")
    parser.add_argument("--camera", default="{}x{}".format(*DEFAULT_CAMERA), metavar="WxH",
                        help="depth-camera resolution, 90° FOV (default {}x{})".format(*DEFAULT_CAMERA))
    parser.add_argument("--fov", type=float, default=90.0, help="horizontal field of view in degrees")
    parser.add_argument("--release", action="store_true",
                        help="Pred-NBV family: every setting of the authors' released code (PredNBVOptions.release)")
    parser.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                        help="Pred-NBV family: set one PredNBVOptions field, e.g. revisit_radius=5 (repeatable)")


class Job(NamedTuple):
    """One episode to run: everything a worker process needs to rebuild the scene, sensor and planner."""

    planner: str
    object_class: str | None = None
    mesh: str | None = None
    size: float | None = None
    up: str = "z"
    obstacles: int | str = 0
    scene_seed: int = 0
    seed: int = 0
    max_steps: int = 20
    camera: tuple[int, int] = DEFAULT_CAMERA
    fov: float = 90.0
    checkpoint: str | None = None
    model: str | None = None
    episode: tuple[tuple[str, object], ...] = ()
    """Overrides of :class:`~prednbv.planning.episode.EpisodeConfig` fields as (name, value) pairs."""
    category: str | None = None
    """The class a model counts under in tables (default ``object_class``, or 'mesh')."""
    planner_options: tuple[tuple[str, object], ...] = ()
    """:class:`~prednbv.planning.prednbv_planner.PredNBVOptions` fields for the Pred-NBV family; a leading
    ('release', True) starts from the authors' release settings."""


def parse_camera(text: str) -> tuple[int, int]:
    """'160x120' -> (160, 120); ConfigError otherwise."""
    from prednbv.errors import ConfigError

    match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", str(text))
    if not match or min(int(match[1]), int(match[2])) < 1:
        raise ConfigError(f"--camera must be WIDTHxHEIGHT in pixels, e.g. 160x120, got {text!r}")
    return int(match[1]), int(match[2])


def parse_obstacles(text) -> int | str:
    """'3' -> 3, 'airport' -> 'airport'; InvalidSceneConfig otherwise."""
    from prednbv.errors import InvalidSceneConfig
    from prednbv.scene.build import OBSTACLE_PRESETS

    if str(text) in OBSTACLE_PRESETS:
        return str(text)
    if not str(text).isdigit():
        raise InvalidSceneConfig(f"--obstacles must be a number >= 0 or one of {', '.join(OBSTACLE_PRESETS)}, "
                                 f"got {text!r}")
    return int(text)


def check_planner(name: str) -> str:
    from prednbv.errors import ConfigError

    if name not in PLANNER_NAMES:
        raise ConfigError(f"unknown planner {name!r}; choose one of {', '.join(PLANNER_NAMES)}")
    return name


def job_from_args(args) -> Job:
    """Validate the command-line arguments into a :class:`Job` (one-line errors for bad values)."""
    from prednbv.errors import ConfigError

    if args.max_steps < 0:
        raise ConfigError(f"--max-steps must be >= 0, got {args.max_steps}")
    if args.seed < 0:
        raise ConfigError(f"--seed must be >= 0, got {args.seed}")
    return Job(check_planner(args.planner), args.object, None if args.mesh is None else str(args.mesh), args.size,
               args.up, parse_obstacles(args.obstacles), args.seed, args.seed, args.max_steps,
               parse_camera(args.camera), args.fov, None if args.checkpoint is None else str(args.checkpoint),
               planner_options=parse_planner_options(args.option, args.release))


def parse_planner_options(items, release: bool = False) -> tuple[tuple[str, object], ...]:
    """['revisit_radius=5', 'gain=pixels'] -> (('revisit_radius', 5), ('gain', 'pixels')), checked by building
    the options once; values are read as YAML scalars (numbers, none, true/false, words)."""
    import yaml

    from prednbv.errors import ConfigError

    pairs = [("release", True)] if release else []
    for item in items:
        key, sep, value = str(item).partition("=")
        if not sep or not key.strip():
            raise ConfigError(f"--option must be KEY=VALUE, e.g. revisit_radius=5, got {item!r}")
        pairs.append((key.strip(), yaml.safe_load(value) if value.strip() else None))
    planner_options(tuple(pairs))
    return tuple(pairs)


def planner_options(pairs):
    """The :class:`~prednbv.planning.prednbv_planner.PredNBVOptions` of ``pairs`` (None when empty)."""
    from dataclasses import fields, replace

    from prednbv.errors import ConfigError
    from prednbv.planning.prednbv_planner import PredNBVOptions

    if not pairs:
        return None
    values = dict(pairs)
    base = PredNBVOptions.release() if values.pop("release", False) else PredNBVOptions()
    known = {f.name for f in fields(PredNBVOptions)}
    unknown = sorted(set(values) - known)
    if unknown:
        raise ConfigError(f"unknown planner option(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}")
    return replace(base, **values)


class EpisodeSetup(NamedTuple):
    """What one episode runs with."""

    scene: object
    planner: object
    sensor: object
    config: object
    completer: str


def episode_setup(job: Job, warn=None) -> EpisodeSetup:
    """Build the scene, sensor, planner and episode config of ``job``."""
    from prednbv.planning import make_planner
    from prednbv.planning.episode import EpisodeConfig
    from prednbv.scene.build import make_scene
    from prednbv.sensors import DepthCamera

    scene = make_scene(object_class=job.object_class, mesh=job.mesh, size=job.size, up=job.up,
                       obstacles=job.obstacles, seed=job.scene_seed, name=job.model)
    sensor = DepthCamera(*job.camera, fov_deg=job.fov)
    completer, description = None, "none"
    if job.planner == "prednbv":
        from prednbv.commands._completer import default_completer

        completer, description = default_completer(job.checkpoint, warn=warn)
    elif job.planner in ("observed", "oracle"):
        description = {"observed": "observed cloud", "oracle": "true surface"}[job.planner]
    config = EpisodeConfig(**{"max_steps": job.max_steps, "seed": job.seed, **dict(job.episode)})
    planner = make_planner(job.planner, completer=completer, scene=scene, options=planner_options(job.planner_options),
                           surface_samples=config.surface_samples)
    return EpisodeSetup(scene, planner, sensor, config, description)


def job_extra(job: Job, setup: EpisodeSetup) -> dict:
    """Fields ``result.json`` carries besides the episode record."""
    return dict(mesh=job.mesh or f"procedural {job.object_class} (seed {job.scene_seed})",
                object_class=job.category or job.object_class or "mesh", model=setup.scene.name,
                completer=setup.completer, camera=list(job.camera), fov_deg=job.fov, obstacles=job.obstacles,
                planner_options=dict(job.planner_options) if job.planner in PREDNBV_FAMILY else {})


def run_job(job: Job, warn=None):
    """Run one episode; returns ``(EpisodeRecord, EpisodeSetup)``."""
    from prednbv.planning.episode import run_episode

    setup = episode_setup(job, warn)
    return run_episode(setup.scene, setup.planner, setup.sensor, setup.config), setup


def run(args) -> int:
    from prednbv.reports import write_report

    job = job_from_args(args)
    record, setup = run_job(job)
    files = write_report(args.out, record, setup.scene, extra=job_extra(job, setup))
    print(f"{record.planner} on {record.scene}: {record.points_seen} points seen, coverage {record.coverage:.3f}, "
          f"{record.distance:.1f} m in {record.views} views, {record.collisions} collisions, {record.wall_s:.1f} s "
          f"({record.stop_reason})")
    print(f"wrote {files.result}, {files.html} and {len(files.plots)} PNG plots in {args.out}")
    return 0
