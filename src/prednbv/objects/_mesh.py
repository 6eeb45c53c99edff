"""Vectorised mesh primitives the object generators compose.

Every primitive returns a ``Part``: vertices ``(V, 3) float64`` and faces ``(F, 3) int64`` of one or more *closed*
surfaces (every edge shared by exactly two faces, outward winding). A :class:`MeshBuilder` concatenates parts
without merging them, so a generated object is a set of closed, consistently oriented parts that may overlap: it is
watertight edge-wise (``trimesh.Trimesh.is_watertight`` holds) but not a single solid.

The core is :func:`loft`: a batch of ``B`` tubes, each through ``K`` rings of ``M`` points, closed by fans to a cap
point at both ends (the ring centroid for a flat cap, or a given tip for a pointed one). Boxes, struts, cylinders,
wings and hulls are all lofts, built for a whole batch at once with no Python loop over vertices.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import trimesh


class Part(NamedTuple):
    """Closed surfaces as arrays.

    Attributes
    ----------
    vertices : (V, 3) float64, object frame (metres, Z up).
    faces : (F, 3) int64, indices into ``vertices``, outward winding.
    """

    vertices: np.ndarray
    faces: np.ndarray


def _loft_faces(k: int, m: int) -> np.ndarray:
    """Faces of one loft with ``k`` rings of ``m`` points, then start cap point ``k*m`` and end cap point ``k*m+1``.

    Returns (2*m*(k-1) + 2*m, 3) int64.
    """
    ring = np.arange(k * m).reshape(k, m)
    a, b = ring[:-1], np.roll(ring, -1, axis=1)[:-1]
    c, d = np.roll(ring, -1, axis=1)[1:], ring[1:]
    sides = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    j, j1 = ring[0], np.roll(ring[0], -1)
    start = np.stack([np.full(m, k * m), j1, j], -1)
    e, e1 = ring[-1], np.roll(ring[-1], -1)
    end = np.stack([np.full(m, k * m + 1), e, e1], -1)
    return np.concatenate([sides, start, end]).astype(np.int64)


def _signed_volumes(vertices: np.ndarray, faces: np.ndarray, parts: int) -> np.ndarray:
    """Signed volume of each of ``parts`` equal-sized closed surfaces. Returns (parts,) float64."""
    tri = vertices[faces]
    det = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2]))
    return det.reshape(parts, -1).sum(axis=1) / 6.0


def loft(rings: np.ndarray, start: np.ndarray | None = None, end: np.ndarray | None = None) -> Part:
    """Close a batch of tubes through rings of points.

    Parameters
    ----------
    rings : (B, K, M, 3) or (K, M, 3) float64
        ``B`` tubes, each through ``K >= 1`` rings of ``M >= 3`` points; each ring must be star-shaped about its
        cap point when it is an end ring.
    start, end : (B, 3) or (3,) float64, optional
        Cap points of the first and last ring; default the ring centroids (flat caps). A point off the ring's plane
        makes a pointed tip (a nose cone, a bow).

    Returns
    -------
    Part
        ``B * (K*M + 2)`` vertices and ``B * 2*M*K`` faces; each tube is wound outward whatever the ring order.
    """
    rings = np.asarray(rings, dtype=np.float64)
    rings = rings[None] if rings.ndim == 3 else rings
    b, k, m, _ = rings.shape
    start = rings[:, 0].mean(axis=1) if start is None else np.broadcast_to(start, (b, 3))
    end = rings[:, -1].mean(axis=1) if end is None else np.broadcast_to(end, (b, 3))
    verts = np.concatenate([rings.reshape(b, k * m, 3), start[:, None], end[:, None]], axis=1)
    template = _loft_faces(k, m)
    faces = template[None] + (np.arange(b) * (k * m + 2))[:, None, None]
    verts, faces = verts.reshape(-1, 3), faces.reshape(-1, 3)
    flip = np.repeat(_signed_volumes(verts, faces, b) < 0.0, len(template))
    faces[flip] = faces[flip][:, ::-1]
    return Part(verts, faces)


def superellipse(m: int, power: float = 2.0, phase: float = 0.0) -> np.ndarray:
    """Unit superellipse ``|u|^p + |v|^p = 1`` sampled at ``m`` angles. Returns (m, 2) float64, counter-clockwise."""
    t = phase + np.linspace(0.0, 2.0 * np.pi, m, endpoint=False)
    c, s = np.cos(t), np.sin(t)
    return np.stack([np.sign(c) * np.abs(c) ** (2.0 / power), np.sign(s) * np.abs(s) ** (2.0 / power)], -1)


def sections(axis: str, stations, half_a, half_b, centre_a=0.0, centre_b=0.0, m: int = 16,
             power: float = 2.0, phase: float = 0.0, profile: np.ndarray | None = None) -> Part:
    """Loft superellipse (or ``profile``) sections placed along a coordinate axis.

    Parameters
    ----------
    axis : {'x', 'y', 'z'}
        The loft runs along this axis; ``a``/``b`` are the next two axes in cyclic order (x: y, z; y: z, x; z: x, y).
    stations : (K,) float
        Positions of the sections along ``axis``, metres.
    half_a, half_b, centre_a, centre_b : (K,) float or float
        Half-sizes and centres of the sections along ``a`` and ``b``. An end section with both half-sizes 0
        becomes a pointed tip.
    m : int
        Points per section.
    profile : (m, 2) float, optional
        A unit section shape to use instead of the superellipse (star-shaped about the origin).
    """
    s = np.asarray(stations, dtype=np.float64)
    ha, hb, ca, cb = (np.broadcast_to(np.asarray(v, dtype=np.float64), s.shape) for v in
                      (half_a, half_b, centre_a, centre_b))
    unit = superellipse(m, power, phase) if profile is None else np.asarray(profile, dtype=np.float64)
    local = np.stack([np.broadcast_to(s[:, None], (len(s), len(unit))), ca[:, None] + ha[:, None] * unit[:, 0],
                      cb[:, None] + hb[:, None] * unit[:, 1]], -1)
    centres = np.stack([s, ca, cb], -1)
    tip0, tip1 = ha[0] == 0 and hb[0] == 0, ha[-1] == 0 and hb[-1] == 0
    order = {"x": [0, 1, 2], "y": [2, 0, 1], "z": [1, 2, 0]}[axis]
    local, centres = local[..., order], centres[..., order]
    rings = local[int(tip0): len(s) - int(tip1)]
    return loft(rings, centres[0] if tip0 else None, centres[-1] if tip1 else None)


def _frames(direction: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors perpendicular to each direction. (B, 3) -> two (B, 3)."""
    ref = np.where(np.abs(direction[:, 2:3]) < 0.9, [[0.0, 0.0, 1.0]], [[1.0, 0.0, 0.0]])
    u = np.cross(direction, ref)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    return u, np.cross(direction, u)


