"""``prednbv next-view``: captures from files (PLY/PCD/NPY clouds in the world frame and their sensor poses) in,
the next view out (next_view.json and report.html)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from prednbv.errors import ConfigError, InputFileError

HELP = "the next view for captures from files: clouds (PLY/PCD/NPY, world frame) and poses (TUM or JSON 4x4)"


def add_arguments(parser) -> None:
    parser.add_argument("clouds", type=Path, nargs="+", help="one world-frame cloud per capture, in order")
    parser.add_argument("--poses", type=Path, required=True,
                        help="the sensor poses: a TUM trajectory (timestamp tx ty tz qx qy qz qw per line) or a "
                             "JSON list of 4x4 T_world_sensor, one per cloud")
    add_session_arguments(parser)
    parser.add_argument("--out", required=True, type=Path, help="output folder (new)")


def add_session_arguments(parser) -> None:
    """The flags a session is built from: planner, inspection box, sensor model, seed."""
    parser.add_argument("--planner", default=None, metavar="NAME", help="planner (default prednbv)")
    parser.add_argument("--checkpoint", type=Path, help="PoinTr checkpoint (default: the shipped PoinTr-C)")
    parser.add_argument("--box", type=float, nargs=6, metavar=("XMIN", "YMIN", "ZMIN", "XMAX", "YMAX", "ZMAX"),
                        help="the inspection box around the object, world frame, metres (default: the captures' "
                             "bounding box grown by half)")
    parser.add_argument("--ground", type=float, help="the ground's height (default: the box's floor)")
    parser.add_argument("--camera", metavar="WxH", help="depth-camera model scoring views (default 320x240, 90°)")
    parser.add_argument("--seed", type=int, default=None, help="the planner's seed (default 0)")


def run(args) -> int:
    from prednbv.io import read_points
    from prednbv.outputs import claim
    from prednbv.planning.session import Capture, PlanningSession

    claim(args.out, "next-view")
    poses = read_poses(args.poses)
    if len(poses) != len(args.clouds):
        raise InputFileError(f"{args.poses}: {len(poses)} poses for {len(args.clouds)} clouds; need one per cloud")
    clouds = [read_points(path) for path in args.clouds]
    planner = planner_from_args(args)
    session = PlanningSession(planner, sensor_from_args(args), settings_from_args(args, np.concatenate(clouds)),
                              args.seed or 0)
    for points, pose in zip(clouds, poses, strict=True):
        session.add(Capture.from_cloud(points, pose), pose)
    view = session.next_view()
    from prednbv.ros.replay import Replayed

    answer = Replayed(len(clouds) - 1, 0, len(session.state.observed), view).to_json()
    write_answers(args.out, "next-view", [answer], planner, session)
    print(f"{planner.name}: " + (f"stop ({view.reason})" if view.stop else
                                 f"fly to {np.round(view.pose[:3, 3], 3).tolist()} (gain {view.gain:.3g}, "
                                 f"{len(view.path)} waypoints)") + f"; wrote {args.out / 'next_view.json'}")
    return 0


def read_poses(path: Path) -> list[np.ndarray]:
    """(4, 4) T_world_sensor per capture from a TUM trajectory or a JSON list of 4x4 matrices."""
    from scipy.spatial.transform import Rotation

    from prednbv.geometry import validate_pose

    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputFileError(f"{path}: unreadable poses file ({exc})") from None
    if path.suffix.lower() == ".json":
        try:
            return [validate_pose(T, f"{path} pose {i}") for i, T in enumerate(json.loads(text))]
        except (json.JSONDecodeError, TypeError) as exc:
            raise InputFileError(f"{path}: need a JSON list of 4x4 matrices ({exc})") from None
    poses = []
    for n, line in enumerate(text.splitlines(), 1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        values = line.split()
        try:
            _, tx, ty, tz, qx, qy, qz, qw = map(float, values)
        except ValueError:
            raise InputFileError(f"{path}:{n}: a TUM line is 'timestamp tx ty tz qx qy qz qw', got {line!r}") from None
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = Rotation.from_quat([qx, qy, qz, qw]).as_matrix(), [tx, ty, tz]
        poses.append(T)
    return poses


def planner_from_args(args, default: str | None = None):
    """The planner the flags (or a bag's session) name, with its completer."""
    from prednbv.planning import make_planner, planner_spec

    name = args.planner or default or "prednbv"
    spec = planner_spec(name)
    if spec.needs == "scene":
        raise ConfigError(f"planner {name} needs the true scene; a session fed from outside has none")
    completer = None
    if spec.needs == "completer":
        from prednbv.completion.shipped import default_completer

        completer = default_completer(None if args.checkpoint is None else str(args.checkpoint)).completer
    return make_planner(name, completer=completer)


def sensor_from_args(args):
    from prednbv.experiments.arguments import parse_camera
    from prednbv.sensors import DepthCamera

    return DepthCamera(*parse_camera(args.camera or "320x240"))


def settings_from_args(args, points: np.ndarray | None = None):
    from prednbv.planning.session import SessionSettings

    if args.box is not None:
        box = np.asarray(args.box, dtype=np.float64).reshape(2, 3)
    elif points is not None and len(points):
        lo, hi = points.min(axis=0), points.max(axis=0)
        box = np.stack([lo - (hi - lo) / 4, hi + (hi - lo) / 4])
    else:
        raise ConfigError("need --box XMIN YMIN ZMIN XMAX YMAX ZMAX: the inspection box around the object")
    return SessionSettings.for_box(box, ground=args.ground)


def write_answers(out: Path, command: str, answers: list[dict], planner, session=None) -> None:
    """``answers`` as ``<command>.json`` and a report.html of the last state (observed cloud, next views, paths)."""
    from prednbv.analysis.viz import write_html
    from prednbv.outputs import output_folder

    with output_folder(out, command) as staging:
        (staging / f"{command.replace('-', '_')}.json").write_text(
            json.dumps({"planner": planner.name, "answers": answers}, indent=1))
        write_html(staging / "report.html", _layers(answers, session), title=f"{planner.name}: next views")


def _layers(answers: list[dict], session) -> list:
    from prednbv.analysis.viz import line_layer, points_layer

    layers = []
    if session is not None:
        layers.append(points_layer("observed", session.state.observed.points, "#1f77b4"))
    views = np.array([a["next_view"] for a in answers if a["next_view"] is not None]).reshape(-1, 4, 4)
    if len(views):
        layers.append(points_layer("next views", views[:, :3, 3], "#2ca02c", size=6.0))
    for a in answers:
        if a["path"]:
            layers.append(line_layer(f"path after capture {a['capture']}", np.asarray(a["path"])))
    return layers
