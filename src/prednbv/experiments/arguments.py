"""Command-line arguments shared by ``run``, ``benchmark`` and ``demo``, parsed into typed configs.

Every bad value becomes a one-line :class:`~prednbv.errors.PredNBVError` naming the flag and what it accepts.
"""

from __future__ import annotations

import re
from pathlib import Path

from prednbv.errors import ConfigError
from prednbv.experiments.config import (
    DEFAULT_CAMERA,
    SENSOR_KINDS,
    Experiment,
    PlannerConfig,
    SceneConfig,
    SensorConfig,
)
from prednbv.planning.episode import EpisodeConfig
from prednbv.planning.episode.config import TEAM_JUDGES, TEAM_SCHEDULES, TEAM_SELECTIONS, TEAM_STARTS

MAX_AGENTS = 16
"""The largest team the CLI flies (each round plans every agent's view in turn)."""


def add_scene_arguments(parser) -> None:
    parser.add_argument("--size", type=float, help="rescale the object so its largest side is SIZE metres")
    parser.add_argument("--up", choices=("x", "y", "z"), default="z", help="which axis of the mesh file is up")
    parser.add_argument("--obstacles", default="0", metavar="N|airport",
                        help="number of random obstacles around the object, or 'airport' (hangar + tower)")


def add_episode_arguments(parser, max_steps: int | None = 20, camera: bool = True) -> None:
    parser.add_argument("--checkpoint", type=Path,
                        help="PoinTr checkpoint for the prednbv planner (default: the shipped PoinTr-C)")
    parser.add_argument("--max-steps", type=int, default=max_steps,
                        help=f"views after the first (default {max_steps if max_steps is not None else 'the suite'})")
    if camera:
        parser.add_argument("--camera", default="{}x{}".format(*DEFAULT_CAMERA), metavar="WxH",
                            help="depth-camera resolution, 90° FOV (default {}x{})".format(*DEFAULT_CAMERA))
        add_sensor_arguments(parser)
    parser.add_argument("--agents", type=int, default=1, metavar="N",
                        help="UAVs flying at once on one shared map and prediction (default 1)")
    parser.add_argument("--team-selection", choices=TEAM_SELECTIONS, default=TEAM_SELECTIONS[0],
                        help="how a team picks views: 'joint' (each agent leaves its teammates' views out of its "
                             "targets), 'rate' (as joint, views ranked by gain per metre: the default), "
                             "'independent' (each runs the single-agent planner) or 'greedy' (MAP-NBV's gain less "
                             "effort, over (agent, view) pairs)")
    parser.add_argument("--team-start", choices=TEAM_STARTS, default="spread",
                        help="where a team starts: 'spread' evenly around the object (default) or 'together' "
                             "side by side from one launch point")
    parser.add_argument("--team-schedule", choices=TEAM_SCHEDULES, default="events",
                        help="when a team plans: 'events' (an agent plans as soon as its leg ends; the default) or "
                             "'rounds' (every agent a view, the legs flown at once)")
    parser.add_argument("--team-judge", choices=TEAM_JUDGES, default="round",
                        help="what a team's stop rule judges: 'round' (every N captures, the default), "
                             "'capture' (every capture as it lands; needs --team-schedule events) or 'counted' (as "
                             "round, a quiet judgement counting its N captures in the quiet run)")
    parser.add_argument("--team-hold", type=float, default=0.0, metavar="SHARE",
                        help="an agent whose best view promises under this share of the best with nothing claimed "
                             "does not fly while teammates do (default 0: always flies)")
    parser.add_argument("--team-land-legs", action="store_true",
                        help="when the stop rule stops a team (--team-schedule events), the legs in the air land "
                             "and capture (their distance counted) instead of being left out")
    parser.add_argument("--look-ahead", action="store_true",
                        help="watch each leg while flying it: the sensor looks along it before each piece and the "
                             "rest is re-planned where that shows it blocked (default: legs flown as planned)")
    parser.add_argument("--release", action="store_true",
                        help="start every planner that has one from its 'release' preset: the authors' released "
                             "code (prednbv, prednbv-paper, oracle, observed, basic_nbv)")
    parser.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                        help="set one field of the planners' options, e.g. tau=0.9, consensus.remaining=0 or "
                             "trust=none (a layer off); it goes to every chosen planner that takes it "
                             "(repeatable)")