def struts(p0, p1, r0, r1=None, sides: int = 6, phase: float = 0.0) -> Part:
    """Prisms (or frusta) with ``sides`` faces between point pairs: beams, cables, legs, cylinders.

    Parameters
    ----------
    p0, p1 : (B, 3) float
        End centres, metres. ``p0 != p1``.
    r0, r1 : (B,) float or float
        Circumradius at ``p0`` and ``p1`` (``r1`` defaults to ``r0``); ``r1`` all 0 makes cones.
    sides : int
        Number of side faces (4: a square beam, 12+: a round cylinder).
    """
    p0, p1 = np.atleast_2d(np.asarray(p0, dtype=np.float64)), np.atleast_2d(np.asarray(p1, dtype=np.float64))
    p0, p1 = np.broadcast_arrays(p0, p1)
    b = len(p0)
    r0 = np.broadcast_to(np.asarray(r0, dtype=np.float64), (b,))
    r1 = r0 if r1 is None else np.broadcast_to(np.asarray(r1, dtype=np.float64), (b,))
    r1 = np.where((r1 == 0.0) & ~np.all(r1 == 0.0), 1e-3 * r0, r1)
    d = p1 - p0
    u, v = _frames(d / np.linalg.norm(d, axis=1, keepdims=True))
    t = phase + np.linspace(0.0, 2.0 * np.pi, sides, endpoint=False)
    ring = np.cos(t)[None, :, None] * u[:, None] + np.sin(t)[None, :, None] * v[:, None]
    rings = np.stack([p0[:, None] + r0[:, None, None] * ring, p1[:, None] + r1[:, None, None] * ring], axis=1)
    if np.all(r1 == 0.0):
        return loft(rings[:, :1], None, p1)
    return loft(rings)


