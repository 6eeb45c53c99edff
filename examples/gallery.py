"""Render every procedural object class (three seeds each) into one PNG.

    .venv/bin/python examples/gallery.py --out docs/gallery.png
"""

import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

from prednbv import objects  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--out", default="docs/gallery.png")
parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
parser.add_argument("--classes", nargs="+", default=list(objects.CLASSES))
parser.add_argument("--dpi", type=int, default=70)
parser.add_argument("--cols", type=int, default=0, help="wrap into this many columns")
args = parser.parse_args()

light = np.array([0.4, -0.6, 0.7]) / np.linalg.norm([0.4, -0.6, 0.7])
panels = [(name, seed) for name in args.classes for seed in args.seeds]
cols = args.cols or len(args.seeds)
rows = -(-len(panels) // cols)
fig = plt.figure(figsize=(4.0 * cols, 3.4 * rows))
for k, (name, seed) in enumerate(panels):
    mesh = objects.generate(name, seed)
    ax = fig.add_subplot(rows, cols, k + 1, projection="3d")
    shade = 0.3 + 0.7 * np.clip(mesh.face_normals @ light, 0.0, 1.0)
    colors = np.clip(shade[:, None] * np.array([[0.55, 0.65, 0.8]]), 0, 1)
    ax.add_collection3d(Poly3DCollection(mesh.triangles, facecolors=colors, edgecolors="none"))
    lo, hi = mesh.bounds
    ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]), zlim=(lo[2], hi[2]))
    ax.set_box_aspect(np.maximum(hi - lo, 0.02 * (hi - lo).max()), zoom=1.2)
    ax.view_init(elev=25, azim=-60 + 40 * (k % 3))
    ax.set_axis_off()
    ext = mesh.extents
    ax.set_title(f"{name} seed {seed}: {ext[0]:.0f} x {ext[1]:.0f} x {ext[2]:.0f} m", fontsize=10, y=0.92)
fig.subplots_adjust(left=0, right=1, bottom=0, top=1, wspace=0, hspace=0)
fig.savefig(args.out, dpi=args.dpi)
print(f"wrote {args.out}", file=sys.stderr)
