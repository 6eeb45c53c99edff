"""Obstacles around a target: generators for a hangar, a control tower, poles and trees, and their placement.

Every generator takes a ``numpy.random.Generator`` and returns a ``trimesh.Trimesh`` in metres, Z up, resting on
z = 0 and centred at x = y = 0 (closed parts, not a single watertight solid). :func:`place_obstacles` sets them on
the ground around a target so that none comes near it: each obstacle's footprint circle stays outside
``inner = max(inner_factor * R, R + clearance)`` of the target's centre, where ``R`` is the half-diagonal of the
target's horizontal bounding box, and obstacles keep ``clearance`` metres between each other's footprints, so a UAV
can fly between the target and the obstacles and between the obstacles.

>>> obstacles = place_obstacles(target, 3, rng)                 # random kinds
>>> hangar, tower = airport_scene_obstacles(target, rng)        # the paper's C-17 scene
"""

from __future__ import annotations

import numbers
from collections.abc import Callable, Sequence
from functools import lru_cache

import numpy as np
import trimesh

from prednbv.errors import InvalidSceneConfig
from prednbv.objects._mesh import MeshBuilder, Part, boxes, rotation_z, sections, struts


def hangar(rng: np.random.Generator, width: float | None = None, length: float | None = None,
           height: float | None = None) -> trimesh.Trimesh:
    """An aircraft hangar: an arched-roof hall (vertical walls, elliptic roof) with a low annex on one side.

    Parameters
    ----------
    rng : numpy.random.Generator
    width, length, height : float, optional
        Hall span (across the arch, along y), depth (along x) and ridge height, metres; default drawn from
        [30, 80], [30, 70] and [0.25, 0.4] x width.
    """
    width = float(rng.uniform(30.0, 80.0)) if width is None else float(width)
    length = float(rng.uniform(30.0, 70.0)) if length is None else float(length)
    height = float(rng.uniform(0.25, 0.4)) * width if height is None else float(height)
    wall = float(rng.uniform(0.35, 0.6))
    t = np.linspace(0.0, np.pi, 15)
    arch = np.stack([np.cos(t), (2 * wall - 1) + (2 - 2 * wall) * np.sin(t)], -1)
    profile = np.concatenate([[[-1.0, -1.0], [1.0, -1.0]], arch])
    hall = sections("x", [-0.5 * length, 0.5 * length], 0.5 * width, 0.5 * height, 0.0, 0.5 * height,
                    profile=profile)
    annex_h = min(6.0, wall * height)
    annex = boxes([[0.0, 0.5 * width + 4.0, 0.5 * annex_h]], [[0.6 * length, 8.0, annex_h]])
    return MeshBuilder().add(hall, annex).mesh()


def control_tower(rng: np.random.Generator, height: float | None = None) -> trimesh.Trimesh:
    """An air-traffic-control tower: base building, shaft, an outward-flared glazed octagonal cab, roof, antennas.

    Parameters
    ----------
    rng : numpy.random.Generator
    height : float, optional
        Height of the cab roof, metres; default drawn from [20, 45].
    """
    height = float(rng.uniform(20.0, 45.0)) if height is None else float(height)
    shaft_r = float(rng.uniform(2.0, 3.5))
    cab_r = shaft_r * float(rng.uniform(1.7, 2.4))
    cab_h = float(rng.uniform(4.0, 6.0))
    base = float(rng.uniform(10.0, 22.0))
    z_cab = height - cab_h
    parts = [boxes([[0.0, 0.0, 2.5]], [[base, 0.7 * base, 5.0]]),
             sections("z", [0.0, z_cab], shaft_r, shaft_r, m=12 if rng.random() < 0.5 else 4, phase=np.pi / 4),
             sections("z", z_cab - np.array([2.0, 0.0, -0.6, -cab_h]),
                      np.array([shaft_r, cab_r * 0.9, cab_r * 0.85, cab_r * 1.08]),
                      np.array([shaft_r, cab_r * 0.9, cab_r * 0.85, cab_r * 1.08]), m=8, phase=np.pi / 8),
             struts([[0, 0, height]], [[0, 0, height + 0.6]], 1.15 * cab_r, sides=8, phase=np.pi / 8),
             struts([[0.3 * cab_r, 0, height + 0.6], [-0.3 * cab_r, 0, height + 0.6]],
                    [[0.3 * cab_r, 0, height + 5.0], [-0.3 * cab_r, 0, height + 3.0]], 0.1, sides=6)]
    return MeshBuilder().add(*parts).mesh()


