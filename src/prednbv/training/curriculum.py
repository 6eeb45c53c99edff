"""PoinTr-C's curriculum: growing rotation/translation perturbations, and the input frame it is learned in.

The paper fine-tunes PoinTr through eight (max rotation, max translation) stages, easy to hard, "to relax the
assumption about implicit knowledge of the object's center". :func:`stage_at` maps a fine-tuning step to its stage
(a pure function); :func:`perturb` applies one stage's perturbation to a batch.

What the network sees (the exact choice, see :func:`to_input_frame`)
-----------------------------------------------------------------------
The dataset gives a partial cloud P and the complete cloud G in the object's canonical frame (centred on G's
centroid, unit sphere). PoinTr is trained there (``frame='canonical'``): its input carries the object's centre
implicitly, which a robot never knows. PoinTr-C is trained as Pred-NBV deploys it (``frame='partial'``):

1. rotate P and G together by R about the object's centre (the origin): a random axis, uniform on the sphere,
   and an angle uniform in [0, max_rotation] -- the object turned relative to its canonical frame;
2. normalise both with the *partial* cloud's own centroid c and radius r (max |P - c|), as the Pred-NBV
   completer does at run time: input (R P - c) / r, target (R G - c) / r;
3. translate both by t, uniform in the ball of radius max_translation (units of r): the input's centroid is then
   no longer at the origin either, so the network cannot rely on any fixed relation between the origin, the
   visible part and the object's centre.

Step 2 already removes any translation applied before it (c moves with the cloud), which is why the translation
of the paper's stages is applied after it. Rotation commutes with step 2 (c rotates with P, r is unchanged).
Zero-padded rows (all-zero points from :class:`~prednbv.training.datasets.RandomSamplePoints`) are excluded from
c and r and stay exactly zero, so the FPS padding rule keeps ignoring them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import torch

from prednbv.errors import ConfigError, check_choice

#: The paper's stages: (max rotation in degrees, max translation in normalised units).
PAPER_STAGES: tuple[tuple[float, float], ...] = (
    (25.0, 0.0), (25.0, 0.1), (45.0, 0.1), (45.0, 0.25), (45.0, 0.5), (90.0, 0.5), (180.0, 0.5), (360.0, 0.5))

FRAMES = ("canonical", "partial")


class Stage(NamedTuple):
    """One curriculum stage: its index and its perturbation bounds."""

    index: int
    max_rotation_deg: float
    max_translation: float


@dataclass(frozen=True)
class Curriculum:
    """Stages and how many steps each lasts.

    stages : sequence of (max rotation deg, max translation), easy to hard.
    stage_steps : steps per stage: one int for all stages, or one per stage. After the last stage's steps the last
        stage holds.
    """

    stages: tuple[tuple[float, float], ...] = PAPER_STAGES
    stage_steps: int | tuple[int, ...] = 100

    def __post_init__(self):
        steps = self.steps_per_stage
        if len(steps) != len(self.stages) or min(steps) < 1:
            raise ConfigError(f"need one positive step count per curriculum stage ({len(self.stages)}), got "
                              f"{self.stage_steps}")
        for rot, trans in self.stages:
            if not (0 <= rot <= 360 and trans >= 0):
                raise ConfigError(f"a stage needs 0 <= rotation <= 360 degrees and translation >= 0, "
                                  f"got {(rot, trans)}")

    @property
    def steps_per_stage(self) -> tuple[int, ...]:
        if isinstance(self.stage_steps, int):
            return (self.stage_steps,) * len(self.stages)
        return tuple(int(s) for s in self.stage_steps)

    @property
    def total_steps(self) -> int:
        return sum(self.steps_per_stage)

    def stage_at(self, step: int) -> Stage:
        """The stage of fine-tuning step ``step`` (0-based); see :func:`stage_at`."""
        return stage_at(step, self.stages, self.steps_per_stage)


def stage_at(step: int, stages: Sequence[tuple[float, float]] = PAPER_STAGES,
             steps_per_stage: Sequence[int] | int = 100) -> Stage:
    """Pure step -> stage map: stage k covers steps [sum(steps[:k]), sum(steps[:k+1])); the last stage holds after.

    >>> stage_at(0), stage_at(100).max_translation, stage_at(10**6).max_rotation_deg
    (Stage(index=0, max_rotation_deg=25.0, max_translation=0.0), 0.1, 360.0)
    """
    if isinstance(steps_per_stage, int):
        steps_per_stage = (steps_per_stage,) * len(stages)
    end = 0
    for k, (n, (rot, trans)) in enumerate(zip(steps_per_stage, stages, strict=True)):
        end += n
        if step < end:
            return Stage(k, float(rot), float(trans))
    rot, trans = stages[-1]
    return Stage(len(stages) - 1, float(rot), float(trans))


# ------------------------------------------------------------------------------------------------------------------
# Perturbation
# ------------------------------------------------------------------------------------------------------------------


def axis_angle_matrices(axes: torch.Tensor, angles: torch.Tensor) -> torch.Tensor:
    """Rodrigues: (B, 3) unit axes and (B,) angles in radians -> (B, 3, 3) rotation matrices."""
    x, y, z = axes.unbind(-1)
    zero = torch.zeros_like(x)
    K = torch.stack([zero, -z, y, z, zero, -x, -y, x, zero], dim=-1).reshape(-1, 3, 3)
    s, c = torch.sin(angles)[:, None, None], torch.cos(angles)[:, None, None]
    eye = torch.eye(3, dtype=axes.dtype, device=axes.device).expand_as(K)
    return eye + s * K + (1 - c) * (K @ K)


def random_rotations(batch: int, max_deg: float, generator: torch.Generator, dtype=torch.float32) -> torch.Tensor:
    """(B, 3, 3): axes uniform on the sphere, angles uniform in [0, max_deg] degrees."""
    axes = torch.randn(batch, 3, generator=generator, dtype=torch.float64)
    axes = axes / axes.norm(dim=-1, keepdim=True).clamp_min(1e-12)
    angles = torch.rand(batch, generator=generator, dtype=torch.float64) * math.radians(max_deg)
    return axis_angle_matrices(axes, angles).to(dtype)


def random_translations(batch: int, max_norm: float, generator: torch.Generator, dtype=torch.float32) -> torch.Tensor:
    """(B, 3) uniform in the ball of radius ``max_norm``."""
    d = torch.randn(batch, 3, generator=generator, dtype=torch.float64)
    d = d / d.norm(dim=-1, keepdim=True).clamp_min(1e-12)
    radius = max_norm * torch.rand(batch, 1, generator=generator, dtype=torch.float64) ** (1.0 / 3.0)
    return (d * radius).to(dtype)


def valid_rows(points: torch.Tensor) -> torch.Tensor:
    """(B, N) bool: rows that are not zero padding (the official ``ignore_zeros`` test: coordinate sum != 0)."""
    return points.sum(dim=-1) != 0


class Normalisation(NamedTuple):
    """Per-sample frame change ``x_input = (x_canonical - center) / scale`` (to map predictions back)."""

    center: torch.Tensor
    """(B, 3) in the canonical frame."""
    scale: torch.Tensor
    """(B,) positive."""

    def to_canonical(self, points: torch.Tensor) -> torch.Tensor:
        """(B, K, 3) input-frame points -> canonical frame."""
        return points * self.scale[:, None, None] + self.center[:, None]


def partial_normalisation(partial: torch.Tensor) -> Normalisation:
    """Centroid and max radius of each (B, N, 3) partial cloud over its non-padding rows (the Pred-NBV completer's)."""
    mask = valid_rows(partial).unsqueeze(-1).to(partial.dtype)
    count = mask.sum(dim=1).clamp_min(1.0)
    center = (partial * mask).sum(dim=1) / count
    radius = ((partial - center[:, None]).norm(dim=-1) * mask[..., 0]).amax(dim=1)
    return Normalisation(center, torch.where(radius > 0, radius, torch.ones_like(radius)))


class Perturbed(NamedTuple):
    """A batch in the network's input frame.

    partial : (B, N, 3) network input (padding rows still zero).
    gt : (B, G, 3) target in the same frame.
    norm : the normalisation, to map predictions back to the canonical frame (identity for ``'canonical'``).
    """

    partial: torch.Tensor
    gt: torch.Tensor
    norm: Normalisation


def perturb(partial: torch.Tensor, gt: torch.Tensor, max_rotation_deg: float, max_translation: float,
            generator: torch.Generator, frame: str = "partial") -> Perturbed:
    """Apply one stage's perturbation and move the batch to the network's input frame (see the module notes).

    Parameters
    ----------
    partial : (B, N, 3) float32, canonical frame, zero rows are padding
    gt : (B, G, 3) float32, canonical frame
    max_rotation_deg, max_translation : the stage's bounds
    generator : torch.Generator (CPU) drawing the rotations and translations
    frame : {'partial', 'canonical'}
        'partial' normalises by the partial cloud's own centroid and radius before translating (PoinTr-C);
        'canonical' keeps the canonical frame: rotate about the object's centre, then translate (the paper's
        perturbed test input for a model that expects the canonical frame).

    Returns
    -------
    Perturbed
    """
    check_choice("input frame", frame, FRAMES)
    bsz = partial.shape[0]
    mask = valid_rows(partial).unsqueeze(-1)
    rot = random_rotations(bsz, max_rotation_deg, generator).to(partial.device, partial.dtype)
    shift = random_translations(bsz, max_translation, generator).to(partial.device, partial.dtype)
    p, g = partial @ rot.transpose(1, 2), gt @ rot.transpose(1, 2)
    if frame == "partial":
        norm = partial_normalisation(p)
    else:
        norm = Normalisation(torch.zeros_like(shift), torch.ones(bsz, dtype=partial.dtype, device=partial.device))
    p = (p - norm.center[:, None]) / norm.scale[:, None, None] + shift[:, None]
    g = (g - norm.center[:, None]) / norm.scale[:, None, None] + shift[:, None]
    # input = (x - c) / r + t, so x = input * r + (c - t r): the rotated canonical frame the metrics use
    norm = Normalisation(norm.center - shift * norm.scale[:, None], norm.scale)
    return Perturbed(torch.where(mask, p, torch.zeros_like(p)), g, norm)


def to_input_frame(partial: torch.Tensor, gt: torch.Tensor, frame: str) -> Perturbed:
    """No perturbation, only the frame change (:func:`perturb` with zero bounds; draws nothing)."""
    check_choice("input frame", frame, FRAMES)
    if frame == "canonical":
        one = torch.ones(partial.shape[0], dtype=partial.dtype, device=partial.device)
        return Perturbed(partial, gt, Normalisation(torch.zeros_like(partial[:, 0]), one))
    norm = partial_normalisation(partial)
    p = (partial - norm.center[:, None]) / norm.scale[:, None, None]
    g = (gt - norm.center[:, None]) / norm.scale[:, None, None]
    return Perturbed(torch.where(valid_rows(partial).unsqueeze(-1), p, torch.zeros_like(p)), g, norm)
