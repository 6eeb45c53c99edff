import numpy as np
import trimesh

from prednbv.geometry import look_at
from prednbv.planning.occupancy import OccupancyMap
from prednbv.scene.scene import Scene
from prednbv.sensors import DepthCamera


def _frame():
    box = trimesh.creation.box((1.0, 1.0, 1.0))
    scene = Scene(box)
    return DepthCamera(64, 48, fov_deg=60).capture(scene, look_at([4.0, 0, 0], [0, 0, 0]))


def test_box_frame_free_occupied_unknown():
    m = OccupancyMap(0.05, max_free_range=6.0)
    m.insert(_frame())
    assert m.is_occupied(np.array([[0.51, 0.0, 0.0]]))[0]
    assert m.is_free(np.array([[2.0, 0.0, 0.0], [1.0, 0.2, 0.1]])).all()
    assert m.is_unknown(np.array([[-0.3, 0.0, 0.0], [-3.0, 0.0, 0.0]])).all()  # inside and behind the box
    assert m.is_free(np.array([[1.0, 1.5, 0.0]]))[0]  # on a missed ray (26.6° off axis), within max_free_range
    centers = m.occupied_centers()
    assert len(centers) > 50 and np.allclose(centers[:, 0], 0.525, atol=0.06)


def test_frontier_is_free_next_to_unknown():
    m = OccupancyMap(0.1, max_free_range=6.0)
    m.insert(_frame())
    frontier = m.frontier_voxels(np.array([[-2.0, -2, -2], [2, 2, 2]]))
    assert len(frontier) > 0 and m.is_free(frontier).all()
