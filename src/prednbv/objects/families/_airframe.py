"""Parts shared by the airplane families: wing pairs, fins, nacelles, propellers, canopies and landing gear.

Airplane frame: nose towards +x, span along y, z up, before grounding. Lengths in metres, angles in degrees.
"""

from __future__ import annotations

import numpy as np

from prednbv.objects._mesh import Part, concat, ellipsoids, sections, struts
from prednbv.objects._wing import mirrored, panels


def wing_pair(root_le, half_span: float, root_chord: float, taper: float, sweep: float, dihedral: float,
              thickness: float = 0.12) -> Part:
    """Left and right tapered panels whose right root leading edge is ``root_le`` (3,); sweep of the leading edge."""
    root_le = np.asarray(root_le, dtype=np.float64)
    tip = root_le + [-half_span * np.tan(np.radians(sweep)), half_span, half_span * np.tan(np.radians(dihedral))]
    roots, tips = mirrored(root_le, tip)
    return panels(roots, tips, root_chord, root_chord * taper, (-1, 0, 0), (0, 0, 1), thickness)


def wing_tip(root_le, half_span: float, root_chord: float, taper: float, sweep: float,
             dihedral: float) -> tuple[np.ndarray, float]:
    """The right wing's tip leading edge (3,) and tip chord of :func:`wing_pair`."""
    root_le = np.asarray(root_le, dtype=np.float64)
    tip = root_le + [-half_span * np.tan(np.radians(sweep)), half_span, half_span * np.tan(np.radians(dihedral))]
    return tip, root_chord * taper


def fins(root_le, height: float, root_chord: float, taper: float, sweep: float, cant: float = 0.0,
         thickness: float = 0.1) -> Part:
    """A vertical fin at ``root_le`` (3,), or a mirrored pair canted outward by ``cant`` degrees when y != 0."""
    root_le = np.asarray(root_le, dtype=np.float64)
    c, s = np.cos(np.radians(cant)), np.sin(np.radians(cant))
    tip = root_le + [-height * np.tan(np.radians(sweep)), height * s, height * c]
    if root_le[1] == 0.0:
        return panels(root_le, tip, root_chord, root_chord * taper, (-1, 0, 0), (0, 1, 0), thickness)
    roots, tips = mirrored(root_le, tip)
    thick = np.array([0.0, c, -s])
    right = panels(roots[:1], tips[:1], root_chord, root_chord * taper, (-1, 0, 0), thick, thickness)
    left = panels(roots[1:], tips[1:], root_chord, root_chord * taper, (-1, 0, 0), thick * [1, -1, 1], thickness)
    return concat([right, left])


def nacelles(front: np.ndarray, diameter: float, length: float, m: int = 14) -> Part:
    """Engine nacelles with their inlet at ``front`` (B, 3), lofted along -x: lip, bulge, exhaust."""
    t = np.array([0.0, 0.06, 0.3, 0.75, 1.0])
    radius = 0.5 * diameter * np.array([0.85, 0.97, 1.0, 0.85, 0.55])
    return concat([sections("x", f[0] - t * length, radius, radius, f[1], f[2], m=m) for f in np.atleast_2d(front)])


def propellers(hubs: np.ndarray, radius: float, blades: int, phase: float = 0.0) -> list[Part]:
    """Spinner cones pointing +x at ``hubs`` (B, 3) and ``blades`` flat blades of ``radius`` metres each."""
    hubs = np.atleast_2d(np.asarray(hubs, dtype=np.float64))
    spinner_r = max(0.12 * radius, 0.1)
    spinners = struts(hubs - [0.3 * spinner_r, 0, 0], hubs + [2.0 * spinner_r, 0, 0], spinner_r, 0.0, sides=12)
    ang = phase + 2.0 * np.pi * np.arange(blades) / blades
    tips = np.stack([np.zeros(blades), np.cos(ang), np.sin(ang)], -1) * radius
    p0 = np.repeat(hubs, blades, axis=0)
    p1 = p0 + np.tile(tips, (len(hubs), 1))
    return [spinners, struts(p0, p1, 0.06 * radius, 0.025 * radius, sides=4)]


def canopy(centre, length: float, width: float, height: float) -> Part:
    """A bubble canopy: an ellipsoid centred at ``centre`` (3,) with full sizes ``length`` x ``width`` x
    ``height``."""
    return ellipsoids([centre], [[0.5 * length, 0.5 * width, 0.5 * height]], m=16, k=8)


def gear(feet: np.ndarray, top_z: float, wheel_r: float) -> list[Part]:
    """Landing gear: a leg from ``top_z`` down to each foot (B, 3) (the wheels' lowest point) and a pair of wheels."""
    feet = np.atleast_2d(np.asarray(feet, dtype=np.float64))
    axles = feet + [0.0, 0.0, wheel_r]
    legs = struts(axles * [1, 1, 0] + [0, 0, top_z], axles, 0.25 * wheel_r, sides=6)
    side = np.array([0.0, 0.55 * wheel_r, 0.0])
    width = np.array([0.0, 0.5 * wheel_r, 0.0])
    starts = np.concatenate([axles + side, axles - side - width])
    wheels = struts(starts, starts + width, wheel_r, sides=12)
    return [legs, wheels]


def lowest(parts: list[Part]) -> float:
    """The lowest z of a list of parts, metres."""
    return float(min(p.vertices[:, 2].min() for p in parts))


def tube_fuselage(length: float, radius: float, height: float, nose: float, tail: float, upsweep: float,
                  nose_drop: float = 0.25, tail_end: float = 0.1, nose_power: float = 0.5, m: int = 20) -> Part:
    """A fuselage loft along x: tail cone from x = 0, a constant section, a nose ending in a tip at x = length.

    Parameters
    ----------
    length, radius, height : float
        Length, half-width and half-height, metres.
    nose, tail : float
        Shares of the length of the nose taper and the tail cone, in (0, 0.5).
    upsweep : float
        How far the tail cone's centre rises, in half-heights (1: its top stays level).
    nose_drop : float
        How far the nose tip sits below the axis, in half-heights.
    tail_end : float
        Section scale at the tail's end (0.1: nearly a point; 0.7: a blunt nozzle).
    nose_power : float
        Exponent of the nose profile (0.5: elliptic, 1: ogive-like and sharper).
    """
    t_tail = np.linspace(0.0, 1.0, 9)
    t_nose = np.linspace(0.0, 1.0, 10)[::-1]
    x = np.concatenate([t_tail * tail, 1.0 - t_nose * nose]) * length
    taper_tail = tail_end + (1.0 - tail_end) * (1.0 - (1.0 - t_tail) ** 2) ** 0.6
    taper_nose = np.clip(1.0 - (1.0 - t_nose) ** 2, 0.0, 1.0) ** nose_power
    scale = np.concatenate([taper_tail, taper_nose])
    zc = np.concatenate([upsweep * height * (1.0 - taper_tail), -nose_drop * height * (1.0 - taper_nose)])
    return sections("x", x, radius * scale, height * scale, 0.0, zc, m=m)


def pylon_boxes(top: np.ndarray, bottom: np.ndarray, chord: float, thickness: float) -> Part:
    """Engine pylons: thin boxes between ``top`` and ``bottom`` points (B, 3), ``chord`` long along x."""
    from prednbv.objects._mesh import boxes

    top, bottom = np.atleast_2d(top), np.atleast_2d(bottom)
    centres = 0.5 * (top + bottom)
    ext = np.stack([np.full(len(top), chord), np.full(len(top), thickness),
                    np.abs(top[:, 2] - bottom[:, 2]) + 0.1], -1)
    return boxes(centres, ext)
