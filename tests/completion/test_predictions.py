"""Several predictions and their agreement behind the Completer interface (torch-free parts)."""

import numpy as np
import pytest

from prednbv.completion.base import (
    Completer,
    IdentityCompleter,
    Predictions,
    RotationEnsemble,
    agreement,
    rotated_predictions,
)
from prednbv.errors import ConfigError


@pytest.fixture
def cloud():
    rng = np.random.default_rng(3)
    return rng.normal(size=(300, 3)) * [2.0, 1.0, 0.5] + [5.0, -2.0, 1.0]


class WorldFin(Completer):
    """Adds a fin above the centroid along world +x, whatever the cloud's heading: not rotation-equivariant."""

    def complete(self, points):
        centre = points.mean(axis=0) + [0.0, 0.0, 10.0]
        fin = centre + np.linspace(1.0, 4.0, 20)[:, None] * [1.0, 0.0, 0.0]
        return np.concatenate([points, fin])


def test_default_complete_many_is_the_prediction_with_agreement_one(cloud):
    many = IdentityCompleter().complete_many(cloud)
    assert isinstance(many, Predictions) and len(many.clouds) == 1
    np.testing.assert_array_equal(many.cloud, IdentityCompleter().complete(cloud))
    assert many.agreement.shape == (300,) and (many.agreement == 1).all()


def test_agreement_of_identical_predictions_is_one(cloud):
    assert (agreement(cloud, [cloud, cloud.copy()], radius=1e-9) == 1).all()
    many = RotationEnsemble(IdentityCompleter(), rotations=4).complete_many(cloud)
    assert len(many.clouds) == 4 and (many.agreement == 1).all()
    for turned_back in many.clouds:  # an equivariant completer: every prediction turns back onto the first
        np.testing.assert_allclose(turned_back, cloud, atol=1e-9)


def test_agreement_counts_the_other_clouds_within_the_radius():
    ref = np.zeros((3, 3))
    ref[1, 0], ref[2, 0] = 1.0, 2.0
    others = [ref + [0.25, 0, 0], ref[:2] + [0.5, 0, 0], ref[:1] + [0.0, 0.25, 0]]  # 0.25 away: agrees (inclusive)
    np.testing.assert_allclose(agreement(ref, others, radius=0.25), [2 / 3, 1 / 3, 1 / 3])
    assert (agreement(ref, [], radius=0.25) == 1).all()


def test_a_completer_whose_turned_predictions_disagree_scores_lower(cloud):
    many = RotationEnsemble(WorldFin(), rotations=4).complete_many(cloud)
    assert [c.shape for c in many.clouds] == [(320, 3)] * 4
    assert many.agreement.shape == (320,) and many.agreement.dtype == np.float64
    assert (many.agreement[:300] == 1).all()  # the observed points agree
    assert (many.agreement[300:] == 0).all()  # each turned-back fin points elsewhere
    np.testing.assert_array_equal(many.cloud, WorldFin().complete(cloud))  # the first is complete()'s


def test_rotated_predictions_are_deterministic_and_validate(cloud):
    a, b = (rotated_predictions(WorldFin(), cloud, 3, radius=0.05) for _ in range(2))
    assert all(np.array_equal(x, y) for x, y in zip(a.clouds, b.clouds, strict=True))
    np.testing.assert_array_equal(a.agreement, b.agreement)
    assert len(rotated_predictions(WorldFin(), cloud, 1).clouds) == 1


@pytest.mark.parametrize("kwargs,message", [
    ({"rotations": 0}, "rotations must be an integer >= 1"),
    ({"rotations": 2.5}, "rotations must be an integer >= 1"),
    ({"agreement_radius": 0.0}, "agreement_radius must be > 0"),
    ({"min_agreement": 1.5}, "min_agreement must be in"),
])
def test_bad_ensemble_options_are_config_errors(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        RotationEnsemble(IdentityCompleter(), **kwargs)


def test_ensemble_wraps_only_a_completer_and_keeps_complete(cloud):
    with pytest.raises(ConfigError, match="wraps a Completer, got NoneType"):
        RotationEnsemble(None)
    ensemble = RotationEnsemble(WorldFin())
    np.testing.assert_array_equal(ensemble.complete(cloud), WorldFin().complete(cloud))
    np.testing.assert_array_equal(ensemble.complete_batch([cloud])[0], WorldFin().complete(cloud))


def test_min_agreement_keeps_the_points_the_turned_predictions_agree_on(cloud):
    agreed = RotationEnsemble(WorldFin(), rotations=4, min_agreement=1.0)
    np.testing.assert_array_equal(agreed.complete(cloud), WorldFin().complete(cloud)[:300])  # the fin disagrees
    assert [c.shape for c in agreed.complete_batch([cloud, cloud[:200]])] == [(300, 3), (200, 3)]
    every = RotationEnsemble(WorldFin(), rotations=4, min_agreement=0.0)
    assert every.complete(cloud).shape == (320, 3)
