"""make_scene: one seed gives one scene; bad requests raise InvalidSceneConfig."""

import numpy as np
import pytest
import trimesh

from prednbv.errors import InputFileError, InvalidSceneConfig
from prednbv.scene.build import make_scene


def test_same_seed_same_target_other_seed_other_target():
    a, b = make_scene(object_class="airplane", seed=4), make_scene(object_class="airplane", seed=4)
    c = make_scene(object_class="airplane", seed=5)
    np.testing.assert_array_equal(a.target.vertices, b.target.vertices)
    assert a.name == "airplane-4" and a.obstacles == ()
    assert a.target.vertices.shape != c.target.vertices.shape or not np.allclose(a.target.vertices, c.target.vertices)


def test_mesh_file_is_scaled_and_grounded(tmp_path):
    path = tmp_path / "box.obj"
    trimesh.creation.box(extents=(1, 2, 4)).export(path)
    scene = make_scene(mesh=path, size=8.0, up="y")
    assert scene.name == "box"
    assert scene.target.extents.max() == pytest.approx(8.0)
    assert scene.target.bounds[0, 2] == pytest.approx(0.0)
    assert scene.target.extents[2] == pytest.approx(4.0)  # the file's y (2 m) is up, scaled by 2


@pytest.mark.parametrize("kwargs", [{}, dict(object_class="airplane", mesh="x.obj"), dict(object_class="blimp"),
                                    dict(object_class="rocket", obstacles=-1), dict(object_class="rocket", seed=-1),
                                    dict(object_class="rocket", obstacles="moon")])
def test_bad_requests(kwargs):
    with pytest.raises(InvalidSceneConfig):
        make_scene(**kwargs)


def test_missing_file(tmp_path):
    with pytest.raises(InputFileError):
        make_scene(mesh=tmp_path / "nope.obj")
