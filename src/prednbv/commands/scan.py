"""``prednbv scan``: capture an object from N views and write its points, a snapshot and an interactive view."""

from __future__ import annotations

from pathlib import Path

import numpy as np

HELP = "capture an object from N views around it; write target/scene points (PLY, PCD), a PNG and an HTML view"

COLORS = ("#e4572e", "#4c78a8", "#72b7b2", "#54a24b", "#eeca3b", "#b279a2")


def add_arguments(parser) -> None:
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--mesh", help="a mesh file (OBJ, PLY, STL, OFF, GLB/GLTF) or a ShapeNetCore model folder")
    source.add_argument("--object", metavar="CLASS", help="a procedural object class, e.g. airplane")
    parser.add_argument("--views", type=int, default=8, help="number of views on a circle around the object")
    parser.add_argument("--sensor", choices=("camera", "lidar"), default="camera")
    parser.add_argument("--size", type=float, help="rescale the mesh so its largest side is SIZE metres")
    parser.add_argument("--up", choices=("x", "y", "z"), default="z", help="which axis of the mesh file is up")
    parser.add_argument("--obstacles", type=int, default=0, help="number of obstacles placed around the object")
    parser.add_argument("--voxel", type=float, help="voxel filter size in metres (default: largest side / 200)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", required=True, type=Path, help="output folder")


def run(args) -> int:
    from prednbv import viz
    from prednbv.io import write_points
    from prednbv.scan import orbit_poses, scan
    from prednbv.scene.build import make_scene
    from prednbv.sensors import make_sensor

    # make_scene draws from children 0 and 1 of SeedSequence(seed); the views and the noise use children 2 and 3
    scan_rng, noise_rng = (np.random.default_rng(s) for s in np.random.SeedSequence(args.seed).spawn(4)[2:])
    scene = make_scene(object_class=args.object, mesh=args.mesh, size=args.size, up=args.up,
                       obstacles=args.obstacles, seed=args.seed)
    sensor = make_sensor(args.sensor)
    voxel = args.voxel or float(scene.target.extents.max()) / 200
    result = scan(scene, sensor, orbit_poses(scene, args.views, scan_rng), voxel, noise_rng)
    out = args.out
    for stem, points in (("target", result.target_points), ("scene", result.scene_points)):
        write_points(out / f"{stem}.ply", points)
        write_points(out / f"{stem}.pcd", points, binary=True)
    layers = _layers(scene, result)
    viz.snapshot_png(out / "snapshot.png", layers)
    viz.write_html(out / "scene.html", layers, title=f"{scene.name}: {args.views} {args.sensor} views")
    print(f"{scene.name}: {len(result.target_points)} target points, {len(result.scene_points)} scene points "
          f"from {args.views} {args.sensor} views -> {out}/(target|scene).(ply|pcd), snapshot.png, scene.html")
    return 0


def _layers(scene, result):
    from prednbv import viz

    layers = [viz.mesh_layer("target mesh", scene.target, "#bbbbbb", 0.25)]
    layers += [viz.mesh_layer(f"obstacle {k}", m, "#8d6e63", 0.2) for k, m in enumerate(scene.obstacles, 1)]
    for label in np.unique(result.scene_labels):
        name = "target points" if label == 0 else f"obstacle {label} points"
        layers.append(viz.points_layer(name, result.scene_points[result.scene_labels == label],
                                       COLORS[label % len(COLORS)], 1.5))
    layers.append(viz.line_layer("views", result.poses[:, :3, 3], "#222222", 2))
    return layers
