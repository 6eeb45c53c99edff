import subprocess
import sys

import pytest

from prednbv.errors import ConfigError
from prednbv.training.config import preset


def test_every_variant_is_registered_in_a_fresh_process_without_the_training_package():
    code = ("from prednbv.completion.pointr import model_config\n"
            "import sys\n"
            "assert 'prednbv.training.config' not in sys.modules\n"
            "print(model_config('pointr_c_small')['trans_dim'], model_config('pointr_tiny')['trans_dim'])\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["96", "24"]


@pytest.mark.parametrize("overrides, expected", [
    ({"lr": "1e-4"}, {"lr": 1e-4}),                  # YAML 1.1 reads 1e-4 (no dot) as a string
    ({"steps": 3}, {"steps": 3}),
    ({"mirror_axes": [0, 1]}, {"mirror_axes": (0, 1)}),
    ({"mirror_axes": None}, {"mirror_axes": None}),
    ({"stage_steps": [1, 2]}, {"stage_steps": (1, 2)}),
    ({"stages": [[5, 0.1]]}, {"stages": ((5.0, 0.1),)}),
])
def test_overrides_are_converted_to_the_field_types(overrides, expected):
    cfg = preset("tiny", **overrides)
    assert {k: getattr(cfg, k) for k in expected} == expected


@pytest.mark.parametrize("overrides, message", [
    ({"lr": "abc"}, "lr must be a finite number, got 'abc'"),
    ({"lr": float("nan")}, "lr must be a finite number"),
    ({"steps": 2.5}, "steps must be a whole number"),
    ({"steps": True}, "steps must be a whole number"),
    ({"progress": "yes"}, "progress must be true or false"),
    ({"classes": "airplane"}, "classes must be a list"),
    ({"stages": [[1, 2, 3]]}, "stages must be a list"),
])
def test_overrides_of_the_wrong_type_are_refused(overrides, message):
    with pytest.raises(ConfigError, match=message):
        preset("tiny", **overrides)