def pole(rng: np.random.Generator, height: float | None = None) -> trimesh.Trimesh:
    """A street-light or utility pole: a tapered post with either a lamp arm or a cross-arm with insulators.

    Parameters
    ----------
    rng : numpy.random.Generator
    height : float, optional
        Post height, metres; default drawn from [6, 15].
    """
    height = float(rng.uniform(6.0, 15.0)) if height is None else float(height)
    r = float(rng.uniform(0.12, 0.22))
    parts: list[Part] = [struts([[0, 0, 0]], [[0, 0, height]], r, 0.6 * r, sides=10)]
    if rng.random() < 0.5:
        reach = float(rng.uniform(1.5, 3.0))
        parts.append(struts([[0, 0, height - 0.3]], [[reach, 0, height]], 0.07, sides=6))
        parts.append(boxes([[reach, 0, height - 0.1]], [[0.8, 0.35, 0.2]]))
    else:
        span = float(rng.uniform(1.6, 2.6))
        parts.append(boxes([[0, 0, height - 0.5]], [[0.15, span, 0.15]]))
        feet = np.array([[0, -0.45 * span, height - 0.42], [0, 0.0, height - 0.42], [0, 0.45 * span, height - 0.42]])
        parts.append(struts(feet, feet + [0, 0, 0.35], 0.06, sides=6))
    return MeshBuilder().add(*parts).mesh()


@lru_cache(maxsize=1)
def _unit_sphere() -> tuple[np.ndarray, np.ndarray]:
    """A unit icosphere (2 subdivisions): vertices (162, 3), faces (320, 3)."""
    sphere = trimesh.creation.icosphere(subdivisions=2)
    return np.asarray(sphere.vertices, dtype=np.float64), np.asarray(sphere.faces, dtype=np.int64)


def tree(rng: np.random.Generator, height: float | None = None) -> trimesh.Trimesh:
    """A tree: a trunk with either a lumpy ellipsoidal crown (deciduous) or stacked cones (conifer).

    Parameters
    ----------
    rng : numpy.random.Generator
    height : float, optional
        Overall height, metres; default drawn from [5, 20].
    """
    height = float(rng.uniform(5.0, 20.0)) if height is None else float(height)
    trunk_r = 0.02 * height + 0.1
    if rng.random() < 0.5:
        crown_r = height * float(rng.uniform(0.2, 0.32))
        trunk_h = height - 1.6 * crown_r
        v, f = _unit_sphere()
        lumps = 1.0 + 0.12 * rng.standard_normal(len(v))
        crown = Part(v * lumps[:, None] * [crown_r, crown_r, 0.8 * crown_r] + [0, 0, height - 0.8 * crown_r], f)
        return MeshBuilder().add(struts([[0, 0, 0]], [[0, 0, trunk_h + 0.5 * crown_r]], trunk_r, sides=8),
                                 crown).mesh()
    tiers = int(rng.integers(2, 5))
    radius = height * float(rng.uniform(0.15, 0.25))
    k = np.arange(tiers)
    z0 = 0.2 * height + k * 0.8 * height / (tiers + 1)
    base = np.stack([np.zeros(tiers), np.zeros(tiers), z0], -1)
    tips = base + np.stack([np.zeros(tiers), np.zeros(tiers), height - z0], -1) * 0.9 / (1 + 0.3 * k)[:, None]
    tips[-1, 2] = height
    cones = struts(base, tips, radius * (1.0 - 0.18 * k), 0.0, sides=10)
    return MeshBuilder().add(struts([[0, 0, 0]], [[0, 0, 0.3 * height]], trunk_r, sides=8), cones).mesh()


OBSTACLE_KINDS: dict[str, Callable[[np.random.Generator], trimesh.Trimesh]] = {
    "hangar": hangar, "control_tower": control_tower, "pole": pole, "tree": tree}
"""Obstacle generators by name."""


def _footprint(mesh: trimesh.Trimesh) -> tuple[np.ndarray, float]:
    """Centre (2,) of a mesh's horizontal bounding box and the half-diagonal R of that box, metres."""
    lo, hi = mesh.bounds[:, :2]
    return 0.5 * (lo + hi), 0.5 * float(np.linalg.norm(hi - lo))


def default_clearance(target: trimesh.Trimesh) -> float:
    """Gap kept around the target and between obstacles: max(5 m, R / 4), R the target's footprint radius."""
    return max(5.0, 0.25 * _footprint(target)[1])


