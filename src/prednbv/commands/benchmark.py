"""``prednbv benchmark``: planners on every object of a suite (or a folder of meshes): the paper's Table II,
every planner side by side and as ratios to frontier per seed, coverage curves and AUCs
(:mod:`prednbv.analysis.benchmark_report`). Resumable: each finished episode is its own file under
``OUT/episodes``; rerunning with other settings into the same folder is refused."""

from __future__ import annotations

import sys
from pathlib import Path

from prednbv.experiments import SUITES, arguments
from prednbv.experiments.benchmark import EXECUTORS
from prednbv.planning import PLANNERS

HELP = ("run planners on a suite of objects (paper20, real-dev, ...) or a folder of meshes; write Table II, ratios to "
        "frontier, curves")


def add_arguments(parser) -> None:
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--suite", default=None, help=f"a built-in suite: {', '.join(SUITES)} (default paper20)")
    source.add_argument("--meshes", type=Path, help="a folder of mesh files (sub-folder names become classes)")
    parser.add_argument("--planners", nargs="+", default=None, metavar="NAME",
                        help=f"planners to compare (default: the suite's; all: {' '.join(PLANNERS)})")
    parser.add_argument("--seeds", type=int, default=1, help="episodes per planner and object, seeds 0..N-1")
    parser.add_argument("--jobs", type=int, default=1, help="episodes run in parallel local processes")
    parser.add_argument("--executor", choices=EXECUTORS, default="processes",
                        help="'processes' (default: --jobs local processes) or 'ray' (Ray tasks; see --address)")
    parser.add_argument("--address", help="Ray cluster address for --executor ray (default: a local Ray instance)")
    arguments.add_episode_arguments(parser, max_steps=None, camera=False)
    parser.add_argument("--camera", metavar="WxH", help="depth-camera resolution (default: the suite's)")
    arguments.add_sensor_arguments(parser, default="the suite's")
    arguments.add_scene_arguments(parser)
    parser.set_defaults(obstacles=None, up=None)
    parser.add_argument("--out", required=True, type=Path, help="output folder (reruns resume in it)")


def run(args) -> int:
    from prednbv.errors import ConfigError
    from prednbv.experiments import mesh_folder_suite, run_experiments, suite
    from prednbv.experiments.benchmark import check_jobs
    from prednbv.limits import MAX_SEEDS, check_count
    from prednbv.outputs import claim
    from prednbv.planning import planner_spec

    check_count("--seeds", args.seeds, MAX_SEEDS, why="episodes per planner and object")
    if args.address and args.executor != "ray":
        raise ConfigError("--address needs --executor ray")
    if args.executor == "ray":
        from prednbv.experiments.cluster import check_ray_address

        check_ray_address(args.address)  # in seconds, before any work: Ray itself retries for minutes
    claim(args.out, "benchmark")  # before any work; the objects are compared when the run starts
    arguments.check_whole("--max-steps", args.max_steps)
    scene_changes = {k: v for k, v in (("size", arguments.check_size(args.size)), ("up", args.up),
                                       ("obstacles", None if args.obstacles is None
                                        else arguments.parse_obstacles(args.obstacles))) if v is not None}
    chosen = mesh_folder_suite(args.meshes) if args.meshes else suite(args.suite or "paper20")
    experiments = chosen.experiments(args.planners, args.seeds,
                                     options=arguments.parse_planner_options(args.option, args.release),
                                     checkpoint=None if args.checkpoint is None else str(args.checkpoint),
                                     camera=None if args.camera is None else arguments.parse_camera(args.camera),
                                     max_steps=args.max_steps, scene_changes=scene_changes,
                                     sensor=arguments.sensor_from_args(args, chosen.sensor),
                                     team=arguments.episode_changes(args))
    args.jobs = check_jobs(args.jobs)
    if any(planner_spec(e.planner.name).needs == "completer" for e in experiments):
        from prednbv.completion.shipped import default_completer

        print(f"prednbv planner completer: {default_completer(args.checkpoint).description}", file=sys.stderr)
    source = f"meshes in {args.meshes}" if args.meshes else f"suite {args.suite or 'paper20'}"
    outcome = run_experiments(experiments, args.out, args.executor, args.jobs, args.address,
                              f"prednbv benchmark: {source}, {args.seeds} seed(s)")
    print(outcome.markdown)
    print(f"{len(outcome.records)}/{outcome.total} episodes done; tables, CSVs and curves in {args.out}")
    return 0 if not outcome.errors else 1
