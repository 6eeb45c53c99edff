"""FPS, gather, kNN and nearest-neighbour ops against naive references written from the kernels' definitions."""

import numpy as np
import pytest
import torch
from pointr_reference import naive_fps

from prednbv.completion import ops
from prednbv.completion.ops import (
    fps,
    furthest_point_sample,
    gather_operation,
    gather_points,
    get_knn_index,
    knn_point,
    nearest_neighbour,
    square_distance,
)

cuda = pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a CUDA device")


@pytest.fixture(scope="module")
def clouds():
    rng = np.random.default_rng(7)
    pts = rng.normal(size=(4, 200, 3)).astype(np.float32)
    pts[1, 120:] = 0.0  # zero padding, as PCN partials with fewer than 2048 points
    pts[2, 3] = [0.01, 0.02, 0.0]  # |p|^2 = 5e-4 <= 1e-3: never picked
    pts[2, 4] = [0.0, 0.0, 0.0316]  # |p|^2 = 9.99e-4 <= 1e-3: never picked
    pts[3] = 0.0  # all skipped: every pick is 0
    return pts


@pytest.mark.parametrize("backend", ["numpy", "torch"])
def test_fps_matches_the_kernel_loop(clouds, backend):
    got = furthest_point_sample(torch.from_numpy(clouds), 40, backend=backend).numpy()
    want = np.stack([naive_fps(c, 40) for c in clouds])
    np.testing.assert_array_equal(got, want)


def test_fps_start_index_and_skips(clouds):
    idx = furthest_point_sample(torch.from_numpy(clouds), 100)
    assert (idx[:, 0] == 0).all()
    assert idx[1, 1:].max() < 120  # padded rows never picked after the first
    assert not np.isin([3, 4], idx[2, 1:].numpy()).any()  # near-origin points skipped
    assert (idx[3] == 0).all()


def test_fps_first_pick_is_index_zero_even_when_zero():
    pts = torch.tensor([[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.0]]])
    assert furthest_point_sample(pts, 3).tolist() == [[0, 3, 2]]


def test_fps_direct_differences_not_matmul_form():
    """A case where |a|^2 + |b|^2 - 2ab rounds differently: far from the origin, tiny separations."""
    rng = np.random.default_rng(1)
    pts = (1000.0 + rng.normal(scale=1e-2, size=(1, 300, 3))).astype(np.float32)
    got = furthest_point_sample(torch.from_numpy(pts), 60).numpy()[0]
    np.testing.assert_array_equal(got, naive_fps(pts[0], 60))
    x = torch.from_numpy(pts[0])
    matmul_form = (x * x).sum(-1)[:, None] + (x * x).sum(-1)[None] - 2 * x @ x.T
    temp, picks = torch.full((300,), 1e10), [0]
    for _ in range(59):
        temp = torch.minimum(temp, matmul_form[picks[-1]])
        picks.append(int(temp.argmax()))
    assert picks != got.tolist()  # the case tells the two forms apart


def test_gathers():
    pts = torch.arange(2 * 5 * 3, dtype=torch.float32).view(2, 5, 3)
    idx = torch.tensor([[4, 0], [1, 1]])
    assert torch.equal(gather_points(pts, idx), torch.stack([pts[0, [4, 0]], pts[1, [1, 1]]]))
    assert torch.equal(gather_operation(pts.transpose(1, 2), idx), gather_points(pts, idx).transpose(1, 2))
    assert torch.equal(fps(pts, 2), gather_points(pts, furthest_point_sample(pts, 2)))


def test_knn_point_is_the_k_nearest_self_included():
    rng = np.random.default_rng(2)
    ref = torch.from_numpy(rng.normal(size=(2, 50, 3)).astype(np.float32))
    idx = knn_point(5, ref, ref)
    brute = torch.cdist(ref.double(), ref.double()).argsort(-1)[..., :5]
    assert torch.equal(idx.sort(-1).values, brute.sort(-1).values)
    assert (idx == torch.arange(50).view(1, 50, 1)).any(-1).all()  # self is a neighbour