def boxes(centres, extents, yaw=0.0) -> Part:
    """Axis-aligned (optionally yawed about Z) boxes.

    Parameters
    ----------
    centres : (B, 3) float
        Box centres, metres.
    extents : (B, 3) float
        Full side lengths along x, y, z, metres.
    yaw : (B,) float or float
        Rotation about the box's vertical axis, radians.
    """
    c = np.atleast_2d(np.asarray(centres, dtype=np.float64))
    e = np.broadcast_to(np.atleast_2d(np.asarray(extents, dtype=np.float64)), c.shape)
    yaw = np.broadcast_to(np.asarray(yaw, dtype=np.float64), (len(c),))
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=np.float64) * 0.5
    xy = corners[None] * e[:, None, :2]
    cy, sy = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    xy = np.stack([cy * xy[..., 0] - sy * xy[..., 1], sy * xy[..., 0] + cy * xy[..., 1]], -1)
    z = np.stack([c[:, 2] - e[:, 2] / 2, c[:, 2] + e[:, 2] / 2], -1)
    rings = np.concatenate([np.broadcast_to(xy[:, None] + c[:, None, None, :2], (len(c), 2, 4, 2)),
                            np.broadcast_to(z[:, :, None, None], (len(c), 2, 4, 1))], axis=-1)
    return loft(rings)


def transform(part: Part, matrix: np.ndarray) -> Part:
    """Apply a (4, 4) rigid or scaling transform to a part (winding is re-checked by the builder's caller)."""
    v = part.vertices @ matrix[:3, :3].T + matrix[:3, 3]
    faces = part.faces[:, ::-1] if np.linalg.det(matrix[:3, :3]) < 0 else part.faces
    return Part(v, faces)


