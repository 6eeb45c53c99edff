"""The episode record schema: :class:`StepRecord` per view, :class:`EpisodeRecord` per episode, versioned JSON."""

from __future__ import annotations

import json
import math
import numbers
from dataclasses import MISSING, asdict, dataclass, field, fields
from pathlib import Path

import numpy as np

from prednbv.errors import RecordError

COUNTS = ("step", "points_seen", "new_points", "new_surface", "views", "collisions", "candidates", "reachable",
          "agent", "agents", "waits", "separation_violations")
"""Record fields that count something: whole numbers >= 0 (those a record has, None where allowed)."""
LENGTHS = ("distance", "path_length", "wall_s", "accuracy", "completeness", "time", "makespan")
"""Record fields in metres or seconds: finite numbers >= 0."""
TEAM_STEP_FIELDS = ("agent", "time")
"""A team's step fields (written only when set)."""
TEAM_FIELDS = ("agents", "agent_distances", "makespan", "waits", "separation_violations")
"""A team's episode fields (written only when ``agents`` > 1)."""


class ImpossibleRecord(RecordError):
    """A record that parses but holds a value no episode gives (a coverage of 1.5, a negative distance, a pose
    that is not a finite 4x4): hand-edited or corrupted, refused rather than tabulated or rerun over."""


@dataclass
class StepRecord:
    """One view of an episode (step 0 is the start view, flown to by no path)."""

    step: int
    pose: np.ndarray
    waypoints: np.ndarray
    path_length: float
    distance: float
    points_seen: int
    new_points: int
    coverage: float
    index: int | None
    gain: float | None
    max_gain: float | None
    candidates: int
    reachable: int
    collisions: int
    timings: dict
    """Wall seconds by stage (:data:`~prednbv.planning.base.STAGES`), and ``acquisition``: the seconds the real
    sensor takes for the capture (a LiDAR's sweep, a camera's frame; not in ``wall_s``)."""
    wall_s: float
    diagnostics: dict = field(default_factory=dict)
    """The decision's planner-specific figures (:attr:`ViewDecision.diagnostics`), e.g. Pred-NBV's trust."""
    new_surface: int | None = None
    """Of the capture's new points, those farther than the coverage radius from every point seen before: the new
    surface it added (None in records written before it was recorded)."""
    agent: int | None = None
    """In a team, the agent that took the view (None: a single agent's episode)."""
    time: float | None = None
    """In a team, the clock (metres flown at the team's one constant speed) when the view is in the shared map:
    with rounds, the longest leg of each round so far (every round waits for its longest leg); with events, the
    moment its leg ended (None: a single agent's episode, whose clock is ``distance``)."""

    def to_json(self) -> dict:
        d = asdict(self)
        d["pose"], d["waypoints"] = self.pose.tolist(), self.waypoints.tolist()
        for key in ("gain", "max_gain"):
            d[key] = None if d[key] is None else float(d[key])
        return {k: v for k, v in d.items() if k not in TEAM_STEP_FIELDS or v is not None}

    @classmethod
    def from_json(cls, data: dict) -> StepRecord:
        d = check_values(known_fields(cls, data, "step record"))
        d["pose"] = finite_array("pose", d["pose"], (4, 4))
        d["waypoints"] = finite_array("waypoints", d["waypoints"], (-1, 3))
        return cls(**d)

    @property
    def position(self) -> np.ndarray:
        """(3,) where the view was taken, world frame."""
        return self.pose[:3, 3]


RECORD_SCHEMA = 2
"""Version of the episode-record JSON :meth:`EpisodeRecord.to_json` writes (``"schema"``)."""

ARRAY_FIELDS = ("observed_points", "last_prediction", "last_candidates", "trajectory")


