"""The PoinTr model against the spec's pitfalls, one by one, and its state-dict keys against the official list."""

import json
from pathlib import Path

import numpy as np
import pytest
import torch
from pointr_reference import naive_fps

from prednbv.completion.ops import gather_points
from prednbv.completion.pointr import (
    VARIANTS,
    PoinTr,
    build_pointr,
    count_parameters,
    folding_grid,
    model_config,
)
from prednbv.errors import ConfigError

# A copy of shared/reference/pointr-state-dict-keys.txt: the official key -> shape lists of both configs.
REFERENCE = Path(__file__).resolve().parent / "data" / "pointr-state-dict-keys.txt"
CONFIGS = Path(__file__).resolve().parents[2] / "src" / "prednbv" / "configs"
N = 512


def reference_keys() -> dict[str, list[tuple[str, list[int]]]]:
    """{'pcn': [(key, shape), ...], 'shapenet55': [...]} from the official key list (leading 'module.' dropped)."""
    out, current = {}, None
    for line in REFERENCE.read_text().splitlines():
        if line.startswith("#"):
            current = "pcn" if line.startswith("# PCN") else "shapenet55"
            out[current] = []
        elif line.strip():
            key, shape = line.split("\t")
            out[current].append((key.removeprefix("module."), json.loads(shape)))
    return out


@pytest.fixture(scope="module")
def tiny():
    """A tiny PoinTr (same classes; C=24, M=16, fold_step 3) with non-trivial BN statistics, in eval mode."""
    with torch.random.fork_rng():
        torch.manual_seed(0)  # the weights too: the same model whatever ran before
        model = PoinTr(trans_dim=24, num_query=16, num_pred=144, knn_layer=1)
        for m in model.modules():  # non-trivial BN affine and statistics
            if isinstance(m, torch.nn.BatchNorm1d):
                m.weight.data.uniform_(0.5, 1.5)
                m.bias.data.uniform_(-0.2, 0.2)
                m.running_mean.uniform_(-0.1, 0.1)
                m.running_var.uniform_(0.5, 2.0)
    return model.eval()


@pytest.fixture(scope="module")
def xyz():
    rng = np.random.default_rng(0)
    pts = rng.normal(size=(2, N, 3))
    return torch.from_numpy((pts / np.linalg.norm(pts, axis=-1, keepdims=True)).astype(np.float32))


def run_with_hooks(model, xyz, modules):
    """Forward, recording (inputs, output) of each named module, in call order."""
    seen = {name: [] for name in modules}
    handles = [model.get_submodule(name).register_forward_hook(
        lambda mod, args, out, name=name: seen[name].append((args, out))) for name in modules]
    try:
        with torch.no_grad():
            coarse, fine = model(xyz)
    finally:
        for h in handles:
            h.remove()
    return coarse, fine, seen


@pytest.mark.parametrize("variant,tag", [("pointr_pcn", "pcn"), ("pointr_shapenet55", "shapenet55")])
def test_state_dict_keys_and_shapes_are_the_official_ones(variant, tag):
    with torch.device("meta"):
        model = build_pointr(variant)
    ours = [(k, list(v.shape)) for k, v in model.state_dict().items()]
    assert len(ours) == 408
    assert ours == reference_keys()[tag]  # names, shapes and order


def test_parameter_counts_match_the_official_model():
    with torch.device("meta"):
        assert count_parameters(build_pointr("pointr_shapenet55")) == (42_104_454, 30_883_206)
        assert count_parameters(build_pointr("pointr_pcn")) == (42_498_054, 31_276_806)
        small = build_pointr("pointr_small")
    assert [k for k in small.state_dict()] == [k for k, _ in reference_keys()["shapenet55"]]
    assert small.fold_step ** 2 * small.num_query == small.num_pred


def test_output_shapes_include_input_and_fps_of_input(tiny, xyz):
    coarse, fine = tiny(xyz)
    assert coarse.shape == (2, 32, 3) and fine.shape == (2, 144 + N, 3)
    assert torch.equal(fine[:, 144:], xyz)  # the raw input, as is


def test_coarse_second_half_is_fps_of_input(tiny, xyz):
    coarse, _ = tiny(xyz)
    idx = torch.from_numpy(np.stack([naive_fps(c, 16) for c in xyz.numpy()]))
    assert torch.equal(coarse[:, 16:], gather_points(xyz, idx))


def test_too_few_input_points_is_refused(tiny):
    from prednbv.errors import InvalidPointCloud

    with pytest.raises(InvalidPointCloud, match="N >= 512"):
        tiny(torch.zeros(1, 511, 3))