def rotation_z(angle: float) -> np.ndarray:
    """(4, 4) rotation about Z by ``angle`` radians."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], dtype=np.float64)


def rotation_about(axis: str, angle: float, centre=(0.0, 0.0, 0.0)) -> np.ndarray:
    """(4, 4) rotation about a coordinate ``axis`` through ``centre`` by ``angle`` radians."""
    c, s = np.cos(angle), np.sin(angle)
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]
    r = np.eye(4)
    r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
    centre = np.asarray(centre, dtype=np.float64)
    r[:3, 3] = centre - r[:3, :3] @ centre
    return r


class MeshBuilder:
    """Collects closed parts and concatenates them into one mesh, grounded and centred.

    ``mesh()`` translates the result so that its bounding box is centred at x = y = 0 and its lowest point is at
    z = 0 (the object rests on the ground).
    """

    def __init__(self) -> None:
        self._parts: list[Part] = []

    def add(self, *parts: Part) -> MeshBuilder:
        """Append parts; returns ``self`` for chaining."""
        self._parts.extend(parts)
        return self

    def arrays(self) -> Part:
        """All parts concatenated (vertex indices offset), not grounded."""
        offsets = np.cumsum([0] + [len(p.vertices) for p in self._parts[:-1]])
        verts = np.concatenate([p.vertices for p in self._parts])
        faces = np.concatenate([p.faces + o for p, o in zip(self._parts, offsets, strict=True)])
        return Part(verts, faces)

    def mesh(self) -> trimesh.Trimesh:
        """One ``trimesh.Trimesh`` (not processed: parts stay separate), resting on z = 0, centred at x = y = 0."""
        return grounded(*self.arrays())


def concat(parts: list[Part]) -> Part:
    """Concatenate parts into one part (vertex indices offset, nothing merged)."""
    return MeshBuilder().add(*parts).arrays()


def grounded(vertices: np.ndarray, faces: np.ndarray) -> trimesh.Trimesh:
    """A mesh translated so its bounding box is centred at x = y = 0 with its minimum z at 0."""
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    shift = np.array([-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2]])
    return trimesh.Trimesh(vertices + shift, faces, process=False)


def ellipsoids(centres, radii, m: int = 16, k: int = 9) -> Part:
    """Ellipsoids (spheres when the three radii agree), lofted from the bottom pole to the top one.

    Parameters
    ----------
    centres : (B, 3) float
        Centres, metres.
    radii : (B, 3) or (B,) float
        Semi-axes along x, y, z, metres (one number: a sphere).
    m, k : int
        Points per latitude ring and latitude bands (``k - 1`` rings between the poles).
    """
    c = np.atleast_2d(np.asarray(centres, dtype=np.float64))
    r = np.asarray(radii, dtype=np.float64)
    r = np.broadcast_to(r[:, None] if r.ndim == 1 else np.atleast_2d(r), c.shape)
    theta = np.linspace(np.pi, 0.0, k + 1)[1:-1]
    phi = np.linspace(0.0, 2.0 * np.pi, m, endpoint=False)
    unit = np.stack([np.sin(theta)[:, None] * np.cos(phi), np.sin(theta)[:, None] * np.sin(phi),
                     np.broadcast_to(np.cos(theta)[:, None], (k - 1, m))], -1)
    rings = c[:, None, None] + r[:, None, None] * unit[None]
    return loft(rings, c - r * [0.0, 0.0, 1.0], c + r * [0.0, 0.0, 1.0])


def capsules(p0, p1, radius, m: int = 12, k: int = 4) -> Part:
    """Cylinders with hemispherical ends between point pairs (``k`` latitude bands per hemisphere).

    Parameters
    ----------
    p0, p1 : (B, 3) float
        Centres of the two hemispheres, metres. ``p0 != p1``.
    radius : (B,) float or float
        Radius, metres.
    """
    p0, p1 = np.broadcast_arrays(np.atleast_2d(np.asarray(p0, dtype=np.float64)),
                                 np.atleast_2d(np.asarray(p1, dtype=np.float64)))
    r = np.broadcast_to(np.asarray(radius, dtype=np.float64), (len(p0),))
    axis = p1 - p0
    axis = axis / np.linalg.norm(axis, axis=1, keepdims=True)
    u, v = _frames(axis)
    a = np.linspace(-0.5 * np.pi, 0.5 * np.pi, k + 1)[1:-1] if k > 1 else np.zeros(0)
    lat = np.concatenate([a[a < 0], [0.0], [0.0], a[a > 0]])
    base = np.where(np.arange(len(lat)) < len(lat) // 2, 0, 1)
    phi = np.linspace(0.0, 2.0 * np.pi, m, endpoint=False)
    ring = np.cos(phi)[None, :, None] * u[:, None] + np.sin(phi)[None, :, None] * v[:, None]  # (B, m, 3)
    ends = np.stack([p0, p1], axis=1)[:, base]  # (B, K, 3)
    rings = (ends[:, :, None] + r[:, None, None, None] * (np.cos(lat)[None, :, None, None] * ring[:, None]
             + np.sin(lat)[None, :, None, None] * axis[:, None, None]))
    return loft(rings, p0 - r[:, None] * axis, p1 + r[:, None] * axis)


def lattice(p0, p1, width0: float, width1: float | None = None, panels: int = 6, chords: int = 4,
            chord_r: float = 0.1, brace_r: float | None = None, up=(0.0, 0.0, 1.0), phase: float = 0.0) -> Part:
    """A braced lattice beam or mast from ``p0`` to ``p1``: ``chords`` chords, rings and zig-zag diagonals.

    Parameters
    ----------
    p0, p1 : (3,) float
        Centres of the two ends of the beam, metres.
    width0, width1 : float
        Circumradius of the cross-section at each end, metres (``width1`` defaults to ``width0``).
    panels : int
        Braced panels along the beam (>= 1).
    chords : int
        Chords around the section (3: triangular, 4: square).
    chord_r, brace_r : float
        Strut radii of the chords and of the rings and diagonals (default half of ``chord_r``).
    up : (3,) float
        A direction the section's first chord leans towards (ignored when parallel to the beam).
    phase : float
        Rotation of the section about the beam axis, radians.

    Returns
    -------
    Part
        ``chords * (3 * panels + 1)`` square struts.
    """
    p0, p1 = np.asarray(p0, dtype=np.float64), np.asarray(p1, dtype=np.float64)
    axis = (p1 - p0) / np.linalg.norm(p1 - p0)
    up = np.asarray(up, dtype=np.float64)
    u = up - axis * (up @ axis)
    u = _frames(axis[None])[0][0] if np.linalg.norm(u) < 1e-6 else u / np.linalg.norm(u)
    v = np.cross(axis, u)
    t = np.linspace(0.0, 1.0, panels + 1)
    w = width0 + ((width0 if width1 is None else width1) - width0) * t
    ang = phase + 2.0 * np.pi * np.arange(chords) / chords
    ring = np.cos(ang)[:, None] * u + np.sin(ang)[:, None] * v  # (chords, 3)
    nodes = p0 + t[:, None, None] * (p1 - p0) + w[:, None, None] * ring[None]  # (panels + 1, chords, 3)
    nxt = np.roll(nodes, -1, axis=1)
    starts = np.concatenate([nodes[:-1].reshape(-1, 3), nodes.reshape(-1, 3), nodes[:-1].reshape(-1, 3)])
    ends = np.concatenate([nodes[1:].reshape(-1, 3), nxt.reshape(-1, 3), nxt[1:].reshape(-1, 3)])
    brace = 0.5 * chord_r if brace_r is None else brace_r
    radius = np.concatenate([np.full(panels * chords, chord_r), np.full(len(starts) - panels * chords, brace)])
    return struts(starts, ends, radius, sides=4, phase=np.pi / 4)


def rotation(axis, angle: float) -> np.ndarray:
    """(4, 4) rotation about the unit vector ``axis`` (3,) through the origin by ``angle`` radians (Rodrigues)."""
    a = np.asarray(axis, dtype=np.float64)
    a = a / np.linalg.norm(a)
    k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    r = np.eye(4)
    r[:3, :3] = np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)
    return r


def translation(offset) -> np.ndarray:
    """(4, 4) translation by ``offset`` (3,) metres."""
    t = np.eye(4)
    t[:3, 3] = offset
    return t


def mirror(part: Part, axis: int) -> Part:
    """The mirror image of a part across the plane ``coordinate[axis] = 0`` (winding kept outward)."""
    m = np.eye(4)
    m[axis, axis] = -1.0
    return transform(part, m)


def pyramids(centres, half, height, yaw=0.0) -> Part:
    """Square or rectangular pyramids (spires, hip roofs' tops) standing on their bases.

    Parameters
    ----------
    centres : (B, 3) float
        Base centres, metres.
    half : (B, 2) or (B,) float
        Half-sides of the base along x and y, metres.
    height : (B,) float or float
        Height of the apex over the base, metres.
    """
    c = np.atleast_2d(np.asarray(centres, dtype=np.float64))
    h2 = np.asarray(half, dtype=np.float64)
    h2 = np.broadcast_to(h2[:, None] if h2.ndim == 1 else np.atleast_2d(h2), (len(c), 2))
    height = np.broadcast_to(np.asarray(height, dtype=np.float64), (len(c),))
    yaw = np.broadcast_to(np.asarray(yaw, dtype=np.float64), (len(c),))
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=np.float64)[None] * h2[:, None]
    cy, sy = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    xy = np.stack([cy * corners[..., 0] - sy * corners[..., 1], sy * corners[..., 0] + cy * corners[..., 1]], -1)
    ring = np.concatenate([xy + c[:, None, :2], np.broadcast_to(c[:, None, 2:], (len(c), 4, 1))], -1)
    return loft(ring[:, None], None, c + np.stack([0 * height, 0 * height, height], -1))


def gables(centres, extents, rise) -> Part:
    """Gable roofs: triangular prisms along x whose base (``extents`` x by y) lies at ``centres`` z.

    Parameters
    ----------
    centres : (B, 3) float
        Centres of the roofs' bases (the eaves' level), metres.
    extents : (B, 2) float
        Lengths along x (the ridge) and y (the span), metres.
    rise : (B,) float or float
        Height of the ridge over the eaves, metres.
    """
    c = np.atleast_2d(np.asarray(centres, dtype=np.float64))
    e = np.broadcast_to(np.atleast_2d(np.asarray(extents, dtype=np.float64)), (len(c), 2))
    rise = np.broadcast_to(np.asarray(rise, dtype=np.float64), (len(c),))
    zero = np.zeros_like(rise)
    tri = np.stack([np.stack([zero, -0.5 * e[:, 1], zero], -1), np.stack([zero, 0.5 * e[:, 1], zero], -1),
                    np.stack([zero, zero, rise], -1)], 1)  # (B, 3, 3)
    half = (0.5 * e[:, 0])[:, None, None] * np.array([1.0, 0.0, 0.0])
    return loft(np.stack([tri - half, tri + half], 1) + c[:, None, None])