@dataclass
class EpisodeRecord:
    """A whole episode: totals, per-step records, what it ran with and the arrays reports draw.

    The one owner of the episode schema: :meth:`to_json` / :meth:`from_json` (versioned by
    :data:`RECORD_SCHEMA`) are what ``prednbv run``, the benchmark, the reports and the Gymnasium env read and write.
    """

    planner: str
    """The planner's label in tables (its name, or a preset's name)."""
    scene: str
    """The scene's name."""
    seed: int
    points_seen: int = 0
    coverage: float = 0.0
    distance: float = 0.0
    views: int = 0
    collisions: int = 0
    wall_s: float = 0.0
    stop_reason: str = ""
    accuracy: float | None = None
    """Mean distance [m] of the observed cloud at the end to the true target surface (None in older records)."""
    completeness: float | None = None
    """Mean distance [m] of the ground-truth surface samples to the nearest observed point (None in older
    records); (accuracy + completeness) / 2 is the Chamfer-L1 distance."""
    steps: list[StepRecord] = field(default_factory=list)
    config: dict = field(default_factory=dict)
    """The resolved :class:`EpisodeConfig` (``to_json``)."""
    object_name: str = ""
    """The name of the object instance in tables (default: the scene's name)."""
    object_class: str = ""
    """The class the object instance counts under in tables ('mesh' for a user's mesh)."""
    completer: str = ""
    """What predicted for the planner ('PoinTr-C (pointr_c_small.pth)', 'true surface', 'none', ...)."""
    experiment: dict = field(default_factory=dict)
    """The :class:`prednbv.experiments.Experiment` that produced it (``to_json``), when run through one."""
    observed_points: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    """(V, 3) the observed target cloud at the end, world frame."""
    last_prediction: np.ndarray | None = None
    """(P, 3) the last cloud views were scored against (None for planners without one)."""
    last_candidates: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    """(K, 3) positions of the last decision's candidates."""
    trajectory: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    """(T, 3) every flown waypoint in order, world frame."""
    machine: dict = field(default_factory=dict)
    """Where it ran (:func:`prednbv.provenance.machine`: CPU, Python and library versions; empty in older
    records): the same seed gives the same episode on one machine, not always across machines."""
    agents: int = 1
    """UAVs that flew the episode together (:mod:`prednbv.planning.team`); ``distance`` is their total."""
    agent_distances: list = field(default_factory=list)
    """In a team, metres each agent flew (they sum to ``distance``)."""
    makespan: float = 0.0
    """In a team, the longest agent's distance (metres)."""
    waits: int = 0
    """In a team, the times an agent held its place for a round because its leg would have broken the
    separation."""
    separation_violations: int = 0
    """In a team, pairs of simultaneous legs flown that came nearer than the separation (counted as
    collisions are: the waiting rule keeps it 0)."""

    def __post_init__(self):
        self.object_name = self.object_name or self.scene

    def to_json(self, arrays: bool = False) -> dict:
        """JSON-serialisable record: ``schema``, totals, config and ``steps``; the point arrays too if ``arrays``.
        A single agent's record leaves out the team's fields (:data:`TEAM_FIELDS`)."""
        d = {"schema": RECORD_SCHEMA, **{f.name: getattr(self, f.name) for f in fields(self)
                                         if f.name not in ARRAY_FIELDS and f.name != "steps"
                                         and (self.agents > 1 or f.name not in TEAM_FIELDS)}}
        d["steps"] = [s.to_json() for s in self.steps]
        if arrays:
            d.update({k: None if getattr(self, k) is None else np.asarray(getattr(self, k)).tolist()
                      for k in ARRAY_FIELDS})
        return d

    @classmethod
    def from_json(cls, data: dict) -> EpisodeRecord:
        """The record :meth:`to_json` wrote; RecordError for another schema or missing fields."""
        if not isinstance(data, dict) or data.get("schema") != RECORD_SCHEMA:
            found = data.get("schema") if isinstance(data, dict) else type(data).__name__
            raise RecordError(f"not an episode record of schema {RECORD_SCHEMA} (found schema {found!r}); "
                              "rerun the episode with this prednbv")
        d = check_team(check_values(known_fields(cls, {k: v for k, v in data.items() if k != "schema"},
                                                 "episode record")))
        d["steps"] = check_steps(d.get("steps", []), d.get("agents", 1))
        for key in ARRAY_FIELDS:
            if d.get(key) is not None:
                d[key] = finite_array(key, d[key], (-1, 3))
        return cls(**d)

    def save(self, path, arrays: bool = False) -> None:
        """Write :meth:`to_json` to ``path`` atomically (a reader never sees half a file)."""
        from prednbv.io import atomic_write_text

        atomic_write_text(path, json.dumps(self.to_json(arrays), indent=1))

    @classmethod
    def load(cls, path) -> EpisodeRecord:
        """Read a record :meth:`save` wrote; RecordError naming the file if it is truncated or not a record."""
        path = Path(path)
        try:
            return cls.from_json(json.loads(path.read_text()))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise RecordError(f"{path}: unreadable episode record ({exc}); delete it to rerun that episode") from None
        except RecordError as exc:
            raise type(exc)(f"{path}: {exc}") from None


