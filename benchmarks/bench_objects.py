"""Procedural object generation throughput per class, and the loft primitives against trimesh.creation.

Per class: median time to generate one object (seeds 0..N-1, sample_params + build), objects/s, faces, and the
ratio to the 0.2 s-per-object budget. Then 64 cylinders built by our batched ``struts`` against 64
``trimesh.creation.cylinder`` calls + ``trimesh.util.concatenate``, interleaved.
Run: .venv/bin/python benchmarks/bench_objects.py
"""

import platform
import time

import numpy as np
import trimesh

from prednbv import objects
from prednbv.objects._mesh import grounded, struts

N = 40
BUDGET_S = 0.2


def main():
    print(f"machine: {platform.machine()} {platform.processor() or ''}, numpy {np.__version__}, "
          f"trimesh {trimesh.__version__}\n")
    print("| class | median ms / object | objects/s | median faces | budget / time |")
    print("|---|---|---|---|---|")
    for name in objects.CLASSES:
        times, faces = [], []
        for seed in range(N):
            t0 = time.perf_counter()
            mesh = objects.generate(name, seed)
            times.append(time.perf_counter() - t0)
            faces.append(len(mesh.faces))
        ms = 1000 * float(np.median(times))
        print(f"| {name} | {ms:.1f} | {1000 / ms:.0f} | {int(np.median(faces))} | {BUDGET_S * 1000 / ms:.0f}x |")

    rng = np.random.default_rng(0)
    p0 = rng.uniform(-10, 10, (64, 3))
    p1 = p0 + rng.uniform(1, 5, (64, 3))


    def ours():
        return grounded(*struts(p0, p1, 0.3, sides=16))


    def reference():
        return trimesh.util.concatenate([trimesh.creation.cylinder(0.3, segment=(a, b), sections=16)
                                         for a, b in zip(p0, p1, strict=True)])


    t_ours, t_ref = [], []
    for _ in range(15):
        t = time.perf_counter()
        ours()
        t_ours.append(time.perf_counter() - t)
        t = time.perf_counter()
        reference()
        t_ref.append(time.perf_counter() - t)
    mo, mr = 1000 * np.median(t_ours), 1000 * np.median(t_ref)
    print("\n| 64 cylinders, 16 sides | ms | ratio trimesh.creation / ours |")
    print("|---|---|---|")
    print(f"| prednbv struts (batched loft) | {mo:.2f} | {mr / mo:.1f} |")
    print(f"| trimesh.creation.cylinder + concatenate | {mr:.2f} | 1.0 |")


if __name__ == "__main__":
    main()