def arrange(target: trimesh.Trimesh, meshes: Sequence[trimesh.Trimesh], rng: np.random.Generator,
            clearance: float | None = None, inner_factor: float = 2.0) -> list[trimesh.Trimesh]:
    """Set obstacle meshes (centred at x = y = 0, on z = 0) on the ground around the target, yawed at random.

    Parameters
    ----------
    target : trimesh.Trimesh
        The target, metres, Z up.
    meshes : sequence of trimesh.Trimesh
        Obstacles, each centred at x = y = 0, resting on z = 0.
    rng : numpy.random.Generator
        Draws yaws and positions (256 candidates at a time, the first that fits is taken).
    clearance : float, optional
        Gap between footprints, metres; default :func:`default_clearance`.
    inner_factor : float
        Obstacle footprints stay outside ``max(inner_factor * R, R + clearance)`` of the target's centre.

    Returns
    -------
    list of trimesh.Trimesh
        The obstacles moved into place, in the order given.
    """
    clearance = default_clearance(target) if clearance is None else _positive(clearance, "clearance")
    centre, radius = _footprint(target)
    inner = max(inner_factor * radius, radius + clearance)
    placed: list[tuple[np.ndarray, float]] = []
    out = []
    for mesh in meshes:
        yaw = float(rng.uniform(0.0, 2.0 * np.pi))
        turned = np.asarray(mesh.vertices) @ rotation_z(yaw)[:3, :3].T
        r_obs = float(np.linalg.norm(turned[:, :2], axis=1).max())
        where = _free_spot(rng, centre, inner + r_obs, r_obs, placed, clearance)
        placed.append((where, r_obs))
        out.append(trimesh.Trimesh(turned + [where[0], where[1], 0.0], mesh.faces, process=False))
    return out


def _free_spot(rng: np.random.Generator, centre: np.ndarray, near: float, r_obs: float,
               placed: list[tuple[np.ndarray, float]], gap: float) -> np.ndarray:
    """A ground position at least ``near`` from ``centre`` whose circle of ``r_obs`` keeps ``gap`` from the others."""
    spread = max(0.5 * near, 2.0 * r_obs, 15.0)
    for _ in range(12):
        dist = near + rng.uniform(0.0, spread, 256)
        ang = rng.uniform(0.0, 2.0 * np.pi, 256)
        cand = centre + np.stack([dist * np.cos(ang), dist * np.sin(ang)], -1)
        ok = np.ones(len(cand), dtype=bool)
        for other, r_other in placed:
            ok &= np.linalg.norm(cand - other, axis=1) >= r_obs + r_other + gap
        if ok.any():
            return cand[int(np.argmax(ok))]
        spread *= 1.5
    raise InvalidSceneConfig(f"could not place {len(placed) + 1} obstacles around the target; ask for fewer")


def _positive(value, name: str) -> float:
    """``value`` as a float, or InvalidSceneConfig unless it is positive and finite."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not np.isfinite(value) or value <= 0:
        raise InvalidSceneConfig(f"{name} must be a positive number of metres, got {value!r}")
    return float(value)


def place_obstacles(target: trimesh.Trimesh, n: int, rng: np.random.Generator,
                    kinds: Sequence[str] | None = None, clearance: float | None = None) -> list[trimesh.Trimesh]:
    """Generate ``n`` obstacles of random kinds and place them around the target without touching it.

    Parameters
    ----------
    target : trimesh.Trimesh
        The target, metres, Z up.
    n : int
        Number of obstacles, >= 0.
    rng : numpy.random.Generator
        The only source of randomness: the same generator state gives the same obstacles, bit for bit.
    kinds : sequence of str, optional
        Kinds to draw from (uniformly); default all of :data:`OBSTACLE_KINDS`.
    clearance : float, optional
        Gap between footprints, metres; default :func:`default_clearance` (see :func:`arrange`).
    """
    if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < 0:
        raise InvalidSceneConfig(f"number of obstacles must be a non-negative integer, got {n!r}")
    kinds = tuple(OBSTACLE_KINDS) if kinds is None else tuple(kinds)
    unknown = [k for k in kinds if k not in OBSTACLE_KINDS]
    if unknown or not kinds:
        raise InvalidSceneConfig(f"unknown obstacle kinds {unknown or kinds!r}; known: {', '.join(OBSTACLE_KINDS)}")
    names = [kinds[i] for i in rng.integers(len(kinds), size=int(n))]
    meshes = [OBSTACLE_KINDS[name](rng) for name in names]
    return arrange(target, meshes, rng, clearance)


def airport_scene_obstacles(target: trimesh.Trimesh, rng: np.random.Generator,
                            clearance: float | None = None) -> list[trimesh.Trimesh]:
    """The paper's C-17 scene: a hangar sized to the target (span 1.1-1.5 x its largest side) and a control tower.

    Returns ``[hangar, control_tower]`` placed around the target as :func:`arrange` does.
    """
    span = float(np.clip(float(rng.uniform(1.1, 1.5)) * float(np.max(target.extents[:2])), 30.0, 120.0))
    meshes = [hangar(rng, width=span), control_tower(rng)]
    return arrange(target, meshes, rng, clearance)
