"""Building a :class:`~prednbv.scene.scene.Scene` from what a user names: an object class or a mesh, plus obstacles.

>>> from prednbv.scene.build import make_scene
>>> scene = make_scene(object_class="airplane", obstacles="airport", seed=0)   # the demo: hangar + control tower
>>> scene = make_scene(mesh="model.obj", size=30.0, up="y", obstacles=3, seed=1)
"""

from __future__ import annotations

import numbers
from pathlib import Path

import numpy as np

from prednbv.errors import InvalidSceneConfig
from prednbv.scene.scene import Scene

OBSTACLE_PRESETS = ("airport",)
"""Named obstacle layouts: ``airport`` is a hangar and an air-traffic-control tower beside the target."""


def make_scene(object_class: str | None = None, mesh=None, size: float | None = None, up: str = "z",
               obstacles: int | str = 0, seed: int | np.random.Generator = 0, name: str | None = None,
               family: str | None = None) -> Scene:
    """A scene with one target and its obstacles, every random choice drawn from ``seed``.

    Parameters
    ----------
    object_class : str, optional
        A procedural class of :data:`prednbv.objects.CLASSES`; exactly one of ``object_class`` and ``mesh``.
    mesh : path or trimesh.Trimesh, optional
        A mesh file or ShapeNetCore model folder (loaded with ``size`` and ``up``), or a mesh in world units.
    size : float, optional
        Largest bounding-box side of the target in metres (default: the class's scale or the file's units).
    up : {'x', 'y', 'z'}
        The file's up axis (mesh files only).
    obstacles : int or 'airport'
        How many random obstacles (hangars, towers, poles, trees) to place around the target, or a preset.
    seed : int or numpy.random.Generator
        One seed (or a Generator), split into the object's and the obstacles' generators by ``spawn``.
    name : str, optional
        The scene's name in reports (default ``<class>-<seed>`` or the file's stem).
    family : str, optional
        The procedural class's family (:func:`prednbv.objects.families`; 'classic': the class as it was before
        families existed); default drawn from the seed.

    Raises
    ------
    InvalidSceneConfig
        Neither or both of ``object_class`` and ``mesh``, an unknown class or preset, a negative count or seed.
    """
    from prednbv.limits import check_size

    check_size("size", size, error=InvalidSceneConfig)
    if mesh is not None and family is not None:
        raise InvalidSceneConfig(f"a family ({family!r}) is for a procedural --object class, not a --mesh file; "
                                 "drop --family")
    object_rng, obstacle_rng = _split(seed)
    label = "" if isinstance(seed, np.random.Generator) else f"-{seed}"
    target, default_name = _target(object_class, mesh, size, up, object_rng, label, family)
    return Scene(target, tuple(_obstacles(target, obstacles, obstacle_rng)), name=name or default_name)


def _split(seed) -> list[np.random.Generator]:
    """Two independent generators from an integer seed or a Generator."""
    if isinstance(seed, np.random.Generator):
        return seed.spawn(2)
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise InvalidSceneConfig(f"seed must be a non-negative integer, got {seed!r}")
    return [np.random.default_rng(s) for s in np.random.SeedSequence(int(seed)).spawn(2)]


def _target(object_class, mesh, size, up, rng, label, family=None):
    if (object_class is None) == (mesh is None):
        raise InvalidSceneConfig("give exactly one of an object class (--object) or a mesh file (--mesh)")
    if object_class is not None:
        from prednbv import objects

        return objects.generate(object_class, rng, size=size, family=family), f"{object_class}{label}"
    if isinstance(mesh, (str, Path)):
        from prednbv.io import display
        from prednbv.scene.loading import load_mesh

        return load_mesh(mesh, size=size, up=up), display(Path(mesh).stem)
    from prednbv.scene.loading import normalize_mesh

    return normalize_mesh(mesh, size=size, up=up), "mesh"


def _obstacles(target, obstacles, rng) -> list:
    if isinstance(obstacles, str) and obstacles not in OBSTACLE_PRESETS:
        raise InvalidSceneConfig(f"unknown obstacle preset {obstacles!r}; use a count or one of "
                                 f"{', '.join(OBSTACLE_PRESETS)}")
    if not isinstance(obstacles, str):
        from prednbv.limits import MAX_OBSTACLES, check_count

        check_count("obstacles", obstacles, MAX_OBSTACLES, low=0, error=InvalidSceneConfig,
                    why="or a preset name: " + ", ".join(OBSTACLE_PRESETS))
    if obstacles == 0:
        return []
    from prednbv.scene import obstacles as layout

    if obstacles == "airport":
        return list(layout.airport_scene_obstacles(target, rng))
    return list(layout.place_obstacles(target, int(obstacles), rng))