def test_square_distance_form():
    a, b = torch.tensor([[[1.0, 2.0, 3.0]]]), torch.tensor([[[0.0, 0.0, 0.0], [1.0, 2.0, 4.0]]])
    assert square_distance(a, b).tolist() == [[[14.0, 1.0]]]


def test_get_knn_index_layout():
    rng = np.random.default_rng(3)
    q = torch.from_numpy(rng.normal(size=(2, 3, 6)).astype(np.float32))
    k = torch.from_numpy(rng.normal(size=(2, 3, 10)).astype(np.float32))
    flat = get_knn_index(q, k, k=4)
    assert flat.shape == (2 * 4 * 6,)
    per = flat.view(2, 4, 6)  # (B, k, Nq), offset by b * Nk
    assert per[0].max() < 10 and per[1].min() >= 10
    want = knn_point(4, k.transpose(1, 2), q.transpose(1, 2)).transpose(1, 2) + torch.tensor([0, 10]).view(2, 1, 1)
    assert torch.equal(per.sort(1).values, want.sort(1).values)


@pytest.mark.parametrize("backend", ["kdtree", "torch"])
def test_nearest_neighbour_values_chunking_and_gradients(backend):
    rng = np.random.default_rng(4)
    a = torch.from_numpy(rng.normal(size=(2, 37, 3)).astype(np.float32)).requires_grad_()
    b = torch.from_numpy(rng.normal(size=(2, 23, 3)).astype(np.float32)).requires_grad_()
    full = ((a[:, :, None] - b[:, None]) ** 2).sum(-1)
    nn_ = nearest_neighbour(a, b, max_elements=50, backend=backend)  # many chunks for "torch"
    torch.testing.assert_close(nn_.dist1, full.min(2).values)
    torch.testing.assert_close(nn_.dist2, full.min(1).values)
    assert torch.equal(nn_.idx1, full.argmin(2)) and torch.equal(nn_.idx2, full.argmin(1))
    (nn_.dist1.sum() + 2 * nn_.dist2.sum()).backward()
    got = a.grad.clone(), b.grad.clone()
    a.grad = b.grad = None
    (full.min(2).values.sum() + 2 * full.min(1).values.sum()).backward()
    torch.testing.assert_close(got[0], a.grad)
    torch.testing.assert_close(got[1], b.grad)


@cuda
def test_fps_and_knn_on_cuda_match_cpu(clouds):
    pts = torch.from_numpy(clouds)
    cpu = furthest_point_sample(pts, 40)
    assert torch.equal(furthest_point_sample(pts.cuda(), 40).cpu(), cpu)
    ref = pts[:3]
    got = knn_point(8, ref.cuda(), ref.cuda()).cpu().sort(-1).values
    assert torch.equal(got, knn_point(8, ref, ref).sort(-1).values)
    a, b = ref[:, :150].contiguous(), ref[:, 150:].contiguous()
    on_gpu, on_cpu = nearest_neighbour(a.cuda(), b.cuda()), nearest_neighbour(a, b)
    torch.testing.assert_close(on_gpu.dist1.cpu(), on_cpu.dist1)
    torch.testing.assert_close(on_gpu.dist2.cpu(), on_cpu.dist2)


def assert_kdtree_is_dense(k, ref, query):
    """Same sets as dense top-k; same order too where dense topk sorts (Nk >= 64 k) and the BLAS is MKL."""
    dense = knn_point(k, ref, query, backend="dense")
    fast = knn_point(k, ref, query, backend="kdtree")
    assert torch.equal(fast.sort(-1).values, dense.sort(-1).values)
    if ref.shape[1] >= ops.TOPK_PARTIAL_SORT_RATIO * k and torch.backends.mkl.is_available():
        assert torch.equal(fast, dense)


def unit_sphere(rng, shape):
    pts = rng.normal(size=shape)
    return torch.from_numpy((pts / np.linalg.norm(pts, axis=-1, keepdims=True)).astype(np.float32))


@pytest.mark.parametrize("nq", [2048, 512])
def test_kdtree_knn_gives_the_dense_sets(nq):
    ref = unit_sphere(np.random.default_rng(8), (2, 2048, 3))
    query = ref[:, :nq]
    assert_kdtree_is_dense(16, ref, query)
    assert torch.equal(knn_point(16, ref, query), knn_point(16, ref, query, backend="dense"))  # the CPU default


