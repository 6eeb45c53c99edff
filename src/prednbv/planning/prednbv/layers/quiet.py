"""The patient stop: a capture is quiet when it adds under the ratio rule's share of points or little new surface,
and the episode stops only after several quiet captures in a row."""

from __future__ import annotations

from typing import NamedTuple

from prednbv.observation import new_surface
from prednbv.planning.prednbv.options import QuietOptions


class QuietVerdict(NamedTuple):
    """What the capture just taken says."""

    reason: str
    """Why it was quiet ('' if it was not)."""
    run: int
    """Quiet captures in a row, this one included (0 if it was not quiet)."""
    enough: bool
    """Whether the run is long enough to stop on."""
    surface: int = 0
    """The capture's new surface (points farther than the unobserved radius from every point seen before)."""
    threshold: float = 0.0
    """Under this much new surface a capture is quiet: ``QuietOptions.surface`` × the points seen."""


class QuietRun:
    """Counts the quiet captures in a row."""

    def __init__(self, options: QuietOptions):
        self.options = options
        self.reset()

    def reset(self) -> None:
        self.run = 0

    def verdict(self, observed, before: int, ratio_reason: str, radius: float, captures: int = 1) -> QuietVerdict:
        """The verdict on the ``captures`` captures (1: the one just taken) that left ``observed`` (``before``
        points seen before them); ``ratio_reason``: the paper's ratio rule's reason ('' if it holds no stop);
        ``radius``: the unobserved radius. Quiet, they all count in the run."""
        surface, threshold = new_surface(observed, before, radius), self.options.surface * len(observed)
        reason = ratio_reason or self.little_surface(surface, threshold, len(observed))
        self.run = self.run + captures if reason else 0
        return QuietVerdict(reason, self.run, self.run >= self.options.captures, surface, threshold)

    def little_surface(self, surface: int, threshold: float, seen: int) -> str:
        """Why a capture that added ``surface`` new surface to ``seen`` points added little, or ''."""
        if self.options.surface <= 0 or surface >= threshold:
            return ""
        return f"converged: new surface {surface} < {self.options.surface:g} x {seen} points seen"
