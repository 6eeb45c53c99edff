import numpy as np
import trimesh

from prednbv.geometry import look_at
from prednbv.planning.mapping.occupancy import OccupancyMap
from prednbv.planning.views.veto import veto_free
from prednbv.scene.scene import Scene
from prednbv.sensors import DepthCamera


def _map():
    """A unit box seen from +x: free in front of it, occupied on its face, unknown behind it."""
    frame = DepthCamera(64, 48, fov_deg=60).capture(Scene(trimesh.creation.box((1.0, 1.0, 1.0))),
                                                    look_at([4.0, 0, 0], [0, 0, 0]))
    m = OccupancyMap(0.05, max_free_range=6.0)
    m.insert(frame)
    return m


def test_point_in_observed_free_space_is_vetoed_unknown_and_occupied_kept():
    points = np.array([[2.0, 0.0, 0.0], [-0.3, 0.0, 0.0], [0.51, 0.0, 0.0], [-3.0, 0.1, 0.0]])
    vetoed = veto_free(points, _map(), confidence=np.array([0.9, 0.8, 0.7, 0.6]))
    assert vetoed.kept.tolist() == [False, True, True, True]
    np.testing.assert_array_equal(vetoed.points, points[1:])
    np.testing.assert_array_equal(vetoed.confidence, [0.8, 0.7, 0.6])


def test_empty_prediction_and_no_confidence():
    vetoed = veto_free(np.zeros((0, 3)), _map())
    assert vetoed.points.shape == (0, 3) and vetoed.kept.shape == (0,) and vetoed.confidence is None
