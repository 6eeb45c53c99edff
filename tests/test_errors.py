"""check_choice: the value back when it is allowed; otherwise the caller's error, saying what was wrong and right."""

import pytest

from prednbv.errors import ConfigError, DatasetError, PredNBVError, check_choice


def test_an_allowed_value_comes_back():
    assert check_choice("frame", "partial", ("canonical", "partial")) == "partial"
    assert check_choice("partial", None, (None, "easy")) is None
    assert check_choice("sensor", "lidar", {"camera": 1, "lidar": 2}) == "lidar"


def test_another_value_raises_the_given_error_naming_both():
    with pytest.raises(ConfigError, match=r"^frame must be one of canonical, partial, got 'model'$"):
        check_choice("frame", "model", ("canonical", "partial"))
    with pytest.raises(DatasetError, match=r"must be one of None, easy, got 3"):
        check_choice("partial", 3, (None, "easy"), DatasetError)


def test_every_error_is_a_prednbv_error():
    with pytest.raises(PredNBVError):
        check_choice("x", 0, ())
