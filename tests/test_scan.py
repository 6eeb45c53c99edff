import numpy as np
import pytest
import trimesh

from prednbv import scan as scan_module
from prednbv.errors import InvalidSceneConfig
from prednbv.scene.build import make_scene
from prednbv.scene.scene import Scene
from prednbv.sensors import DepthCamera


def test_merging_every_few_views_gives_the_one_shot_result(monkeypatch):
    rocket = make_scene(object_class="rocket", size=10.0, seed=0).target
    pole = trimesh.creation.box((1.0, 1.0, 6.0), trimesh.transformations.translation_matrix([3.0, 0.0, 3.0]))
    scene = Scene(rocket, (pole,))  # an obstacle every view sees beside the target
    poses = scan_module.orbit_poses(scene, 5, np.random.default_rng(0))
    camera = DepthCamera(48, 36)
    monkeypatch.setattr(scan_module, "_CHUNK", 100)
    whole = scan_module.scan(scene, camera, poses, 0.2)
    monkeypatch.setattr(scan_module, "_CHUNK", 2)
    batched = scan_module.scan(scene, camera, poses, 0.2)
    assert len(whole.target_points) > 0 and set(whole.scene_labels.tolist()) == {0, 1}
    for a, b in zip(whole, batched, strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("views", [0, -1, 2.5, scan_module.MAX_VIEWS + 1, float("nan"), True])
def test_views_outside_one_to_max_are_refused(views):
    with pytest.raises(InvalidSceneConfig, match=f"from 1 to {scan_module.MAX_VIEWS}"):
        scan_module.check_views(views)