def test_zero_padded_input_never_puts_padding_in_coarse(tiny, xyz):
    padded = xyz.clone()
    padded[:, 200:] = 0.0
    with torch.no_grad():
        coarse, fine = tiny(padded)
    assert torch.isfinite(fine).all()
    assert (coarse[:, 16:].abs().sum(-1) > 0).all()  # row 0 is real, the pads are skipped by FPS
    assert (fine[:, 144 + 200:] == 0).all()  # ...but the fine output carries the pads


def test_geometry_branch_only_in_the_first_knn_layer_blocks(tiny, xyz):
    with torch.no_grad():
        ref = tiny(xyz)[1]
        saved = {k: v.clone() for k, v in tiny.state_dict().items()}
        try:
            for blk in list(tiny.base_model.encoder)[1:] + list(tiny.base_model.decoder)[1:]:
                for name in ("knn_map", "merge_map", "knn_map_cross", "merge_map_cross"):
                    if hasattr(blk, name):
                        for p in getattr(blk, name).parameters():
                            p.zero_()
            assert torch.equal(tiny(xyz)[1], ref)
            for p in tiny.base_model.encoder[0].knn_map.parameters():
                p.zero_()
            assert not torch.allclose(tiny(xyz)[1], ref, atol=1e-4)
            tiny.load_state_dict(saved)
            for p in tiny.base_model.decoder[0].merge_map_cross.parameters():
                p.zero_()
            assert not torch.allclose(tiny(xyz)[1], ref, atol=1e-4)
        finally:
            tiny.load_state_dict(saved)


def test_encoder_adds_pos_at_every_block_and_decoder_memory_has_none(tiny, xyz):
    enc = [f"base_model.encoder.{i}" for i in range(6)]
    dec = [f"base_model.decoder.{i}" for i in range(8)]
    _, _, seen = run_with_hooks(tiny, xyz, ["base_model.pos_embed", "base_model.input_proj", *enc, *dec])
    pos = seen["base_model.pos_embed"][0][1].transpose(1, 2)
    prev = seen["base_model.input_proj"][0][1].transpose(1, 2)
    for i, name in enumerate(enc):
        args, out = seen[name][0]
        torch.testing.assert_close(args[0], prev + pos, rtol=0, atol=0)
        assert len(args) == (2 if i < 1 else 1)  # kNN index only for i < knn_layer
        prev = out
    for i, name in enumerate(dec):
        args, _ = seen[name][0]
        assert torch.equal(args[1], prev)  # memory = encoder output, no pos
        assert len(args) == (4 if i < 1 else 2)


def test_query_and_rebuild_concat_orders(tiny, xyz):
    names = ["base_model.increase_dim", "base_model.coarse_pred", "base_model.mlp_query", "base_model.decoder.7",
             "increase_dim", "reduce_map"]
    coarse, _, seen = run_with_hooks(tiny, xyz, names)
    b, m = 2, 16
    coarse_pts = coarse[:, :m]
    torch.testing.assert_close(seen["base_model.coarse_pred"][0][1].reshape(b, m, 3), coarse_pts, rtol=0, atol=0)
    g = seen["base_model.increase_dim"][0][1].max(-1)[0]
    qf = seen["base_model.mlp_query"][0][0][0]  # (B, 1027, M): [global 1024, xyz 3]
    assert torch.equal(qf[:, :1024], g.unsqueeze(-1).expand(-1, -1, m))
    assert torch.equal(qf[:, 1024:], coarse_pts.transpose(1, 2))
    q = seen["base_model.decoder.7"][0][1]
    g2 = seen["increase_dim"][0][1].max(-1)[0]
    rf = seen["reduce_map"][0][0][0].view(b, m, -1)  # [global 1024, q C, xyz 3]
    assert torch.equal(rf[..., :1024], g2.unsqueeze(1).expand(-1, m, -1))
    assert torch.equal(rf[..., 1024:1048], q)
    assert torch.equal(rf[..., 1048:], coarse_pts)


def test_fold_grid_channel_order_and_fine_layout(tiny, xyz):
    assert folding_grid(3).tolist() == [[-1, 0, 1, -1, 0, 1, -1, 0, 1], [-1, -1, -1, 0, 0, 0, 1, 1, 1]]
    names = ["reduce_map", "foldingnet.folding1", "foldingnet.folding2", "foldingnet"]
    coarse, fine, seen = run_with_hooks(tiny, xyz, names)
    feat = seen["reduce_map"][0][1]
    f1_in = seen["foldingnet.folding1"][0][0][0]  # [seed 2, feature C]
    assert torch.equal(f1_in[:, :2], folding_grid(3).expand(32, -1, -1))
    assert torch.equal(f1_in[:, 2:], feat.unsqueeze(-1).expand(-1, -1, 9))
    f2_in = seen["foldingnet.folding2"][0][0][0]  # [fd1 3, feature C]
    assert torch.equal(f2_in[:, :3], seen["foldingnet.folding1"][0][1])
    rel = seen["foldingnet"][0][1].view(2, 16, 3, 9)
    want = (rel + coarse[:, :16].unsqueeze(-1)).permute(0, 1, 3, 2).reshape(2, 144, 3)  # index m * S + s
    assert torch.equal(fine[:, :144], want)
    assert torch.equal(fine[0, 1 * 9 + 4], rel[0, 1, :, 4] + coarse[0, 1])


