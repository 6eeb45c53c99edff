"""Parts shared by the rocket families: bodies of revolution with ogive noses, engine bells, fin sets."""

from __future__ import annotations

import numpy as np

from prednbv.objects._mesh import Part, rotation_z, sections, struts, transform
from prednbv.objects._wing import panels


def body(z, radius, cx: float = 0.0, cy: float = 0.0, nose: float = 0.0, bluntness: float = 0.6,
         m: int = 20) -> Part:
    """A body of revolution about the vertical line (cx, cy) through stations ``z`` (K,) with ``radius`` (K,),
    topped by an ogive nose ``nose`` metres long (0: a flat top)."""
    z, radius = np.asarray(z, dtype=np.float64), np.asarray(radius, dtype=np.float64)
    if nose > 0:
        t = np.linspace(0.0, 1.0, 9)[1:]
        z = np.concatenate([z, z[-1] + t * nose])
        radius = np.concatenate([radius, radius[-1] * (1.0 - t**2) ** bluntness])
    return sections("z", z, radius, radius, cx, cy, m=m)


def bells(centres: np.ndarray, radius: float, height: float) -> Part:
    """Engine bells (frusta, wide end down on z = 0) under ``centres`` (B, 3), throats at z = ``height``."""
    bottom = np.atleast_2d(centres) * [1.0, 1.0, 0.0]
    return struts(bottom, bottom + [0.0, 0.0, height], radius, 0.45 * radius, sides=14)


def fin_set(count: int, r: float, z_top: float, chord: float, span: float, sweep: float = 0.55,
            taper: float = 0.45, phase: float = 0.0, centre=(0.0, 0.0)) -> list[Part]:
    """``count`` trapezoidal fins on a body of radius ``r`` about ``centre``, root from ``z_top`` down ``chord``."""
    root = np.array([[r * 0.9, 0.0, z_top]])
    fin = panels(root, root + [span, 0.0, -sweep * chord], chord, taper * chord, (0, 0, -1), (0, 1, 0), 0.07)
    cx, cy = centre
    out = []
    for k in range(count):
        rot = rotation_z(phase + 2 * np.pi * k / count)
        rot[:2, 3] = cx, cy
        out.append(transform(fin, rot))
    return out


def ring(n: int, radius: float, phase: float = 0.0) -> np.ndarray:
    """(n, 3) points evenly spaced on a horizontal circle of ``radius`` about the z axis at z = 0."""
    a = phase + 2 * np.pi * np.arange(n) / n
    return np.stack([radius * np.cos(a), radius * np.sin(a), np.zeros(n)], -1)
