"""The CPU k-d tree kNN gives the dense (official) neighbours on real partial views, and PoinTr the same output."""

import numpy as np
import pytest
import torch

from prednbv import objects
from prednbv.completion import ops
from prednbv.completion.completer import normalise, resample
from prednbv.completion.pointr import build_pointr
from prednbv.geometry import look_at
from prednbv.scene.build import make_scene
from prednbv.sensors import DepthCamera, Lidar

SENSORS = {"camera": DepthCamera(256, 192, fov_deg=60, max_range=1e4),
           "lidar": Lidar(channels=16, azimuth_step_deg=0.5, max_range=1e4)}


def partial_view(object_class, sensor, seed):
    """Target points of one view from 2 bounding radii away, in the model frame (normalised), float64."""
    scene = make_scene(object_class, seed=seed)
    centre, radius = scene.target_center, scene.target_radius
    eye = centre + 2.0 * radius * np.array([np.cos(seed), np.sin(seed), 0.4])
    points = SENSORS[sensor].capture(scene, look_at(eye, centre)).target_points
    return normalise(points)[0]


@pytest.fixture(scope="module")
def views():
    return {(c, s): partial_view(c, s, i) for i, c in enumerate(objects.CLASSES) for s in SENSORS}


def knn_both(k, ref, query):
    return ops.knn_point(k, ref, query, backend="kdtree"), ops.knn_point(k, ref, query, backend="dense")


@pytest.mark.parametrize("sensor", list(SENSORS))
def test_kdtree_knn_equals_dense_on_partial_views_of_every_class(views, sensor):
    for object_class in objects.CLASSES:
        points = views[object_class, sensor]
        assert len(points) >= 20, (object_class, sensor)
        own = torch.from_numpy(resample(points, min(len(points), 2048)))[None]  # distinct points: the tree path
        model_input = torch.from_numpy(resample(points, 2048))[None]  # FPS'd or tiled, as PoinTrCompleter does
        for k, ref, query in ((16, own, own), (8, own, own[:, ::4]), (16, model_input, model_input)):
            fast, dense = knn_both(k, ref, query)
            assert torch.equal(fast.sort(-1).values, dense.sort(-1).values), (object_class, sensor, k)
            if ref.shape[1] >= ops.TOPK_PARTIAL_SORT_RATIO * k and torch.backends.mkl.is_available():
                assert torch.equal(fast, dense), (object_class, sensor, k)  # dense topk's order, too
        assert torch.equal(ops.knn_point(16, model_input, model_input), dense)  # the CPU default


@pytest.fixture(scope="module")
def small_pointr():
    return build_pointr("pointr_small", seed=0).eval()


@pytest.mark.parametrize("object_class", ["airplane", "watercraft"])
def test_pointr_output_is_the_same_with_the_fast_and_the_dense_knn(small_pointr, views, monkeypatch, object_class):
    points = views[object_class, "camera"]
    xyz = torch.from_numpy(resample(points, 2048))[None]
    used = []
    kdtree = ops._knn_kdtree
    monkeypatch.setattr(ops, "_knn_kdtree", lambda *args: used.append(1) or kdtree(*args))
    with torch.inference_mode():
        fast = small_pointr(xyz)
        assert used, "the default path did not use the k-d tree"
        monkeypatch.setattr(ops, "KNN_DENSE_MAX_PAIRS", 2**62)  # every kNN dense: the official computation
        dense = small_pointr(xyz)
    for a, b in zip(fast, dense, strict=True):
        assert (a - b).abs().max().item() <= 1e-5
        if torch.backends.mkl.is_available():
            assert torch.equal(a, b)
