import pytest
import trimesh

from prednbv.scene.scene import Scene


@pytest.fixture(scope="module")
def scene():
    """A 2 x 1 x 1 m box standing on the ground at the origin."""
    box = trimesh.creation.box((2.0, 1.0, 1.0))
    box.apply_translation([0, 0, 0.5])
    return Scene(box, name="box")
