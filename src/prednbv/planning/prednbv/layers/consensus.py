"""The consensus stop: before a quiet run stops the episode, the map must agree that little is left in sight;
where it does not, one check view is taken first, and the episode stops if its capture is quiet too.

How the map agrees (``ConsensusOptions.judge``): 'share', little target frontier is left in sight (under a share of
the episode's most; where next to nothing is left, the episode stops before flying again); 'forecast', the new
surface the map forecasts for the best next view is under the quiet run's own threshold. The forecast is that
view's map gain times the new surface per unit of map gain the episode's captures realised: the map's count in the
quantity it ranks views by, judged on the same yardstick as the captures (new surface against the points seen),
so neither decays because views lie farther apart, and a sensor that resolves little of what it has in sight (a
LiDAR's channels) is judged by what it does resolve."""

from __future__ import annotations

from typing import Callable, NamedTuple

from prednbv.planning.prednbv.layers.quiet import QuietVerdict
from prednbv.planning.prednbv.options import ConsensusOptions


class MapLeft(NamedTuple):
    """What the map sees left after a capture."""

    share: float | None
    """The next candidates' best target frontier count / the most any decision of the episode saw (None where
    the episode never saw any)."""
    count: float
    """The next candidates' best target frontier count."""


class StopVerdict(NamedTuple):
    """The consensus stop's answer after a capture."""

    reason: str
    """Why the episode stops ('' to go on)."""
    disagrees: bool = False
    """The map disagrees with a stop: the next view is to check it."""


class Consensus:
    """The map's say in the stop. ``saw(count)`` and ``promised(gain)`` after each decision that scored the map;
    ``realised(surface)`` after each capture, then ``verdict`` ('share') or ``forecast`` ('forecast'), with a
    function that scores the next candidates against the map (called only when needed)."""

    def __init__(self, options: ConsensusOptions):
        self.options = options
        self.reset()

    def reset(self) -> None:
        self.most: float | None = None  # the most target frontier any decision of the episode saw
        self._checked = False  # a check view was asked for in this quiet run
        self._pooled: tuple[float, float] | None = None  # averages of the new surface and map gain captures had
        self._promised = 0.0  # the map gain of the view just chosen
        self._learnt = 0  # captures behind the averages (views of map gain > 0)

    @property
    def per_gain(self) -> float | None:
        """The new surface per unit of map gain the episode's captures realised (None before any)."""
        return None if self._pooled is None else self._pooled[0] / self._pooled[1]

    def promised(self, gain: float) -> None:
        """The view just chosen has map gain ``gain``."""
        self._promised = gain

    def realised(self, surface: int) -> None:
        """Its capture added ``surface`` new surface: the averages behind :attr:`per_gain` take it in
        (exponential, with ``memory``; a view of map gain 0 teaches nothing)."""
        if self._promised > 0:
            m, now = self.options.memory, (float(surface), self._promised)
            self._pooled = now if self._pooled is None else tuple(m * a + (1 - m) * b
                                                                  for a, b in zip(self._pooled, now, strict=True))
            self._learnt += 1
        self._promised = 0.0

    def saw(self, count: float) -> None:
        """A decision scored the map: its candidates' best target frontier count."""
        self.most = count if self.most is None else max(self.most, count)

    def forecast(self, quiet: QuietVerdict, next_best: Callable[[], float]) -> StopVerdict:
        """``judge='forecast'``: whether the capture of ``quiet`` stops the episode; ``next_best()``: the next
        candidates' best map gain. Only a quiet run long enough stops, and only where the forecast is quiet too;
        where it is not (or, with ``learnt``, where its rate rests on fewer captures than the quiet run is long), a
        check view tests the forecast on its own yardstick: its capture stops the episode only if its new surface is
        under the quiet threshold."""
        checking, self._checked = self._checked, False
        if not quiet.enough or (checking and quiet.surface >= quiet.threshold):
            return StopVerdict("")
        if checking:
            return StopVerdict(f"{quiet.reason}, and the check view added {quiet.surface} new surface points "
                               f"(< {quiet.threshold:.0f})")
        expected = None if self.per_gain is None else self.per_gain * next_best()
        learnt = not self.options.learnt or self._learnt >= quiet.run
        if expected is not None and expected < quiet.threshold and learnt:
            return StopVerdict(f"{quiet.reason}, on {quiet.run} captures in a row, and the map forecasts "
                               f"{expected:.0f} new surface points for the best next view (< {quiet.threshold:.0f})")
        if expected is not None:
            self._checked = True
            return StopVerdict("", disagrees=True)
        return StopVerdict(f"{quiet.reason}, on {quiet.run} captures in a row")

    def left(self, best: float) -> MapLeft:
        """The :class:`MapLeft` of next candidates whose best target frontier count is ``best``."""
        top = max(self.most, best)
        return MapLeft(best / top if top > 0 else None, best)

    def verdict(self, quiet: QuietVerdict, next_best: Callable[[], float]) -> StopVerdict:
        """Whether the capture of ``quiet`` stops the episode; ``next_best()``: the next candidates' best target
        voxel count."""
        o = self.options
        self._checked = self._checked and quiet.run > 0
        left = (lambda: None) if self.most is None else (lambda: self.left(next_best()))
        if not quiet.reason:
            now = left() if o.empty > 0 else None
            if now is not None and now.share is not None and now.share < o.empty:
                return StopVerdict(f"converged: the map sees next to nothing left: {now.count:g} target frontier "
                                   f"voxels in the best view's sight, {now.share:.2f} of the episode's most")
            return StopVerdict("")
        if o.exhausted > 0 and _below(left(), o.exhausted):
            return StopVerdict(f"{quiet.reason}, and the map sees little left")
        if not quiet.enough:
            return StopVerdict("")
        if not self._checked and self.disagrees(left()):
            self._checked = True
            return StopVerdict("", disagrees=True)
        return StopVerdict(f"{quiet.reason}, on {quiet.run} captures in a row")

    def disagrees(self, left: MapLeft | None) -> bool:
        """Whether the map, seeing ``left``, disagrees with a stop."""
        if self.options.remaining <= 0:
            return True
        share = 0.0 if left is None or left.share is None else left.share
        return share >= self.options.remaining and left.count >= self.options.min_voxels


def _below(left: MapLeft | None, share: float) -> bool:
    """Whether the map's share left is known and under ``share``."""
    return left is not None and left.share is not None and left.share < share
