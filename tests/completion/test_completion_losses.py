"""Chamfer, F-score and EMD on point sets whose answers can be worked out by hand."""

import numpy as np
import pytest
import torch

from prednbv.completion.losses import ChamferDistanceL1, chamfer_l1, chamfer_l2, emd_approx, emd_exact
from prednbv.completion.metrics import compute_metrics, fscore


def t(points):
    return torch.tensor(points, dtype=torch.float32)


def test_chamfer_by_hand():
    x = t([[[0, 0, 0], [2, 0, 0]]])
    y = t([[[0, 0, 0], [0, 1, 0], [0, 0, 3]]])
    # x->y: 0, 4 (|(2,0,0)-(0,0,0)|^2). y->x: 0, 1, 9.
    assert chamfer_l2(x, y).item() == pytest.approx((0 + 4) / 2 + (0 + 1 + 9) / 3)  # no /2
    assert chamfer_l1(x, y).item() == pytest.approx(((0 + 2) / 2 + (0 + 1 + 3) / 3) / 2)  # with /2
    assert ChamferDistanceL1()(x, y).item() == pytest.approx(chamfer_l1(x, y).item())


def test_chamfer_means_run_over_the_whole_batch():
    x = t([[[0, 0, 0]], [[0, 0, 0]]])
    y = t([[[1, 0, 0], [0, 0, 0]], [[3, 0, 0], [5, 0, 0]]])
    # sample 0: d1 = [0], d2 = [1, 0]; sample 1: d1 = [9], d2 = [9, 25]
    assert chamfer_l2(x, y).item() == pytest.approx((0 + 9) / 2 + (1 + 0 + 9 + 25) / 4)


def test_ignore_zeros_uses_coordinate_sum_and_only_at_batch_one():
    x = t([[[1, 0, 0], [0, 0, 0], [1, -1, 0]]])  # rows 2 and 3 have x + y + z == 0
    y = t([[[1, 0, 0]]])
    assert chamfer_l2(x, y, ignore_zeros=True).item() == 0.0
    assert chamfer_l2(x, y).item() == pytest.approx((0 + 1 + 1) / 3)
    both = torch.cat([x, x])
    assert chamfer_l2(both, torch.cat([y, y]), ignore_zeros=True).item() == pytest.approx((0 + 1 + 1) / 3)


def test_chamfer_l1_gradient_is_finite_at_zero_distance():
    x = t([[[0, 0, 0], [1, 0, 0]]]).requires_grad_()
    y = t([[[0, 0, 0], [1, 1.5, 0]]])
    chamfer_l1(x, y).backward()
    assert torch.isfinite(x.grad).all()
    # x0 sits on y0 (zero gradient); x1 is nearest to y0 and nearest of y1:
    # d/dx1 of (|x1 - y0| / 2 + |y1 - x1| / 2) / 2 = ((1, 0, 0) + (0, -1, 0)) / 4
    torch.testing.assert_close(x.grad[0], t([[0, 0, 0], [0.25, -0.25, 0.0]]))


def test_fscore_by_hand():
    gt = t([[[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]]])
    assert fscore(gt + 0.005, gt).item() == pytest.approx(1.0)
    assert fscore(gt + 0.02, gt).item() == 0.0
    pred = t([[[0, 0, 0], [1, 0, 0], [5, 5, 5]]])  # precision 2/3, recall 2/4
    assert fscore(pred, gt).item() == pytest.approx(2 * (2 / 3) * 0.5 / (2 / 3 + 0.5))


def test_compute_metrics_names_and_scale():
    gt = t([[[0, 0, 0], [0.1, 0, 0]]]) + 0.5  # off the origin: no row has coordinate sum 0
    pred = t([[[0, 0, 0], [0.1, 0.02, 0]]]) + 0.5
    m = compute_metrics(pred, gt, require_emd=True)
    assert set(m) == {"F-Score", "CDL1", "CDL2", "EMDistance"}
    assert m["CDL2"] == pytest.approx(1000 * (0.0004 / 2 + 0.0004 / 2), rel=1e-4)
    assert m["CDL1"] == pytest.approx(1000 * (0.02 / 2 + 0.02 / 2) / 2, rel=1e-4)
    assert m["EMDistance"] == pytest.approx(1000 * 0.01, rel=1e-4)
    assert m["F-Score"] == pytest.approx(0.5)


def test_emd_exact_on_permutations_and_by_hand():
    rng = np.random.default_rng(0)
    x = torch.from_numpy(rng.normal(size=(2, 300, 3)))
    assert emd_exact(x, x[:, rng.permutation(300)]).abs().max().item() < 1e-12
    a, b = t([[[0, 0, 0], [1, 0, 0]]]), t([[[1, 0.5, 0], [0, 0.5, 0]]])  # matching each to its neighbour: 0.5
    assert emd_exact(a, b).item() == pytest.approx(0.5)
    with pytest.raises(ValueError, match="equal size"):
        emd_exact(a, b[:, :1])


def test_emd_approx_is_close_to_exact_and_differentiable():
    rng = np.random.default_rng(1)
    x = torch.from_numpy(rng.uniform(size=(1, 64, 3)).astype(np.float32)).requires_grad_()
    y = torch.from_numpy(rng.uniform(size=(1, 64, 3)).astype(np.float32))
    approx = emd_approx(x, y)
    exact = emd_exact(x, y, match_on="euclidean").item()
    assert exact <= approx.item() * 1.0001 and approx.item() < 1.1 * exact
    approx.sum().backward()
    assert torch.isfinite(x.grad).all() and x.grad.abs().sum() > 0
    assert emd_approx(y, y[:, torch.randperm(64)]).item() < 0.03
