"""PoinTr (Yu et al., ICCV 2021) in plain PyTorch, state-dict compatible with the official implementation.

References
----------
- X. Yu, Y. Rao, Z. Wang, Z. Liu, J. Lu, J. Zhou, "PoinTr: Diverse Point Cloud Completion with Geometry-Aware
  Transformers", ICCV 2021.
- The official code (github yuxumin/PoinTr), described layer by layer in ``shared/reference/pointr-spec.md``; this file
  is written from that description. Module names and registration order reproduce the official state-dict keys
  (408 entries), so official checkpoints load strictly.

Layout (timm style): blocks, the ``PCTransformer``, the ``Fold`` head, the ``PoinTr`` model, weight init, the
checkpoint filter, registered size variants and :func:`build_pointr`.

The forward is split into named stages (``grouper``, ``encoder``, ``query``, ``decoder``, ``fold``), each a method
and each labelled with ``torch.profiler.record_function("pointr.<stage>")`` so benchmarks can time them.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from typing import Any, NamedTuple

import torch
from torch import nn
from torch.profiler import record_function

from prednbv.completion.ops import (
    fps,
    furthest_point_sample,
    gather_operation,
    gather_points,
    get_knn_index,
    knn_point,
)
from prednbv.errors import ConfigError, InvalidPointCloud

__all__ = [
    "PoinTr",
    "PCTransformer",
    "DGCNNGrouper",
    "Fold",
    "Block",
    "DecoderBlock",
    "build_pointr",
    "checkpoint_filter_fn",
    "count_parameters",
    "model_config",
    "register_variant",
    "VARIANTS",
]

DGCNN_K = 16
NUM_HEADS = 6
MLP_RATIO = 2.0
DEPTH = (6, 8)
LEAKY = 0.2


# ----------------------------------------------------------------------------------------------------------------
# Blocks
# ----------------------------------------------------------------------------------------------------------------


class Mlp(nn.Module):
    """Two-layer MLP with exact (erf) GELU: (..., C) -> (..., C)."""

    def __init__(self, in_features: int, hidden_features: int):
        super().__init__()
        self.fc1 = nn.Linear(in_features, hidden_features)
        self.act = nn.GELU()
        self.fc2 = nn.Linear(hidden_features, in_features)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.fc2(self.act(self.fc1(x)))


def _split_heads(x: torch.Tensor, num_heads: int) -> torch.Tensor:
    """(B, N, C) -> (B, h, N, C/h)."""
    bsz, n, c = x.shape
    return x.reshape(bsz, n, num_heads, c // num_heads).permute(0, 2, 1, 3)


def _attend(q: torch.Tensor, k: torch.Tensor, v: torch.Tensor, scale: float) -> torch.Tensor:
    """softmax(q kᵀ · scale) v on (B, h, N, d) heads, merged back to (B, N, h·d)."""
    attn = (q @ k.transpose(-2, -1)) * scale
    out = attn.softmax(dim=-1) @ v
    return out.transpose(1, 2).reshape(q.shape[0], q.shape[2], -1)


class Attention(nn.Module):
    """Multi-head self-attention; ``qkv.weight`` rows are [q; k; v], head-major within each block."""

    def __init__(self, dim: int, num_heads: int = NUM_HEADS):
        super().__init__()
        self.num_heads = num_heads
        self.scale = (dim // num_heads) ** -0.5
        self.qkv = nn.Linear(dim, dim * 3, bias=False)
        self.proj = nn.Linear(dim, dim)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        bsz, n, c = x.shape
        qkv = self.qkv(x).reshape(bsz, n, 3, self.num_heads, c // self.num_heads).permute(2, 0, 3, 1, 4)
        return self.proj(_attend(qkv[0], qkv[1], qkv[2], self.scale))


class CrossAttention(nn.Module):
    """Multi-head cross-attention of queries (B, Nq, C) on memory (B, Nk, C); keys and values both from memory."""

    def __init__(self, dim: int, out_dim: int, num_heads: int = NUM_HEADS):
        super().__init__()
        self.num_heads = num_heads
        self.scale = (out_dim // num_heads) ** -0.5
        self.q_map = nn.Linear(dim, out_dim, bias=False)
        self.k_map = nn.Linear(dim, out_dim, bias=False)
        self.v_map = nn.Linear(dim, out_dim, bias=False)
        self.proj = nn.Linear(out_dim, out_dim)

    def forward(self, q: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
        h = self.num_heads
        out = _attend(_split_heads(self.q_map(q), h), _split_heads(self.k_map(v), h),
                      _split_heads(self.v_map(v), h), self.scale)
        return self.proj(out)


def knn_graph_feature(x: torch.Tensor, knn_index: torch.Tensor, x_q: torch.Tensor | None = None) -> torch.Tensor:
    """Edge features of the geometry-aware blocks.

    Parameters
    ----------
    x : (B, Nk, C) tensor
        Reference features.
    knn_index : (B * k * Nq,) int64 tensor
        From :func:`~prednbv.completion.ops.get_knn_index`.
    x_q : (B, Nq, C) tensor, optional
        Query features; ``x`` when omitted.

    Returns
    -------
    (B, k, Nq, 2C) tensor, channel order ``[neighbour - query, query]``.
    """
    x_q = x if x_q is None else x_q
    bsz, num_q, c = x_q.shape
    k = knn_index.numel() // (bsz * num_q)
    feature = x.reshape(-1, c)[knn_index].view(bsz, k, num_q, c)
    x_q = x_q.unsqueeze(1).expand(-1, k, -1, -1)
    return torch.cat([feature - x_q, x_q], dim=-1)


def _geometry_branch(knn_map: nn.Module, merge_map: nn.Module, attn_out: torch.Tensor,
                     edge: torch.Tensor) -> torch.Tensor:
    """merge_map([attention output, max_k knn_map(edge features)])."""
    local = knn_map(edge).max(dim=1)[0]
    return merge_map(torch.cat([attn_out, local], dim=-1))


def _knn_mlp(dim: int) -> nn.Sequential:
    return nn.Sequential(nn.Linear(dim * 2, dim), nn.LeakyReLU(negative_slope=LEAKY))


class Block(nn.Module):
    """Encoder block: self-attention (+ geometry branch when given a kNN index), then MLP, pre-norm residuals.

    Every block owns ``knn_map``/``merge_map``; only blocks called with a kNN index (the first ``knn_layer``) use them.
    """

    def __init__(self, dim: int, num_heads: int = NUM_HEADS, mlp_ratio: float = MLP_RATIO):
        super().__init__()
        self.norm1 = nn.LayerNorm(dim)
        self.attn = Attention(dim, num_heads)
        self.norm2 = nn.LayerNorm(dim)
        self.knn_map = _knn_mlp(dim)
        self.merge_map = nn.Linear(dim * 2, dim)
        self.mlp = Mlp(dim, int(dim * mlp_ratio))

    def forward(self, x: torch.Tensor, knn_index: torch.Tensor | None = None) -> torch.Tensor:
        """x : (B, N, C) -> (B, N, C)."""
        nx = self.norm1(x)
        x1 = self.attn(nx)
        if knn_index is not None:
            x1 = _geometry_branch(self.knn_map, self.merge_map, x1, knn_graph_feature(nx, knn_index))
        x = x + x1
        return x + self.mlp(self.norm2(x))


class DecoderBlock(nn.Module):
    """Decoder block: self-attention on queries, cross-attention on the encoder memory, MLP.

    The geometry branches (``knn_map``/``merge_map`` on the queries, ``knn_map_cross``/``merge_map_cross`` across)
    apply only when kNN indices are given.
    """

    def __init__(self, dim: int, num_heads: int = NUM_HEADS, mlp_ratio: float = MLP_RATIO):
        super().__init__()
        self.norm1 = nn.LayerNorm(dim)
        self.self_attn = Attention(dim, num_heads)
        self.norm_q = nn.LayerNorm(dim)
        self.norm_v = nn.LayerNorm(dim)
        self.attn = CrossAttention(dim, dim, num_heads)
        self.norm2 = nn.LayerNorm(dim)
        self.mlp = Mlp(dim, int(dim * mlp_ratio))
        self.knn_map = _knn_mlp(dim)
        self.merge_map = nn.Linear(dim * 2, dim)
        self.knn_map_cross = _knn_mlp(dim)
        self.merge_map_cross = nn.Linear(dim * 2, dim)

    def forward(self, q: torch.Tensor, v: torch.Tensor, self_knn_index: torch.Tensor | None = None,
                cross_knn_index: torch.Tensor | None = None) -> torch.Tensor:
        """q : (B, M, C) queries, v : (B, N, C) memory -> (B, M, C)."""
        nq = self.norm1(q)
        q1 = self.self_attn(nq)
        if self_knn_index is not None:
            q1 = _geometry_branch(self.knn_map, self.merge_map, q1, knn_graph_feature(nq, self_knn_index))
        q = q + q1
        nq = self.norm_q(q)
        nv = self.norm_v(v)
        q2 = self.attn(nq, nv)
        if cross_knn_index is not None:
            edge = knn_graph_feature(nv, cross_knn_index, nq)
            q2 = _geometry_branch(self.knn_map_cross, self.merge_map_cross, q2, edge)
        q = q + q2
        return q + self.mlp(self.norm2(q))


def dgcnn_knn(coor_q: torch.Tensor, coor_k: torch.Tensor, k: int = DGCNN_K) -> torch.Tensor:
    """Neighbour lists of the grouper: (B, 3, Nq) queries, (B, 3, Nk) references -> (B, Nq, k) indices into Nk."""
    with torch.no_grad():
        return knn_point(k, coor_k.transpose(1, 2), coor_q.transpose(1, 2))


def dgcnn_graph_feature(x_q: torch.Tensor, x_k: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
    """DGCNN edge features of queries against references (channel first).

    Parameters
    ----------
    x_q : (B, C, Nq) tensor
        Query features.
    x_k : (B, C, Nk) tensor
        Reference features.
    idx : (B, Nq, k) int64 tensor
        Neighbours of each query among the references, from :func:`dgcnn_knn`.

    Returns
    -------
    (B, 2C, Nq, k) tensor, channel order ``[neighbour - query, query]``.
    """
    bsz, c, num_q = x_q.shape
    k = idx.shape[-1]
    flat = (idx + torch.arange(bsz, device=idx.device).view(-1, 1, 1) * x_k.shape[2]).reshape(-1)
    feature = x_k.transpose(1, 2).reshape(-1, c)[flat].view(bsz, num_q, k, c).permute(0, 3, 1, 2)
    x_q = x_q.unsqueeze(-1).expand(-1, -1, -1, k)
    return torch.cat([feature - x_q, x_q], dim=1)


def _edge_conv(c_in: int, c_out: int) -> nn.Sequential:
    return nn.Sequential(nn.Conv2d(c_in, c_out, kernel_size=1, bias=False), nn.GroupNorm(4, c_out),
                         nn.LeakyReLU(negative_slope=LEAKY))


def fps_downsample(coor: torch.Tensor, x: torch.Tensor, num: int
                   ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """FPS the channel-first coordinates (B, 3, N), carrying features (B, C, N).

    Returns (B, 3, num) coordinates, (B, C, num) features and the (B, num) picked indices.
    """
    idx = furthest_point_sample(coor.transpose(1, 2), num)
    new = gather_operation(torch.cat([coor, x], dim=1), idx)
    return new[:, :3], new[:, 3:], idx


def _rows(neighbours: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
    """Neighbour lists (B, N, k) of the points idx (B, m) -> (B, m, k)."""
    return torch.gather(neighbours, 1, idx.unsqueeze(-1).expand(-1, -1, neighbours.shape[-1]))


class DGCNNGrouper(nn.Module):
    """Point proxies: DGCNN edge convolutions with two FPS stages, N -> 512 -> 128 centres.

    Input (B, 3, N), N >= 512; output coordinates (B, 3, 128) and features (B, 128, 128).
    """

    def __init__(self, centres: tuple[int, int] = (512, 128)):
        super().__init__()
        self.centres = centres
        self.input_trans = nn.Conv1d(3, 8, 1)
        self.layer1 = _edge_conv(16, 32)
        self.layer2 = _edge_conv(64, 64)
        self.layer3 = _edge_conv(128, 64)
        self.layer4 = _edge_conv(128, 128)

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """x (B, 3, N) -> centres (B, 3, 128), features (B, 128, 128)."""
        coor, f, _ = self.forward_with_index(x)
        return coor, f

    def forward_with_index(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """As :meth:`forward`, also returning the (B, 512) FPS indices of the first stage into the N inputs.

        The FPS-picked queries of layers 2 and 4 are points of the previous level, so their neighbour lists are
        rows of that level's self-kNN (the same distances, hence the same sets) and are gathered, not recomputed.
        """
        coor = x
        f = self.input_trans(x)
        nbr = dgcnn_knn(coor, coor)
        f = self.layer1(dgcnn_graph_feature(f, f, nbr)).max(dim=-1)[0]
        coor_q, f_q, first_idx = fps_downsample(coor, f, self.centres[0])
        f = self.layer2(dgcnn_graph_feature(f_q, f, _rows(nbr, first_idx))).max(dim=-1)[0]
        coor = coor_q
        nbr = dgcnn_knn(coor, coor)
        f = self.layer3(dgcnn_graph_feature(f, f, nbr)).max(dim=-1)[0]
        coor_q, f_q, idx = fps_downsample(coor, f, self.centres[1])
        f = self.layer4(dgcnn_graph_feature(f_q, f, _rows(nbr, idx))).max(dim=-1)[0]
        return coor_q, f, first_idx


# ----------------------------------------------------------------------------------------------------------------
# PCTransformer
# ----------------------------------------------------------------------------------------------------------------


def _conv_bn_mlp(c_in: int, c_hidden: int, c_out: int) -> nn.Sequential:
    """Conv1d, BN1d, LeakyReLU(0.2), Conv1d: state-dict indices 0, 1, 3."""
    return nn.Sequential(nn.Conv1d(c_in, c_hidden, 1), nn.BatchNorm1d(c_hidden),
                         nn.LeakyReLU(negative_slope=LEAKY), nn.Conv1d(c_hidden, c_out, 1))


class PCTransformer(nn.Module):
    """Geometry-aware transformer encoder-decoder with the query generator.

    Parameters
    ----------
    embed_dim : int
        C, a multiple of the 6 heads.
    num_query : int
        M, number of queries (and coarse points).
    knn_layer : int
        Number of leading encoder and decoder blocks that use the geometry (kNN) branch.
    depth : (int, int)
        Encoder and decoder depths.
    """

    def __init__(self, embed_dim: int = 384, num_query: int = 224, knn_layer: int = 1,
                 depth: tuple[int, int] = DEPTH, num_heads: int = NUM_HEADS, mlp_ratio: float = MLP_RATIO):
        super().__init__()
        self.embed_dim = embed_dim
        self.num_query = num_query
        self.knn_layer = knn_layer
        self.grouper = DGCNNGrouper()
        self.pos_embed = _conv_bn_mlp(3, 128, embed_dim)
        self.input_proj = _conv_bn_mlp(128, embed_dim, embed_dim)
        self.encoder = nn.ModuleList([Block(embed_dim, num_heads, mlp_ratio) for _ in range(depth[0])])
        self.increase_dim = _conv_bn_mlp(embed_dim, 1024, 1024)
        self.coarse_pred = nn.Sequential(nn.Linear(1024, 1024), nn.ReLU(inplace=True), nn.Linear(1024, 3 * num_query))
        self.mlp_query = nn.Sequential(
            nn.Conv1d(1024 + 3, 1024, 1), nn.LeakyReLU(negative_slope=LEAKY),
            nn.Conv1d(1024, 1024, 1), nn.LeakyReLU(negative_slope=LEAKY),
            nn.Conv1d(1024, embed_dim, 1))
        self.decoder = nn.ModuleList([DecoderBlock(embed_dim, num_heads, mlp_ratio) for _ in range(depth[1])])
        self.apply(init_weights)

    def forward_grouper(self, xyz: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """(B, N, 3) -> proxy coordinates (B, 3, 128), features (B, 128, 128), first-stage FPS indices (B, 512)."""
        with record_function("pointr.grouper"):
            return self.grouper.forward_with_index(xyz.transpose(1, 2).contiguous())

    def forward_encoder(self, coor: torch.Tensor, f: torch.Tensor) -> torch.Tensor:
        """Proxies -> encoder memory (B, 128, C); ``pos`` is added at every block input."""
        with record_function("pointr.encoder"):
            knn_index = get_knn_index(coor)
            pos = self.pos_embed(coor).transpose(1, 2)
            x = self.input_proj(f).transpose(1, 2)
            for i, blk in enumerate(self.encoder):
                x = blk(x + pos, knn_index) if i < self.knn_layer else blk(x + pos)
            return x

    def forward_query(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Memory (B, 128, C) -> queries (B, M, C) and coarse points (B, M, 3)."""
        with record_function("pointr.query"):
            bsz = x.shape[0]
            g = self.increase_dim(x.transpose(1, 2)).max(dim=-1)[0]  # (B, 1024)
            coarse = self.coarse_pred(g).reshape(bsz, -1, 3)
            qf = torch.cat([g.unsqueeze(1).expand(-1, self.num_query, -1), coarse], dim=-1)
            return self.mlp_query(qf.transpose(1, 2)).transpose(1, 2), coarse

    def forward_decoder(self, q: torch.Tensor, x: torch.Tensor, coarse: torch.Tensor,
                        coor: torch.Tensor) -> torch.Tensor:
        """Queries (B, M, C) attend to memory x (B, 128, C, no pos) -> (B, M, C)."""
        with record_function("pointr.decoder"):
            coarse_t = coarse.transpose(1, 2).contiguous()
            self_index = get_knn_index(coarse_t)
            cross_index = get_knn_index(coarse_t, coor)
            for i, blk in enumerate(self.decoder):
                q = blk(q, x, self_index, cross_index) if i < self.knn_layer else blk(q, x)
            return q

    def forward(self, xyz: torch.Tensor, return_fps_index: bool = False):
        """xyz (B, N, 3) -> queries (B, M, C), coarse points (B, M, 3) [, first-stage FPS indices (B, 512)]."""
        coor, f, fps_idx = self.forward_grouper(xyz)
        x = self.forward_encoder(coor, f)
        q, coarse = self.forward_query(x)
        q = self.forward_decoder(q, x, coarse, coor)
        return (q, coarse, fps_idx) if return_fps_index else (q, coarse)


