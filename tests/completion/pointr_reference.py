"""Naive references the completion tests compare against (written from the kernels' definitions)."""

import numpy as np


def naive_fps(points: np.ndarray, m: int) -> np.ndarray:
    """The pointnet2 kernel, one point at a time: start 0, skip |p|^2 <= 1e-3, strict > keeps the lowest index."""
    pts = points.astype(np.float32)
    temp = np.full(len(pts), 1e10, dtype=np.float32)
    picks, old = [0], 0
    for _ in range(1, m):
        best, besti = np.float32(-1), 0
        px, py, pz = pts[old]
        for k, (x, y, z) in enumerate(pts):
            if x * x + y * y + z * z <= np.float32(1e-3):
                continue
            d = (x - px) * (x - px) + (y - py) * (y - py) + (z - pz) * (z - pz)
            temp[k] = min(d, temp[k])
            if temp[k] > best:
                best, besti = temp[k], k
        old = besti
        picks.append(old)
    return np.array(picks)
