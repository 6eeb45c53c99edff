"""Command-line flags of dataset generation (``make-data`` and ``train --make-data``) and running it from them."""

from __future__ import annotations

import argparse


def add_generation_arguments(parser: argparse.ArgumentParser) -> None:
    """The generation flags shared by ``make-data`` and ``train --make-data``."""
    parser.add_argument("--objects-per-class", type=int, default=150, help="procedural objects per class")
    parser.add_argument("--classes", nargs="+", help="procedural classes (default: all)")
    parser.add_argument("--families", choices=("all", "classic"), default="all",
                        help="'all': every object draws its sub-family from its seed (default); 'classic': the "
                             "original classes as before families existed (the shipped v1 data)")
    parser.add_argument("--camera-noise", type=float, nargs=2, default=(0.0, 0.0), metavar=("STD", "DROPOUT"),
                        help="depth-camera range noise in metres and dropout probability (default none)")
    parser.add_argument("--lidar-noise", type=float, nargs=2, default=(0.0, 0.0), metavar=("STD", "DROPOUT"),
                        help="LiDAR range noise in metres and dropout probability (default none)")
    parser.add_argument("--camera-views", type=int, default=8, help="depth-camera partial views per object")
    parser.add_argument("--lidar-views", type=int, default=4, help="LiDAR partial views per object")
    parser.add_argument("--resolution", type=int, nargs=2, default=(160, 120), metavar=("W", "H"),
                        help="depth-camera resolution")
    parser.add_argument("--min-view-points", type=int, default=128, metavar="N",
                        help="a camera view with fewer target points is redrawn (default 128, for 160x120; scale "
                             "it with the pixel count)")
    parser.add_argument("--data-seed", type=int, default=0, help="root seed of the generated objects and views")
    parser.add_argument("--processes", type=int, default=1, help="worker processes")
    parser.add_argument("--ascii", action="store_true", help="write ascii PCD instead of binary")
    parser.add_argument("--meshes", help="a ShapeNetCore-style folder <synset>/<model>/models/model_normalized.obj "
                                         "to render instead of procedural objects")
    parser.add_argument("--up", default="y", help="up axis of the --meshes files (ShapeNet: y)")


def generate(root: str, args: argparse.Namespace) -> int:
    """Generate under ``root`` from the parsed generation flags; prints a summary.

    Refuses a ``root`` it cannot write before any work; if no object at all could be rendered, removes the
    folder it created and raises DatasetError saying why.
    """
    from dataclasses import asdict

    from prednbv.errors import ConfigError, DatasetError
    from prednbv.io import check_output_dir
    from prednbv.outputs import claim, output_folder
    from prednbv.sensors import DepthCamera
    from prednbv.training.data import DataSpec
    from prednbv.training.jobs import make_dataset, mesh_folder_jobs

    check_output_dir(root, what="ROOT")
    width, height = args.resolution
    DepthCamera(width, height)  # InvalidSensorConfig for an impossible resolution, before any work
    if args.processes < 1:
        raise ConfigError(f"--processes must be at least 1, got {args.processes}")
    spec = DataSpec(classes=tuple(args.classes or ()), families=args.families,
                    camera_noise=tuple(args.camera_noise), lidar_noise=tuple(args.lidar_noise),
                    objects_per_class=args.objects_per_class,
                    camera_views=args.camera_views, lidar_views=args.lidar_views, width=width, height=height,
                    min_partial_points=args.min_view_points, seed=args.data_seed, binary=not args.ascii)
    settings = {"spec": asdict(spec), "meshes": args.meshes, "up": args.up if args.meshes else None}
    claim(root, "make-data", settings, what="ROOT")
    with output_folder(root, "make-data", settings, mode="resume", what="ROOT"):
        jobs = mesh_folder_jobs(root, args.meshes, spec, up=args.up) if args.meshes else None
        report = make_dataset(root, spec, processes=args.processes, jobs=jobs)
        if report.skipped and not report.records:
            raise DatasetError(f"no object could be rendered: {_why_skipped(spec, len(report.skipped))}")
    print(f"wrote {len(report.records)} objects to {root} in {report.seconds:.1f} s "
          f"({len(report.records) / max(report.seconds, 1e-9):.2f} objects/s); skipped {len(report.skipped)}")
    for message in report.skipped:
        print(f"  skipped {message}")
    if report.skipped:
        print(f"  why: {_why_skipped(spec, len(report.skipped))}")
    return 0


def _why_skipped(spec, count: int) -> str:
    """The one reason an object is skipped (too few of its drawn views saw enough of it), and what to change."""
    lidar = (f" (or {spec.lidar_views} LiDAR views of {spec.min_lidar_points} points)" if spec.lidar_views else "")
    return (f"{count} object(s) had fewer than {spec.camera_views} of {spec.max_view_tries} random camera views "
            f"that saw --min-view-points {spec.min_partial_points} target points at {spec.width}x{spec.height} "
            f"pixels{lidar}; the meshes are fine, they cover too few pixels: a larger --resolution (PCN renders "
            "160 120) or a smaller --min-view-points keeps them")