def known_fields(cls, data: dict, what: str) -> dict:
    """``data`` restricted to the dataclass fields of ``cls``; RecordError naming unknown or missing ones."""
    if not isinstance(data, dict):
        raise RecordError(f"a {what} must be a JSON object, got {type(data).__name__}")
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(data) - known)
    if unknown:
        raise RecordError(f"unknown {what} field(s) {', '.join(unknown)}")
    required = {f.name for f in fields(cls) if f.default is MISSING and f.default_factory is MISSING}
    missing = sorted(required - set(data))
    if missing:
        raise RecordError(f"{what} lacks field(s) {', '.join(missing)}")
    return dict(data)




def check_values(d: dict) -> dict:
    """``d`` (a record's fields) once its counts, lengths and coverage are possible; ImpossibleRecord naming the
    field otherwise."""
    for key in COUNTS + LENGTHS + ("coverage",):
        if d.get(key) is not None and not _possible(key, d[key]):
            kind = ("a whole number >= 0" if key in COUNTS else "a number from 0 to 1" if key == "coverage"
                    else "a finite number >= 0")
            raise ImpossibleRecord(f"field {key} must be {kind}, got {d[key]!r}")
    return d


def _possible(key: str, value) -> bool:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        return False
    return 0 <= value <= (1.0 if key == "coverage" else math.inf) and (key not in COUNTS or float(value).is_integer())


def check_team(d: dict) -> dict:
    """``d`` (a record's fields) once its team figures are possible: at least one agent, one distance per agent
    of a team, summing to the total, the makespan their largest; ImpossibleRecord naming the field otherwise."""
    agents, distances = d.get("agents", 1), d.get("agent_distances", [])
    if agents < 1:
        raise ImpossibleRecord(f"field agents must be a whole number >= 1, got {agents!r}")
    if agents == 1:
        return d
    if not isinstance(distances, list) or len(distances) != agents or not all(_possible("distance", v)
                                                                              for v in distances):
        raise ImpossibleRecord(f"field agent_distances must be {agents} finite numbers >= 0, got {_brief(distances)}")
    if not math.isclose(sum(distances), d.get("distance", 0.0), rel_tol=1e-9, abs_tol=1e-9):
        raise ImpossibleRecord(f"field agent_distances sums to {sum(distances)!r}, not the distance "
                               f"{d.get('distance', 0.0)!r}")
    if not math.isclose(max(distances), d.get("makespan", 0.0), rel_tol=1e-9, abs_tol=1e-9):
        raise ImpossibleRecord(f"field makespan {d.get('makespan', 0.0)!r} is not the longest agent distance "
                               f"{max(distances)!r}")
    return d


def check_steps(steps, agents: int = 1) -> list[StepRecord]:
    """The :class:`StepRecord` of each JSON step; the error names the step, a distance flown that shrinks, and an
    agent not in the team of ``agents``."""
    if not isinstance(steps, list):
        raise RecordError(f"field steps must be a list, got {type(steps).__name__}")
    records = []
    for i, step in enumerate(steps):
        try:
            records.append(StepRecord.from_json(step))
        except RecordError as exc:
            raise type(exc)(f"steps[{i}]: {exc}") from None
        if records[i].agent is not None and records[i].agent >= agents:
            raise ImpossibleRecord(f"steps[{i}]: field agent {records[i].agent!r} is not one of the {agents} "
                                   "agents")
        if i and records[i].distance < records[i - 1].distance:
            raise ImpossibleRecord(f"steps[{i}]: field distance {records[i].distance!r} is less than the step "
                                   f"before's {records[i - 1].distance!r} (the distance flown only grows)")
    return records


def finite_array(key: str, value, shape: tuple[int, int]) -> np.ndarray:
    """``value`` as a finite float64 array of ``shape`` (-1: any length); ImpossibleRecord naming ``key``."""
    try:
        arr = np.asarray(value, np.float64)
        arr = arr.reshape(shape) if shape[0] == -1 else arr
    except (ValueError, TypeError):
        arr = None
    wanted = "(N, 3)" if shape[0] == -1 else f"{shape[0]}x{shape[1]}"
    if arr is None or arr.shape[1:] != shape[1:] or (shape[0] != -1 and arr.shape != shape) \
            or not np.isfinite(arr).all():
        raise ImpossibleRecord(f"field {key} must be a finite {wanted} array of numbers, got {_brief(value)}")
    return arr


def _brief(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."