# ----------------------------------------------------------------------------------------------------------------
# Folding head
# ----------------------------------------------------------------------------------------------------------------


def folding_grid(step: int, device: torch.device | None = None, dtype: torch.dtype = torch.float32) -> torch.Tensor:
    """The 2D folding seed (2, step²): row 0 varies fastest (= linspace[s % step]), row 1 = linspace[s // step]."""
    lin = torch.linspace(-1.0, 1.0, step, device=device, dtype=dtype)
    a = lin.view(1, step).expand(step, step).reshape(1, -1)
    b = lin.view(step, 1).expand(step, step).reshape(1, -1)
    return torch.cat([a, b], dim=0)


def _folding_mlp(c_in: int, hidden_dim: int) -> nn.Sequential:
    """Conv-BN-ReLU ×2, Conv to 3: state-dict indices 0, 1, 3, 4, 6."""
    return nn.Sequential(
        nn.Conv1d(c_in, hidden_dim, 1), nn.BatchNorm1d(hidden_dim), nn.ReLU(inplace=True),
        nn.Conv1d(hidden_dim, hidden_dim // 2, 1), nn.BatchNorm1d(hidden_dim // 2), nn.ReLU(inplace=True),
        nn.Conv1d(hidden_dim // 2, 3, 1))


class Fold(nn.Module):
    """Two-stage FoldingNet head: a feature (bs, C) -> relative offsets (bs, 3, step²).

    The seed grid is not a buffer (it is not in the official state dict); it is made on the input's device.
    """

    def __init__(self, in_channel: int, step: int, hidden_dim: int = 256):
        super().__init__()
        self.in_channel = in_channel
        self.step = step
        self.folding1 = _folding_mlp(in_channel + 2, hidden_dim)
        self.folding2 = _folding_mlp(in_channel + 3, hidden_dim)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        num_seed = self.step * self.step
        bs = x.shape[0]
        features = x.view(bs, self.in_channel, 1).expand(bs, self.in_channel, num_seed)
        seed = folding_grid(self.step, x.device, x.dtype).unsqueeze(0).expand(bs, -1, -1)
        fd1 = self.folding1(torch.cat([seed, features], dim=1))
        return self.folding2(torch.cat([fd1, features], dim=1))


# ----------------------------------------------------------------------------------------------------------------
# PoinTr
# ----------------------------------------------------------------------------------------------------------------


def fold_step_for(num_pred: int, num_query: int) -> int:
    """The official ``fold_step = int(sqrt(num_pred // num_query) + 0.5)``."""
    return int(math.pow(num_pred // num_query, 0.5) + 0.5)


class PoinTr(nn.Module):
    """PoinTr point-cloud completion.

    Parameters
    ----------
    trans_dim : int
        Transformer width C (a multiple of 6 heads).
    num_query : int
        M, number of queries and of predicted coarse points.
    num_pred : int
        Target number of predicted fine points; the model predicts ``M * fold_step²`` with
        ``fold_step = round(sqrt(num_pred // M))`` (equal to num_pred when the ratio is a perfect square).
    knn_layer : int
        Number of leading encoder/decoder blocks with the geometry branch.

    Notes
    -----
    ``forward(xyz)`` takes (B, N, 3) float32 with N >= 512 and returns ``(coarse, fine)``:
    ``coarse`` (B, 2M, 3) = [predicted coarse points, fps(xyz, M)] and ``fine`` (B, M·S + N, 3) =
    [folded points (index m·S + s), xyz] -- the raw input, zero padding included.
    """

    def __init__(self, trans_dim: int = 384, num_query: int = 224, num_pred: int = 14336, knn_layer: int = 1):
        super().__init__()
        _validate_kwargs(trans_dim, num_query, num_pred, knn_layer)
        self.trans_dim = trans_dim
        self.num_query = num_query
        self.num_pred = num_pred
        self.knn_layer = knn_layer
        self.fold_step = fold_step_for(num_pred, num_query)
        self.base_model = PCTransformer(trans_dim, num_query, knn_layer)
        self.foldingnet = Fold(trans_dim, step=self.fold_step, hidden_dim=256)
        self.increase_dim = _conv_bn_mlp(trans_dim, 1024, 1024)
        self.reduce_map = nn.Linear(trans_dim + 1027, trans_dim)

    @property
    def num_fine(self) -> int:
        """Number of folded fine points M·S (the fine output has N more: the input)."""
        return self.num_query * self.fold_step**2

    @property
    def config(self) -> dict[str, Any]:
        """The official YAML ``model:`` section that rebuilds this model with :func:`build_pointr`."""
        return {"NAME": "PoinTr", "num_pred": self.num_pred, "num_query": self.num_query,
                "knn_layer": self.knn_layer, "trans_dim": self.trans_dim}

    def forward_fold(self, q: torch.Tensor, coarse: torch.Tensor) -> torch.Tensor:
        """Queries (B, M, C) and coarse (B, M, 3) -> folded fine points (B, M·S, 3), point index m·S + s."""
        with record_function("pointr.fold"):
            bsz, m, _ = q.shape
            g = self.increase_dim(q.transpose(1, 2)).transpose(1, 2).max(dim=1)[0]  # (B, 1024)
            f = torch.cat([g.unsqueeze(1).expand(-1, m, -1), q, coarse], dim=-1)  # [global, q, xyz]
            f = self.reduce_map(f.reshape(bsz * m, -1))
            rel = self.foldingnet(f).reshape(bsz, m, 3, -1)
            return (rel + coarse.unsqueeze(-1)).transpose(2, 3).reshape(bsz, -1, 3)

    def forward(self, xyz: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """xyz (B, N, 3) float32, N >= 512 -> coarse (B, 2M, 3), fine (B, M·S + N, 3); see the class notes."""
        if xyz.dim() != 3 or xyz.shape[-1] != 3 or xyz.shape[1] < self.base_model.grouper.centres[0]:
            raise InvalidPointCloud(f"PoinTr input must be (B, N, 3) with N >= {self.base_model.grouper.centres[0]}, "
                                    f"got {tuple(xyz.shape)}")
        q, coarse, fps_idx = self.base_model(xyz, return_fps_index=True)
        fine = self.forward_fold(q, coarse)
        with record_function("pointr.output"):
            coarse_out = torch.cat([coarse, self.input_fps(xyz, fps_idx)], dim=1).contiguous()
            fine_out = torch.cat([fine, xyz], dim=1).contiguous()
        return coarse_out, fine_out

    def input_fps(self, xyz: torch.Tensor, grouper_fps_idx: torch.Tensor | None = None) -> torch.Tensor:
        """fps(xyz, M) (B, M, 3). FPS is greedy, so its first M picks of 512 are fps(xyz, M): reused when M <= 512."""
        if grouper_fps_idx is not None and self.num_query <= grouper_fps_idx.shape[1]:
            return gather_points(xyz, grouper_fps_idx[:, : self.num_query])
        return fps(xyz, self.num_query)

    def get_loss(self, ret: tuple[torch.Tensor, torch.Tensor], gt: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The official training loss: (Chamfer-ℓ1(coarse, gt), Chamfer-ℓ1(fine, gt)); backpropagate their sum."""
        from prednbv.completion.losses import chamfer_l1

        return chamfer_l1(ret[0], gt), chamfer_l1(ret[1], gt)


# ----------------------------------------------------------------------------------------------------------------
# Weight init
# ----------------------------------------------------------------------------------------------------------------


def init_weights(m: nn.Module) -> None:
    """The official ``PCTransformer._init_weights`` (applied to ``base_model`` only).

    Linear: truncated normal std 0.02, bias 0. LayerNorm and BatchNorm1d: weight 1, bias 0. Conv1d: Xavier normal
    weight (gain 1), default bias. Conv2d and GroupNorm keep PyTorch defaults.
    """
    if isinstance(m, nn.Linear):
        nn.init.trunc_normal_(m.weight, std=0.02)
        if m.bias is not None:
            nn.init.constant_(m.bias, 0)
    elif isinstance(m, (nn.LayerNorm, nn.BatchNorm1d)):
        nn.init.constant_(m.bias, 0)
        nn.init.constant_(m.weight, 1.0)
    elif isinstance(m, nn.Conv1d):
        nn.init.xavier_normal_(m.weight, gain=1)


# ----------------------------------------------------------------------------------------------------------------
# Checkpoint filter
# ----------------------------------------------------------------------------------------------------------------


def checkpoint_filter_fn(state_dict: Mapping[str, Any], model: nn.Module | None = None) -> dict[str, torch.Tensor]:
    """Turn an official checkpoint (or state dict) into a state dict for :class:`PoinTr`.

    Unwraps ``base_model`` (the official runner's key) or ``model``, and strips a leading ``module.``
    (``nn.DataParallel`` saves). ``model`` is accepted for timm compatibility and unused: the official keys need no
    renaming.

    Parameters
    ----------
    state_dict : mapping
        A whole checkpoint dict or a bare state dict.

    Returns
    -------
    dict[str, torch.Tensor]
    """
    for key in ("base_model", "model"):
        if key in state_dict and isinstance(state_dict[key], Mapping):
            state_dict = state_dict[key]
            break
    prefix = "module."
    return {(k[len(prefix):] if k.startswith(prefix) else k): v for k, v in state_dict.items()}


class ParameterCount(NamedTuple):
    """Parameter counts of a PoinTr.

    Attributes
    ----------
    total : int
        All parameters (as in the state dict, buffers excluded).
    used : int
        Parameters that take part in the forward: total minus the knn/merge maps of blocks >= knn_layer.
    """

    total: int
    used: int


def count_parameters(model: PoinTr) -> ParameterCount:
    """Total and used parameter counts (official ShapeNet-55: 42,104,454 total, 30,883,206 used)."""
    total = sum(p.numel() for p in model.parameters())
    unused_names = ("knn_map", "merge_map", "knn_map_cross", "merge_map_cross")
    blocks = list(model.base_model.encoder)[model.knn_layer:] + list(model.base_model.decoder)[model.knn_layer:]
    unused = sum(p.numel() for blk in blocks for name in unused_names if hasattr(blk, name)
                 for p in getattr(blk, name).parameters())
    return ParameterCount(total, total - unused)


# ----------------------------------------------------------------------------------------------------------------
# Variants and builder
# ----------------------------------------------------------------------------------------------------------------

def _validate_kwargs(trans_dim: int, num_query: int, num_pred: int, knn_layer: int) -> None:
    values = {"trans_dim": trans_dim, "num_query": num_query, "num_pred": num_pred, "knn_layer": knn_layer}
    for key, val in values.items():
        if isinstance(val, bool) or not isinstance(val, int):
            raise ConfigError(f"PoinTr {key} must be an integer, got {val!r}")
    if trans_dim <= 0 or trans_dim % NUM_HEADS:
        raise ConfigError(f"PoinTr trans_dim must be a positive multiple of {NUM_HEADS} heads, got {trans_dim}")
    if num_query <= 0 or num_pred < num_query:
        raise ConfigError(f"PoinTr needs 0 < num_query <= num_pred, got num_query={num_query}, num_pred={num_pred}")
    if not 0 <= knn_layer <= min(DEPTH):
        raise ConfigError(f"PoinTr knn_layer must be in 0..{min(DEPTH)}, got {knn_layer}")


#: Registered size variants: name -> PoinTr constructor kwargs.
VARIANTS: dict[str, dict[str, int]] = {}


def register_variant(name: str, **kwargs: int) -> None:
    """Register a size variant as constructor kwargs of :class:`PoinTr`."""
    _validate_kwargs(**kwargs)
    VARIANTS[name] = dict(kwargs)


register_variant("pointr_pcn", trans_dim=384, num_query=224, num_pred=14336, knn_layer=1)
register_variant("pointr_shapenet55", trans_dim=384, num_query=96, num_pred=6144, knn_layer=1)
# CPU variant: the same classes and depths, narrower transformer (C=192, 32 per head), 64 queries, fold_step 8.
register_variant("pointr_small", trans_dim=192, num_query=64, num_pred=4096, knn_layer=1)
# The shipped CPU model (PoinTr-C): C = 96 (16 per head), 64 queries folded 8x8 -> 4096 fine points; 8.2 M
# parameters, 16 MB in fp16 (pointr_small has 15.2 M: 30 MB in fp16).
register_variant("pointr_c_small", trans_dim=96, num_query=64, num_pred=4096, knn_layer=1)
# Tests: C = 24 (4 per head), 16 queries folded 4x4 -> 256 fine points.
register_variant("pointr_tiny", trans_dim=24, num_query=16, num_pred=256, knn_layer=1)

_OFFICIAL_KEYS = ("NAME", "num_pred", "num_query", "knn_layer", "trans_dim")


def model_config(config: str | os.PathLike | Mapping[str, Any]) -> dict[str, int]:
    """Resolve a config to PoinTr constructor kwargs.

    Parameters
    ----------
    config : str, path or mapping
        A registered variant name (``pointr_pcn``, ``pointr_shapenet55``, ``pointr_small``, ...); a path to an official
        YAML config (its ``model:`` section is used); or a mapping with the official model keys
        ``NAME`` (must be ``PoinTr``), ``num_pred``, ``num_query``, ``knn_layer``, ``trans_dim`` (a whole config with a
        ``model`` section is accepted too).

    Returns
    -------
    dict
        ``{trans_dim, num_query, num_pred, knn_layer}``.

    Raises
    ------
    ConfigError
        Unknown name or NAME, missing or unknown keys, invalid values, unreadable file.
    """
    if isinstance(config, (str, os.PathLike)):
        if str(config) in VARIANTS:
            return dict(VARIANTS[str(config)])
        return model_config(_read_yaml(config))
    if not isinstance(config, Mapping):
        raise ConfigError(f"a PoinTr config must be a variant name, a YAML path or a mapping, got {type(config)}")
    if "model" in config and isinstance(config["model"], Mapping):
        config = config["model"]
    name = config.get("NAME")
    if name != "PoinTr":
        raise ConfigError(f"model NAME must be 'PoinTr' (the only model implemented), got {name!r}")
    missing = [k for k in _OFFICIAL_KEYS if k not in config]
    unknown = sorted(set(config) - set(_OFFICIAL_KEYS))
    if missing or unknown:
        raise ConfigError(f"PoinTr model config: missing keys {missing}, unknown keys {unknown}; "
                          f"expected exactly {list(_OFFICIAL_KEYS)}")
    kwargs = {k: config[k] for k in _OFFICIAL_KEYS[1:]}
    _validate_kwargs(**kwargs)
    return kwargs


def _read_yaml(path: str | os.PathLike) -> Mapping[str, Any]:
    import yaml

    if not os.path.isfile(path):
        raise ConfigError(f"{str(path)!r} is neither a registered PoinTr variant ({', '.join(sorted(VARIANTS))}) "
                          "nor an existing YAML file")
    try:
        with open(path, encoding="utf-8") as fh:
            data = yaml.safe_load(fh)
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise ConfigError(f"cannot read PoinTr config {str(path)!r}: {exc}") from exc
    if not isinstance(data, Mapping) or not isinstance(data.get("model"), Mapping):
        raise ConfigError(f"PoinTr config {str(path)!r} has no 'model:' section")
    return data


def build_pointr(config: str | os.PathLike | Mapping[str, Any] = "pointr_pcn", seed: int | None = None) -> PoinTr:
    """Build a freshly initialised PoinTr (train mode).

    Parameters
    ----------
    config : str, path or mapping
        See :func:`model_config`.
    seed : int, optional
        Seed of the weight init; when given, the init runs in a forked torch RNG so the global state is untouched.

    Returns
    -------
    PoinTr
    """
    kwargs = model_config(config)
    if seed is None:
        return PoinTr(**kwargs)
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        return PoinTr(**kwargs)
