"""Obstacle generators and their placement: grounded, clear of the target and of each other, deterministic."""

import numpy as np
import pytest
import trimesh
from scipy.spatial import cKDTree

from prednbv import objects
from prednbv.errors import InvalidSceneConfig
from prednbv.scene import obstacles


@pytest.mark.parametrize("kind", list(obstacles.OBSTACLE_KINDS))
def test_generators_grounded_and_closed(kind):
    rng = np.random.default_rng(0)
    for _ in range(4):
        mesh = obstacles.OBSTACLE_KINDS[kind](rng)
        assert np.isfinite(mesh.vertices).all() and mesh.bounds[0, 2] == pytest.approx(0.0, abs=1e-9)
        assert mesh.is_watertight and mesh.volume > 0


def test_hangar_and_tower_sizes():
    rng = np.random.default_rng(2)
    h = obstacles.hangar(rng, width=50.0, length=40.0, height=15.0)
    assert h.extents[0] == pytest.approx(40.0) and h.extents[2] == pytest.approx(15.0)
    assert h.extents[1] >= 50.0  # hall plus its annex
    t = obstacles.control_tower(rng, height=30.0)
    assert 30.0 < t.extents[2] < 36.0


def _gap_to_box(mesh: trimesh.Trimesh, lo: np.ndarray, hi: np.ndarray) -> float:
    """Smallest horizontal distance from the mesh's vertices to a 2-D box (0 inside it)."""
    d = np.maximum(np.maximum(lo - mesh.vertices[:, :2], mesh.vertices[:, :2] - hi), 0.0)
    return float(np.linalg.norm(d, axis=1).min())


@pytest.mark.parametrize("name,seed", [("airplane", 0), ("train", 1), ("tower", 2), ("bridge", 3)])
def test_placed_obstacles_stay_clear_of_target_and_each_other(name, seed):
    target = objects.generate(name, seed)
    placed = obstacles.place_obstacles(target, 6, np.random.default_rng(seed))
    assert len(placed) == 6
    clearance = obstacles.default_clearance(target)
    lo, hi = target.bounds[:, :2]
    radius = 0.5 * np.linalg.norm(hi - lo)
    for mesh in placed:
        assert mesh.bounds[0, 2] == pytest.approx(0.0, abs=1e-9)
        assert _gap_to_box(mesh, lo, hi) >= clearance
        assert np.linalg.norm(mesh.vertices[:, :2] - (lo + hi) / 2, axis=1).min() >= 2.0 * radius - 1e-9
    for i, a in enumerate(placed):
        for b in placed[i + 1:]:  # footprints keep the clearance, so every pair of vertices does too
            assert cKDTree(a.vertices[:, :2]).query(b.vertices[:, :2])[0].min() >= clearance


def test_placement_is_deterministic():
    target = objects.generate("rocket", 0)
    a = obstacles.place_obstacles(target, 4, np.random.default_rng(9))
    b = obstacles.place_obstacles(target, 4, np.random.default_rng(9))
    c = obstacles.place_obstacles(target, 4, np.random.default_rng(10))
    assert all(x.vertices.tobytes() == y.vertices.tobytes() for x, y in zip(a, b, strict=True))
    assert any(x.vertices.shape != y.vertices.shape or not np.array_equal(x.vertices, y.vertices)
               for x, y in zip(a, c, strict=True))


def test_kinds_and_airport_scene():
    target = objects.generate("airplane", 4)
    trees = obstacles.place_obstacles(target, 3, np.random.default_rng(0), kinds=["tree"])
    assert all(m.extents[2] <= 20.0 + 1e-9 for m in trees)
    hangar, tower = obstacles.airport_scene_obstacles(target, np.random.default_rng(0))
    assert hangar.extents[:2].max() >= 30.0 and tower.extents[2] >= 20.0
    lo, hi = target.bounds[:, :2]
    assert _gap_to_box(hangar, lo, hi) > 0 and _gap_to_box(tower, lo, hi) > 0


@pytest.mark.parametrize("kwargs", [dict(n=-1), dict(n=2, kinds=["volcano"]), dict(n=2, kinds=[]),
                                    dict(n=1, clearance=0.0), dict(n=1.5)])
def test_bad_requests(kwargs):
    target = objects.generate("tower", 0)
    with pytest.raises(InvalidSceneConfig):
        obstacles.place_obstacles(target, rng=np.random.default_rng(0), **kwargs)
