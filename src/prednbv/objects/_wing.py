"""Lifting surfaces: tapered, swept panels with a NACA 4-digit symmetric section (wings, tails, fins, blades)."""

from __future__ import annotations

import numpy as np

from prednbv.objects._mesh import Part, loft


def airfoil(n: int = 8, thickness: float = 0.12) -> np.ndarray:
    """Unit-chord symmetric NACA 00xx section, closed ring from the trailing edge over the top and back.

    Returns (2n - 2, 2) float64: columns (chord position in [0, 1] from the leading edge, thickness offset).
    """
    x = 0.5 * (1.0 - np.cos(np.linspace(0.0, np.pi, n)))
    yt = 5.0 * thickness * (0.2969 * np.sqrt(x) - 0.1260 * x - 0.3516 * x**2 + 0.2843 * x**3 - 0.1036 * x**4)
    yt[-1] = max(yt[-1], 0.004 * thickness)
    upper = np.stack([x[::-1], yt[::-1]], -1)
    lower = np.stack([x[1:-1], -yt[1:-1]], -1)
    return np.concatenate([upper, lower])


def panels(root_le, tip_le, root_chord, tip_chord, chord_dir, thick_dir, thickness: float = 0.12,
           n: int = 8) -> Part:
    """A batch of straight tapered panels between a root and a tip section.

    Parameters
    ----------
    root_le, tip_le : (B, 3) float
        Leading-edge points of the root and tip sections, metres.
    root_chord, tip_chord : (B,) float or float
        Chord lengths, metres.
    chord_dir, thick_dir : (3,) float
        Unit vectors from leading to trailing edge and across the section's thickness.
    thickness : float
        Thickness-to-chord ratio.
    """
    root_le, tip_le = np.atleast_2d(root_le).astype(np.float64), np.atleast_2d(tip_le).astype(np.float64)
    b = len(root_le)
    chords = np.stack([np.broadcast_to(np.asarray(root_chord, dtype=np.float64), (b,)),
                       np.broadcast_to(np.asarray(tip_chord, dtype=np.float64), (b,))], axis=1)
    af = airfoil(n, thickness)
    offsets = af[:, 0:1] * np.asarray(chord_dir, dtype=np.float64) + af[:, 1:2] * np.asarray(thick_dir, float)
    le = np.stack([root_le, tip_le], axis=1)
    rings = le[:, :, None, :] + chords[:, :, None, None] * offsets[None, None]
    return loft(rings)


def mirrored(root_le, tip_le) -> tuple[np.ndarray, np.ndarray]:
    """Root and tip leading edges of a left/right pair from the right-hand (y > 0) panel. Returns two (2, 3)."""
    flip = np.array([1.0, -1.0, 1.0])
    root_le, tip_le = np.asarray(root_le, dtype=np.float64), np.asarray(tip_le, dtype=np.float64)
    return np.stack([root_le, root_le * flip]), np.stack([tip_le, tip_le * flip])
