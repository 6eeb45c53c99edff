"""One planning step's values, computed once by whoever asks first (the stop rule after a capture, or the
decision that follows) and the seconds spent on them, by stage."""

from __future__ import annotations

import time
from typing import Callable


class StepCache:
    """Values keyed by name for one step of an episode (a step: the captures taken and the points seen); a new
    step forgets the last one's."""

    def __init__(self):
        self.key, self.values, self.seconds = None, {}, {}

    def get(self, state, name: str, stage: str, compute: Callable[[], object]):
        """The value ``name`` of ``state``'s step, computed now (its seconds counted under ``stage``) if not yet."""
        key = (state.step, len(state.observed))
        if key != self.key:
            self.key, self.values = key, {}
        if name not in self.values:
            t0 = time.perf_counter()
            self.values[name] = compute()
            self.seconds[stage] = self.seconds.get(stage, 0.0) + time.perf_counter() - t0
        return self.values[name]

    def has(self, state, name: str) -> bool:
        """Whether ``name`` was computed for ``state``'s step."""
        return self.key == (state.step, len(state.observed)) and name in self.values

    def consume(self) -> dict:
        """The seconds by stage spent computing values since the last call (a decision reports them)."""
        seconds, self.seconds = self.seconds, {}
        return seconds