def lattice(n, spacing=0.1, offset=(0.0, 0.0, 0.0)):
    """(1, n³, 3) float32 grid points: exact distance ties everywhere."""
    g = np.stack(np.meshgrid(*[np.arange(n)] * 3, indexing="ij"), -1).reshape(-1, 3) * spacing + offset
    return torch.from_numpy(g.astype(np.float32))[None]


def rings(rng, centres=48, per_ring=24, radius=0.05):
    """Each centre with a ring of points around it: equal exact distances that float32 rounds apart (near-ties)."""
    c = rng.uniform(-1, 1, size=(centres, 1, 3))
    angle = np.linspace(0, 2 * np.pi, per_ring, endpoint=False)
    ring = radius * np.stack([np.cos(angle), np.sin(angle), np.zeros_like(angle)], -1)
    pts = np.concatenate([c, c + ring], axis=1).reshape(1, -1, 3)
    return torch.from_numpy(pts.astype(np.float32))


def near_tie_inputs():
    rng = np.random.default_rng(11)
    base = unit_sphere(rng, (1, 1500, 3))
    duplicated = torch.cat([base, base[:, rng.choice(1500, 548)]], 1)[:, rng.permutation(2048)]
    jitter = torch.from_numpy(rng.normal(scale=1e-7, size=(1, 13**3, 3)).astype(np.float32))
    return {
        "duplicated points": duplicated,
        "tiled 5x (as PoinTrCompleter pads small clouds)": base[:, np.resize(np.arange(410), 2048)],
        "lattice": lattice(13),
        "lattice far from the origin": lattice(13, offset=(40.0, -25.0, 10.0)),
        "lattice with ulp-scale jitter": lattice(13, offset=(3.0, 1.0, -2.0)) + jitter,
        "equal-distance rings": rings(rng),
    }


@pytest.mark.parametrize("name", list(near_tie_inputs()))
@pytest.mark.parametrize("k", [8, 16])
def test_kdtree_knn_equals_dense_on_near_ties(name, k):
    ref = near_tie_inputs()[name]
    assert_kdtree_is_dense(k, ref, ref)
    assert_kdtree_is_dense(k, ref, ref[:, ::3].contiguous())


def test_near_ties_take_dense_rows_and_need_the_bound(monkeypatch):
    """The lattice queries go through the dense fallback; with no rounding bound the sets would differ."""
    ref = lattice(13)
    ref = ref + torch.from_numpy(np.random.default_rng(3).normal(scale=1e-5, size=ref.shape).astype(np.float32))
    calls = []
    rows_fn = ops._knn_dense_rows
    monkeypatch.setattr(ops, "_knn_dense_rows", lambda k, r, q, rows: calls.append(len(rows)) or rows_fn(k, r, q, rows))
    assert_kdtree_is_dense(16, ref, ref)
    assert calls and 0 < calls[0] < ref.shape[1]  # some rows, not all: the tree path did run
    monkeypatch.setattr(ops, "KNN_TIE_ULPS", 0)  # only exact-distance ties redone
    dense = knn_point(16, ref, ref, backend="dense").sort(-1).values
    assert not torch.equal(knn_point(16, ref, ref, backend="kdtree").sort(-1).values, dense)


def test_kdtree_knn_edge_cases():
    ref = unit_sphere(np.random.default_rng(12), (2, 40, 3))
    assert_kdtree_is_dense(40, ref, ref)  # every point a neighbour
    bad = ref.clone()
    bad[0, 5] = float("nan")  # no distance bound: the dense computation decides, as it does officially
    fast, dense = knn_point(4, bad, bad, backend="kdtree"), knn_point(4, bad, bad, backend="dense")
    assert torch.equal(fast[0], dense[0]) and torch.equal(fast[1].sort(-1).values, dense[1].sort(-1).values)
    double = ref.double()
    assert torch.equal(knn_point(4, double, double, backend="kdtree").sort(-1).values,
                       knn_point(4, double, double, backend="dense").sort(-1).values)