def add_sensor_arguments(parser, default: str = "camera") -> None:
    """The sensor's flags; each left out keeps ``default``'s value (a suite's sensor for ``benchmark``)."""
    parser.add_argument("--sensor", choices=SENSOR_KINDS, default=None,
                        help=f"'camera' (a depth camera) or 'lidar' (a VLP-16 held level, as on a UAV; default "
                             f"{default})")
    parser.add_argument("--lidar-channels", type=int, metavar="N", help="LiDAR lasers (default 16)")
    parser.add_argument("--lidar-fov", type=float, metavar="DEG", help="LiDAR vertical field of view (default 30)")
    parser.add_argument("--lidar-step", type=float, metavar="DEG", help="LiDAR azimuth step (default 0.2)")
    parser.add_argument("--lidar-tilt", type=float, metavar="DEG",
                        help="LiDAR mount pitch, forward axis down (default 0: level)")
    parser.add_argument("--range-noise", type=float, metavar="FRACTION",
                        help="range noise, standard deviation as a fraction of the range (e.g. 0.01; default 0)")
    parser.add_argument("--dropout", type=float, metavar="P", help="probability a ray returns nothing (default 0)")
    parser.add_argument("--pose-error", metavar="M,DEG",
                        help="per-capture pose error, standard deviations in metres and degrees (e.g. 0.1,1; "
                             "default none)")


_SENSOR_FLAGS = (("sensor", "kind"), ("lidar_channels", "lidar_channels"), ("lidar_fov", "lidar_fov"),
                 ("lidar_step", "lidar_step"), ("lidar_tilt", "lidar_tilt"), ("range_noise", "range_noise"),
                 ("dropout", "dropout"))


def sensor_changes(args) -> dict:
    """The :class:`SensorConfig` fields the sensor flags set (those given only)."""
    changes = {name: getattr(args, flag) for flag, name in _SENSOR_FLAGS if getattr(args, flag, None) is not None}
    if getattr(args, "pose_error", None) is not None:
        changes["pose_error"] = parse_pose_error(args.pose_error)
    return changes


def sensor_from_args(args, base: SensorConfig) -> SensorConfig:
    """``base`` with the sensor flags set; ConfigError for a LiDAR flag on a camera."""
    from dataclasses import replace

    changes = sensor_changes(args)
    sensor = replace(base, **changes)
    lidar_flags = [f"--{k.replace('_', '-')}" for k in changes if k.startswith("lidar_")]
    if sensor.kind != "lidar" and lidar_flags:
        raise ConfigError(f"{', '.join(lidar_flags)} set a LiDAR; add --sensor lidar or drop them")
    return sensor


def parse_pose_error(text) -> tuple[float, float]:
    """'0.1,1' -> (0.1, 1.0): metres and degrees; ConfigError otherwise."""
    parts = str(text).split(",")
    try:
        metres, degrees = (float(p) for p in parts)
    except ValueError:
        raise ConfigError(f"--pose-error must be METRES,DEGREES, e.g. 0.1,1, got {text!r}") from None
    return metres, degrees


def experiment_from_args(args) -> Experiment:
    """The :class:`Experiment` of ``prednbv run``'s arguments."""
    check_seed("--seed", args.seed)
    check_whole("--max-steps", args.max_steps)
    if args.mesh is not None and args.family is not None:
        raise ConfigError(f"--family {args.family} is for a procedural --object class, not a --mesh file; "
                          "drop --family")
    scene = SceneConfig(object_class=args.object, mesh=None if args.mesh is None else str(args.mesh),
                        size=check_size(args.size), up=args.up, obstacles=parse_obstacles(args.obstacles),
                        seed=args.seed, family=args.family)
    planner = PlannerConfig(args.planner, parse_planner_options(args.option, args.release),
                            None if args.checkpoint is None else str(args.checkpoint))
    return Experiment(scene, planner, sensor_from_args(args, SensorConfig(parse_camera(args.camera))),
                      EpisodeConfig(max_steps=args.max_steps, seed=args.seed, **episode_changes(args)))


