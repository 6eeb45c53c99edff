"""A picture of the procedural objects: every class and family, several seeds each, ray-cast and shaded.

``python -m prednbv.objects.gallery docs/objects.png --seeds 4`` writes one row per (class, family) and one
column per seed; each tile is titled with the object's largest side in metres. Rendering is Open3D ray casting
(an orthographic view from azimuth -60 degrees, elevation 25 degrees, Lambert shading), so it needs no display.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

import numpy as np
import trimesh


def render(mesh: trimesh.Trimesh, size: int = 160, azimuth_deg: float = -60.0,
           elevation_deg: float = 25.0) -> np.ndarray:
    """An orthographic, Lambert-shaded view of ``mesh``. Returns (size, size, 3) float32 in [0, 1], white ground."""
    import open3d as o3d

    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(np.asarray(mesh.vertices, np.float32), np.asarray(mesh.faces, np.uint32))
    az, el = np.radians(azimuth_deg), np.radians(elevation_deg)
    forward = -np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    centre = mesh.bounds.mean(axis=0)
    offsets = np.asarray(mesh.vertices) - centre
    half = 1.04 * max(np.abs(offsets @ right).max(), np.abs(offsets @ up).max())
    u = np.linspace(-half, half, size)
    depth = np.linalg.norm(mesh.extents)
    grid = centre + u[None, :, None] * right + u[::-1, None, None] * up - depth * forward
    rays = np.concatenate([grid.reshape(-1, 3), np.broadcast_to(forward, (size * size, 3))], axis=1)
    hit = scene.cast_rays(o3d.core.Tensor(rays.astype(np.float32)))
    normals = hit["primitive_normals"].numpy()
    light = -0.7 * forward + 0.5 * up - 0.5 * right
    shade = np.abs(normals @ (light / np.linalg.norm(light)))
    valid = np.isfinite(hit["t_hit"].numpy())
    grey = np.where(valid, 0.3 + 0.65 * shade, 1.0).reshape(size, size)
    tint = np.array([0.75, 0.85, 1.0], np.float32)
    return np.where(valid.reshape(size, size, 1), grey[..., None] * tint, 1.0).astype(np.float32)


def entries(classes: Sequence[str] | None = None) -> list[tuple[str, str | None]]:
    """(class, family) rows: every family of every class (``family`` None for a class without families)."""
    from prednbv import objects

    rows = []
    for name in classes or objects.CLASSES:
        fams = objects.families(name)
        rows += [(name, f) for f in fams] if fams else [(name, None)]
    return rows


def gallery(path, rows: Sequence[tuple[str, str | None]], seeds: int = 4, tile: int = 160) -> None:
    """Write a PNG of ``rows`` x ``seeds`` rendered objects to ``path``."""
    from prednbv.io import pyplot, save_figure

    plt = pyplot()

    from prednbv import objects

    fig, axes = plt.subplots(len(rows), seeds, figsize=(1.6 * seeds, 1.75 * len(rows)), squeeze=False)
    for i, (name, family) in enumerate(rows):
        for seed in range(seeds):
            mesh = objects.generate(name, seed, family=family)
            ax = axes[i, seed]
            ax.imshow(render(mesh, tile))
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_title(f"{family or name} {seed}: {mesh.extents.max():.0f} m", fontsize=7)
            if seed == 0:
                ax.set_ylabel(name, fontsize=7)
    fig.tight_layout(pad=0.3)
    save_figure(fig, path, dpi=100)


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", help="PNG path")
    parser.add_argument("--classes", nargs="+", help="classes (default: all)")
    parser.add_argument("--families", nargs="+", help="only these families")
    parser.add_argument("--seeds", type=int, default=4)
    parser.add_argument("--tile", type=int, default=160, help="tile size in pixels")
    args = parser.parse_args(argv)
    rows = [r for r in entries(args.classes) if not args.families or r[1] in args.families]
    gallery(args.out, rows, args.seeds, args.tile)


if __name__ == "__main__":
    main()
