"""Curriculum stages and the perturbation / input frame of PoinTr-C."""

import math

import pytest
import torch

from prednbv.errors import ConfigError
from prednbv.training.curriculum import (
    PAPER_STAGES,
    Curriculum,
    perturb,
    random_rotations,
    random_translations,
    stage_at,
    to_input_frame,
    valid_rows,
)


def test_paper_stages_in_order():
    assert PAPER_STAGES == ((25, 0.0), (25, 0.1), (45, 0.1), (45, 0.25), (45, 0.5), (90, 0.5), (180, 0.5), (360, 0.5))
    seen = [stage_at(s, steps_per_stage=10) for s in range(0, 80, 10)]
    assert [(s.max_rotation_deg, s.max_translation) for s in seen] == list(PAPER_STAGES)
    assert [s.index for s in seen] == list(range(8))
    assert stage_at(9, steps_per_stage=10).index == 0 and stage_at(10, steps_per_stage=10).index == 1
    assert stage_at(10**6, steps_per_stage=10).index == 7  # the last stage holds


def test_configurable_stage_lengths():
    cur = Curriculum(stage_steps=(1, 2, 3, 4, 5, 6, 7, 8))
    assert cur.total_steps == 36
    assert [cur.stage_at(s).index for s in (0, 1, 2, 3, 5, 35)] == [0, 1, 1, 2, 2, 7]
    with pytest.raises(ConfigError, match="one positive step count"):
        Curriculum(stage_steps=(1, 2))


def test_rotation_and_translation_bounds():
    gen = torch.Generator().manual_seed(0)
    rot = random_rotations(500, 45.0, gen)
    eye = torch.eye(3).expand(500, 3, 3)
    assert torch.allclose(rot @ rot.transpose(1, 2), eye, atol=1e-5)
    assert torch.allclose(torch.linalg.det(rot), torch.ones(500), atol=1e-5)
    angles = torch.arccos(((rot.diagonal(dim1=1, dim2=2).sum(-1) - 1) / 2).clamp(-1, 1))
    assert float(angles.max()) <= math.radians(45) + 1e-3 and float(angles.max()) > math.radians(40)
    shift = random_translations(500, 0.5, gen)
    assert float(shift.norm(dim=1).max()) <= 0.5 + 1e-6 and float(shift.norm(dim=1).max()) > 0.45


def _clouds():
    gen = torch.Generator().manual_seed(1)
    gt = torch.randn(3, 400, 3, generator=gen)
    gt = gt / gt.norm(dim=-1).amax(dim=1)[:, None, None]
    partial = torch.cat([gt[:, :100] + 0.3, torch.zeros(3, 28, 3)], dim=1)  # 100 points, 28 padding rows
    return partial, gt


def test_partial_frame_is_the_partials_own_unit_sphere_plus_translation():
    partial, gt = _clouds()
    out = perturb(partial, gt, 360.0, 0.5, torch.Generator().manual_seed(2), frame="partial")
    mask = valid_rows(out.partial)
    assert int(mask.sum()) == 300 and torch.all(out.partial[~mask] == 0)  # padding stays exactly zero
    centroid = out.partial[:, :100].mean(dim=1)
    assert float(centroid.norm(dim=1).max()) <= 0.5 + 1e-5  # centroid moved only by the translation
    radius = (out.partial[:, :100] - centroid[:, None]).norm(dim=-1).amax(dim=1)
    assert torch.allclose(radius, torch.ones(3), atol=1e-5)  # own radius 1
    # the target is the same rigid motion + scale of the complete cloud: distances scale by one factor
    d_in = torch.cdist(out.partial[:, :100], out.gt)
    d_ref = torch.cdist(partial[:, :100], gt)
    assert torch.allclose(d_in * out.norm.scale[:, None, None], d_ref, atol=1e-4)


def test_to_canonical_maps_back_up_to_the_rotation():
    partial, gt = _clouds()
    out = perturb(partial, gt, 90.0, 0.25, torch.Generator().manual_seed(3), frame="partial")
    back = out.norm.to_canonical(out.gt)
    assert torch.allclose(back.norm(dim=-1), gt.norm(dim=-1), atol=1e-5)  # a rotation about the object's centre


def test_no_perturbation_frames():
    partial, gt = _clouds()
    same = to_input_frame(partial, gt, "canonical")
    assert torch.equal(same.partial, partial) and torch.equal(same.gt, gt)
    zero = perturb(partial, gt, 0.0, 0.0, torch.Generator().manual_seed(4), frame="canonical")
    assert torch.allclose(zero.partial, partial, atol=1e-6) and torch.allclose(zero.gt, gt, atol=1e-6)
    own = to_input_frame(partial, gt, "partial")
    assert torch.allclose(own.partial[:, :100].mean(dim=1), torch.zeros(3, 3), atol=1e-5)
    with pytest.raises(ConfigError, match="input frame"):
        to_input_frame(partial, gt, "world")
