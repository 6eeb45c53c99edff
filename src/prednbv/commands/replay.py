"""``prednbv replay BAG``: feed every capture of a rosbag2 to a planning session; write the view the planner would
have flown next after each (replay.json) and report.html."""

from __future__ import annotations

from pathlib import Path

from prednbv.commands import next_view

HELP = "replay a rosbag2 (MCAP or sqlite3): the next view Pred-NBV would fly after each capture (JSON, report.html)"


def add_arguments(parser) -> None:
    parser.add_argument("bag", type=Path, help="a rosbag2 folder")
    parser.add_argument("--cloud-topic", help="PointCloud2 topic (default: prednbv's capture topic, else the only one)")
    parser.add_argument("--pose-topic", help="PoseStamped or Odometry topic of the sensor pose (default: prednbv's, "
                                             "else the only one, else TF)")
    parser.add_argument("--depth-topic", help="read depth images (32FC1 or 16UC1) from this Image topic instead of "
                                              "clouds, unprojected with --camera-info-topic's intrinsics")
    parser.add_argument("--camera-info-topic", help="CameraInfo topic for --depth-topic (default: the only one)")
    parser.add_argument("--sensor-frame", help="TF frame of the sensor (default: the cloud's frame)")
    parser.add_argument("--world-frame", default="world", help="the fixed frame (default world)")
    next_view.add_session_arguments(parser)
    parser.add_argument("--out", required=True, type=Path, help="output folder (new)")


def run(args) -> int:
    from prednbv.outputs import claim
    from prednbv.ros import bag as rosbag
    from prednbv.ros.replay import replay, settings_from_meta

    claim(args.out, "replay")
    meta = rosbag.session_meta(args.bag) or {}
    settings = settings_from_meta(meta) if "settings" in meta and args.box is None else \
        next_view.settings_from_args(args)
    sensor = rosbag.sensor_from_json(meta["sensor"]) if "sensor" in meta and args.camera is None else \
        next_view.sensor_from_args(args)
    planner = next_view.planner_from_args(args, meta.get("planner"))
    seed = meta.get("seed", 0) if args.seed is None else args.seed
    answers = [r.to_json() for r in replay(args.bag, planner, sensor, settings, seed, progress=True,
                                           cloud_topic=args.cloud_topic, pose_topic=args.pose_topic,
                                           sensor_frame=args.sensor_frame, world=args.world_frame,
                                           depth_topic=args.depth_topic, info_topic=args.camera_info_topic)]
    next_view.write_answers(args.out, "replay", answers, planner)
    stops = next((a for a in answers if a["stop"]), None)
    print(f"{len(answers)} captures replayed with {planner.name}; "
          + (f"it stops after capture {stops['capture']}: {stops['reason']}" if stops else "it would fly on")
          + f"; wrote {args.out / 'replay.json'} and {args.out / 'report.html'}")
    return 0
