"""Replay a recorded flight: every capture of a bag fed to a planning session, and the view the planner would
have flown next after each."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from prednbv.planning.episode import episode_seeds
from prednbv.planning.session import NextView, PlanningSession, SessionSettings
from prednbv.ros.bag import read_captures


class Replayed(NamedTuple):
    """What the session answered after one capture."""

    capture: int
    nanoseconds: int
    points_seen: int
    view: NextView

    def to_json(self) -> dict:
        """JSON of the answer: the next view as a 4x4 ``next_view`` in the world frame (as result.json writes a
        step's ``pose``), its path, gain, and whether and why the planner stops."""
        v = self.view
        return {"capture": self.capture, "stamp_ns": self.nanoseconds, "points_seen": self.points_seen,
                "next_view": None if v.pose is None else np.asarray(v.pose).tolist(),
                "path": None if v.path is None else np.asarray(v.path).tolist(), "gain": v.gain, "stop": v.stop,
                "reason": v.reason}


def replay(path, planner, sensor, settings: SessionSettings, seed: int = 0, progress: bool = False, **topics):
    """Yield a :class:`Replayed` per capture of the bag at ``path`` (``topics``: :func:`read_captures`' topic and
    frame arguments). ``seed`` is an episode's seed: the planner draws what it drew in that episode."""
    session = PlanningSession(planner, sensor, settings, episode_seeds(seed)[1])
    for i, recorded in enumerate(read_captures(path, progress=progress, **topics)):
        added = session.add(recorded.capture, recorded.T_world_sensor)
        if added.points_seen == 0:  # nothing of the target seen yet: no view to plan
            yield Replayed(i, recorded.nanoseconds, 0, NextView(None, None, None, False, "no target point yet", None))
            continue
        yield Replayed(i, recorded.nanoseconds, added.points_seen, session.next_view())


def settings_from_meta(meta: dict) -> SessionSettings:
    """The :class:`SessionSettings` an episode bag recorded."""
    values = dict(meta["settings"])
    for key in ("bounds", "inspection_box"):
        if values.get(key) is not None:
            values[key] = np.asarray(values[key], dtype=np.float64)
    return SessionSettings(**values)