def episode_changes(args) -> dict:
    """The :class:`EpisodeConfig` fields of the team's flags (:func:`team_changes`) and ``--look-ahead`` (none of
    them at their defaults)."""
    return team_changes(args) | ({"look_ahead": True} if args.look_ahead else {})


def team_changes(args) -> dict:
    """The :class:`EpisodeConfig` fields of ``--agents``, ``--team-selection``, ``--team-start``,
    ``--team-schedule``, ``--team-judge``, ``--team-hold`` and ``--team-land-legs`` (none for a single agent)."""
    from prednbv.limits import check_count

    agents = check_count("--agents", args.agents, MAX_AGENTS, why="UAVs in a team")
    return {} if agents == 1 else {"agents": agents, "selection": args.team_selection, "team_start": args.team_start,
                                   "schedule": args.team_schedule, "team_judge": args.team_judge,
                                   "hold": args.team_hold, "land_legs": args.team_land_legs}


def check_whole(flag: str, value, low: int = 0) -> int:
    if value is not None and value < low:
        raise ConfigError(f"{flag} must be >= {low}, got {value}")
    return value


def check_seed(flag: str, value) -> int:
    """A seed flag: a whole number from 0 (:func:`prednbv.limits.check_seed`)."""
    from prednbv.limits import check_seed as check

    return check(flag, value)


def check_size(size):
    """None, or a positive finite number of metres (at most :data:`prednbv.limits.MAX_SIZE`)."""
    from prednbv.errors import InvalidSceneConfig
    from prednbv.limits import check_size as check

    return check("--size", size, error=InvalidSceneConfig)


def parse_camera(text: str) -> tuple[int, int]:
    """'160x120' -> (160, 120); ConfigError otherwise."""
    match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", str(text))
    if not match or min(int(match[1]), int(match[2])) < 1:
        raise ConfigError(f"--camera must be WIDTHxHEIGHT in pixels, e.g. 160x120, got {text!r}")
    from prednbv.limits import check_rays

    return check_rays("--camera", int(match[1]), int(match[2]))


def parse_obstacles(text) -> int | str:
    """'3' -> 3, 'airport' -> 'airport'; InvalidSceneConfig otherwise."""
    from prednbv.errors import InvalidSceneConfig
    from prednbv.scene.build import OBSTACLE_PRESETS

    if str(text) in OBSTACLE_PRESETS:
        return str(text)
    from prednbv.limits import MAX_OBSTACLES

    if not str(text).isdigit() or int(text) > MAX_OBSTACLES:
        raise InvalidSceneConfig(f"--obstacles must be a number from 0 to {MAX_OBSTACLES} or one of "
                                 f"{', '.join(OBSTACLE_PRESETS)}, got {text!r}")
    return int(text)


def parse_planner_options(items, release: bool = False) -> tuple[tuple[str, object], ...]:
    """['revisit_radius=5', 'gain=pixels'] -> (('revisit_radius', 5), ('gain', 'pixels')); values are read as
    YAML scalars (numbers, none, true/false, words) and type-checked when the planner's options are built."""
    import yaml

    pairs = [("release", True)] if release else []
    for item in items:
        key, sep, value = str(item).partition("=")
        if not sep or not key.strip():
            raise ConfigError(f"--option must be KEY=VALUE, e.g. revisit_radius=5, got {item!r}")
        try:
            parsed = yaml.safe_load(value) if value.strip() else None
        except yaml.YAMLError:
            parsed = value
        pairs.append((key.strip(), parsed))
    return tuple(pairs)