def test_small_variant_forward_backward_is_finite():
    model = build_pointr("pointr_small", seed=0).train()
    rng = np.random.default_rng(1)
    xyz = torch.from_numpy(rng.normal(size=(2, N, 3)).astype(np.float32))
    gt = torch.from_numpy(rng.normal(size=(2, 1024, 3)).astype(np.float32))
    coarse, fine = model(xyz)
    assert coarse.shape == (2, 128, 3) and fine.shape == (2, 4096 + N, 3)
    loss_coarse, loss_fine = model.get_loss((coarse, fine), gt)
    (loss_coarse + loss_fine).backward()
    grads = [p.grad for p in model.parameters() if p.grad is not None]
    assert torch.isfinite(loss_fine) and all(torch.isfinite(g).all() for g in grads)
    assert model.base_model.grouper.layer1[0].weight.grad.abs().sum() > 0  # gradient reaches the grouper


def test_build_pointr_configs(tmp_path):
    for name in ("pointr_pcn", "pointr_shapenet55", "pointr_small"):
        assert model_config(CONFIGS / f"{name}.yaml") == VARIANTS[name]
    official = {"NAME": "PoinTr", "num_pred": 6144, "num_query": 96, "knn_layer": 1, "trans_dim": 384}
    assert model_config(official) == VARIANTS["pointr_shapenet55"]
    assert model_config({"model": official, "total_bs": 96}) == VARIANTS["pointr_shapenet55"]
    assert model_config("pointr_small") == VARIANTS["pointr_small"]


@pytest.mark.parametrize("config,message", [
    ({"NAME": "AdaPoinTr", "num_pred": 1, "num_query": 1, "knn_layer": 1, "trans_dim": 6}, "NAME"),
    ({"NAME": "PoinTr", "num_pred": 6144, "num_query": 96, "trans_dim": 384}, "missing keys \\['knn_layer'\\]"),
    ({"NAME": "PoinTr", "num_pred": 6144, "num_query": 96, "knn_layer": 1, "trans_dim": 384, "x": 1}, "unknown"),
    ({"NAME": "PoinTr", "num_pred": 6144, "num_query": 96, "knn_layer": 1, "trans_dim": 100}, "multiple of 6"),
    ({"NAME": "PoinTr", "num_pred": 10, "num_query": 96, "knn_layer": 1, "trans_dim": 384}, "num_query <= num_pred"),
    ("pointr_huge", "neither a registered"),
])
def test_bad_configs_raise_config_error(config, message):
    with pytest.raises(ConfigError, match=message):
        build_pointr(config)


def test_yaml_without_model_section(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("optimizer: {type: AdamW}\n")
    with pytest.raises(ConfigError, match="no 'model:' section"):
        build_pointr(path)


def test_seeded_build_is_reproducible_and_leaves_global_rng_alone():
    state = torch.random.get_rng_state()
    a, b = build_pointr("pointr_small", seed=3), build_pointr("pointr_small", seed=3)
    assert torch.equal(torch.random.get_rng_state(), state)
    assert all(torch.equal(x, y) for x, y in zip(a.state_dict().values(), b.state_dict().values(), strict=True))
    w = a.base_model.encoder[0].attn.qkv.weight.detach()
    assert abs(float(w.std()) - 0.02) < 0.002  # trunc_normal(std=.02) init of Linear layers
    assert float(a.base_model.encoder[0].merge_map.bias.detach().abs().max()) == 0.0


def test_grouper_neighbour_reuse_equals_direct_knn(xyz):
    """Layer 2's neighbour lists gathered from layer 1's self-kNN equal a direct kNN of the FPS picks."""
    from prednbv.completion.ops import furthest_point_sample, knn_point
    from prednbv.completion.pointr import _rows, dgcnn_knn

    coor = xyz.transpose(1, 2)
    idx = furthest_point_sample(xyz, 128)
    reused = _rows(dgcnn_knn(coor, coor), idx).sort(-1).values
    direct = knn_point(16, xyz, gather_points(xyz, idx), backend="dense").sort(-1).values
    assert torch.equal(reused, direct)


def test_input_fps_reuses_the_grouper_prefix_exactly(tiny, xyz):
    from prednbv.completion.ops import fps, furthest_point_sample

    first_stage = furthest_point_sample(xyz, 512)
    assert torch.equal(tiny.input_fps(xyz, first_stage), fps(xyz, 16))  # greedy: a prefix of the 512 picks
    assert torch.equal(tiny.input_fps(xyz), fps(xyz, 16))
