"""``prednbv scan``: capture an object from N views and write its points, a snapshot and an interactive view."""

from __future__ import annotations

from pathlib import Path

import numpy as np

HELP = "capture an object from N views around it; write target/scene points (PLY, PCD), a PNG and an HTML view"

COLORS = ("#e4572e", "#4c78a8", "#72b7b2", "#54a24b", "#eeca3b", "#b279a2")
PROGRESS_VIEWS = 64
"""Scans of more views than this show a progress bar."""


def add_arguments(parser) -> None:
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--mesh", help="a mesh file (OBJ, PLY, STL, OFF, GLB/GLTF) or a ShapeNetCore model folder")
    source.add_argument("--object", metavar="CLASS", help="a procedural object class, e.g. airplane")
    parser.add_argument("--views", type=int, default=8, help="number of views on a circle around the object "
                                                             "(at most 3600)")
    parser.add_argument("--sensor", choices=("camera", "lidar"), default="camera")
    parser.add_argument("--size", type=float, help="rescale the mesh so its largest side is SIZE metres")
    parser.add_argument("--up", choices=("x", "y", "z"), default="z", help="which axis of the mesh file is up")
    parser.add_argument("--obstacles", type=int, default=0, help="number of obstacles placed around the object")
    parser.add_argument("--voxel", type=float, help="voxel filter size in metres (default: largest side / 200)")
    parser.add_argument("--seed", type=int, default=0, help="a non-negative integer")
    parser.add_argument("--out", required=True, type=Path, help="output folder")


def run(args) -> int:
    from prednbv.analysis import viz
    from prednbv.errors import InvalidSceneConfig
    from prednbv.io import display, native_output_silenced, write_points
    from prednbv.limits import MAX_OBSTACLES, check_count, check_seed, check_size
    from prednbv.outputs import claim, output_folder
    from prednbv.scan import check_views, check_voxel_size, orbit_poses, scan
    from prednbv.scene.build import make_scene
    from prednbv.sensors import make_sensor

    check_views(args.views, what="--views")
    if args.voxel is not None:
        check_voxel_size(args.voxel, what="--voxel")
    check_seed("--seed", args.seed, error=InvalidSceneConfig)
    check_size("--size", args.size, error=InvalidSceneConfig)
    check_count("--obstacles", args.obstacles, MAX_OBSTACLES, low=0, error=InvalidSceneConfig)
    claim(args.out, "scan")
    # make_scene draws from children 0 and 1 of SeedSequence(seed); the views and the noise use children 2 and 3
    scan_rng, noise_rng = (np.random.default_rng(s) for s in np.random.SeedSequence(args.seed).spawn(4)[2:])
    scene = make_scene(object_class=args.object, mesh=args.mesh, size=args.size, up=args.up,
                       obstacles=args.obstacles, seed=args.seed)
    sensor = make_sensor(args.sensor)
    voxel = args.voxel or float(scene.target.extents.max()) / 200
    poses = orbit_poses(scene, args.views, scan_rng)
    result = scan(scene, sensor, poses, voxel, noise_rng, progress=args.views > PROGRESS_VIEWS)
    if len(result.target_points) == 0:
        raise InvalidSceneConfig(_unseen(scene, sensor, poses, args.sensor))
    with output_folder(args.out, "scan") as staging:
        for stem, points in (("target", result.target_points), ("scene", result.scene_points)):
            write_points(staging / f"{stem}.ply", points)
            write_points(staging / f"{stem}.pcd", points, binary=True)
        layers = _layers(scene, result)
        with native_output_silenced():  # Open3D's EGL log and Mesa's XDG_RUNTIME_DIR line, on every headless run
            viz.snapshot_png(staging / "snapshot.png", layers)
        viz.write_html(staging / "scene.html", layers, title=f"{scene.name}: {args.views} {args.sensor} views")
    out = args.out
    print(display(f"{scene.name}: {len(result.target_points)} target points, {len(result.scene_points)} scene "
                  f"points from {args.views} {args.sensor} views -> {out}/(target|scene).(ply|pcd), snapshot.png, "
                  "scene.html"))
    return 0


def _unseen(scene, sensor, poses, name: str) -> str:
    """Why the sensor saw no target point, and what to change."""
    from prednbv.scene.scene import Scene

    eyes = poses[:, :3, 3]
    nearest = float(Scene(scene.target).raycaster.compute_distance(eyes.astype(np.float32)).numpy().min())
    farthest = float(np.linalg.norm(scene.target.vertices[None] - eyes[:, None], axis=2).max())
    extent = float(scene.target.extents.max())
    seen = f"the {name} saw no point of the target ({extent:.3g} m across) from {len(poses)} views"
    if nearest > sensor.max_range:
        return (f"{seen}: its surface is {nearest:.3g} m or more away and the {name} measures up to "
                f"{sensor.max_range:g} m; pass --size {extent * 0.9 * sensor.max_range / nearest:.3g} or less "
                "(the views orbit at 1.6 target radii), or check that the mesh is in metres")
    if farthest < sensor.min_range:
        return (f"{seen}: its surface is at most {farthest:.3g} m away and the {name} measures from "
                f"{sensor.min_range:g} m; pass a larger --size, or check that the mesh is in metres")
    return (f"{seen}: it is too thin for the {name}'s rays {nearest:.3g} m away, or hidden behind obstacles; "
            "pass a larger --size or fewer --obstacles")


def _layers(scene, result):
    from prednbv.analysis import viz

    layers = [viz.mesh_layer("target mesh", scene.target, "#bbbbbb", 0.25)]
    layers += [viz.mesh_layer(f"obstacle {k}", m, "#8d6e63", 0.2) for k, m in enumerate(scene.obstacles, 1)]
    for label in np.unique(result.scene_labels):
        name = "target points" if label == 0 else f"obstacle {label} points"
        layers.append(viz.points_layer(name, result.scene_points[result.scene_labels == label],
                                       COLORS[label % len(COLORS)], 1.5))
    layers.append(viz.line_layer("views", result.poses[:, :3, 3], "#222222", 2))
    return layers
