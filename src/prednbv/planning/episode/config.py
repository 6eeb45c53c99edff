"""How an episode runs: :class:`EpisodeConfig` (view budget, stop ratio, map resolution, safety, start, seed)."""

from __future__ import annotations

import numbers
from dataclasses import asdict, dataclass

import numpy as np

from prednbv.errors import ConfigError, check_choice
from prednbv.planning.episode.record import known_fields
from prednbv.scene.scene import Scene

START_POLICIES = ("random", "fixed")
TEAM_SELECTIONS = ("rate", "joint", "independent", "greedy")
"""How a team picks its views (``selection``; the first is the default)."""
TEAM_STARTS = ("spread", "together")
"""Where a team starts (``team_start``)."""
TEAM_SCHEDULES = ("rounds", "events")
"""When a team's agents plan (``schedule``)."""
TEAM_JUDGES = ("round", "capture", "counted")
"""What a team's stop rule judges (``team_judge``)."""
TEAM_FIELDS = ("agents", "selection", "separation", "team_start", "start_poses", "schedule", "effort", "team_judge",
               "hold", "land_legs")
"""The fields of a team (written only when ``agents`` > 1)."""


@dataclass
class EpisodeConfig:
    """How an episode runs. Lengths in metres; None means "derived from the target" as stated per field."""

    max_steps: int = 20
    """Views after the first before the episode stops."""
    stop_ratio: float = 0.95
    """Stop when points seen before / after a step >= this (the paper's rule; a planner may ask more before it
    stops, :meth:`~prednbv.planning.base.Planner.stop_reason`)."""
    voxel_size: float | None = None
    """Voxel of the points-seen metric; None: the target's largest extent / 100."""
    coverage_radius: float | None = None
    """Radius of the coverage metric; None: 2 × voxel_size."""
    surface_samples: int = 20000
    """Ground-truth surface samples for coverage."""
    map_resolution: float | None = None
    """OctoMap voxel edge; None: the target's largest extent / 50."""
    safety_radius: float | None = None
    """Distance paths keep from occupied voxels and target points; None: 2.5 × map_resolution."""
    collision_clearance: float | None = None
    """A flown segment nearer than this to a true mesh counts as a collision (the UAV's radius);
    None: safety_radius / 2."""
    unknown_traversable: bool = True
    """Whether paths may cross space never observed (MoveIt's default). The paper plans "through the observed
    space" (False), but with a 90° camera the space observed from one view is a cone that holds none of the
    neighbouring ring candidates, so most episodes would never leave the start view. Paths always keep the
    safety radius from observed and predicted target points and from occupied voxels, and inside the
    inspection box (below) fly observed-free space only, even when this is True."""
    inspection_box: bool = True
    """Give planners the target's bounding box as the inspection volume (an operator draws one around the object;
    the flight box is grown from it too): inside it, grown by the safety radius, paths fly only space observed
    free. False: unknown space is flown everywhere, and a path may cut through an unseen part of the target."""
    look_ahead: bool = False
    """Watch the path while flying it: before each piece of a leg the sensor, turned along the direction of
    flight, captures into the map (not into the observed cloud), and the rest of the path is checked again and
    re-planned where the capture showed it blocked. A leg nobody can finish ends where the robot is, and the view
    is taken there, not judged by the stop rule. A piece is at most the range at which the sensor's rays lie one
    map voxel apart (``map_resolution / Sensor.widest_ray_gap``) and at most ``max_free_range``. False: a leg is
    flown blind, as planned in the map of the views (space never observed, outside the inspection box, is flown on
    trust)."""
    max_free_range: float | None = None
    """Rays that hit nothing clear free space up to this range; None: 3 × the target's bounding radius."""
    plan_time: float = 0.6
    """Seconds of RRT-Connect for all candidates of one decision."""
    start: str = "random"
    """Start pose policy: 'random' azimuth (from the seed) or 'fixed' (+x side), on a ring of radius
    ``start_distance`` × the target's bounding radius at its centre height, aimed at its centre."""
    start_distance: float = 1.5
    start_pose: np.ndarray | None = None
    """Explicit (4, 4) T_world_sensor start; overrides ``start``."""
    seed: int = 0
    """The episode's one seed (sensor noise, start pose, planner choices), a whole number >= 0."""
    agents: int = 1
    """UAVs flying at once on one shared map and prediction (:mod:`prednbv.planning.team`); with more than one,
    ``max_steps`` counts views per agent (agents × max_steps in all; with ``schedule='rounds'``: rounds) and the
    stop rule judges every ``agents`` captures (with rounds: a round; ``team_judge``)."""
    selection: str = "rate"
    """How a team picks its views: 'rate' (the default: as 'joint', and a decision with claims ranks its views by
    the gain left per metre, the straight distance to the view plus the revisit radius, keeping τ of the best
    rate: MAP-NBV's gain and control effort in the planner's own rule; the Pred-NBV family only, the baselines
    decide as with 'joint'), 'joint' (sequential greedy: each agent in turn takes its planner's view with
    what its teammates' views (of the round, or in flight) will see removed from its targets), 'independent'
    (each agent runs the single-agent planner on the shared map) or 'greedy' (MAP-NBV's gain and effort, a greedy
    over (agent, view) pairs: of the agents without a view, the one whose best view is worth most goes first, a
    view worth its gain share (of the best with nothing claimed) less ``effort`` × its distance over the farthest
    candidate's; the assigned views are claimed as with 'joint'; :mod:`prednbv.planning.team`). A team record
    keeps the selection it flew ('rate' was ``PredNBVOptions.team_effort`` with 'joint' before it moved here)."""
    effort: float = 1.0
    """With ``selection='greedy'``, the weight of control effort: a view across the candidates (the farthest
    from the agent) must promise this share of the best view's gain more than one where the agent is."""
    separation: float | None = None
    """Metres every two agents' centres keep at every moment; None: 2 × safety_radius."""
    team_start: str = "spread"
    """Where a team starts on the start ring, the first agent where ``start`` puts a single one: 'spread' (evenly
    in azimuth: N views around the object before anyone flies) or 'together' (side by side from a common launch
    point, 2 × separation apart along the ring)."""
    start_poses: np.ndarray | None = None
    """Explicit (agents, 4, 4) T_world_sensor starts of a team; overrides ``team_start``."""
    schedule: str = "events"
    """When a team's agents plan: 'events' (asynchronous, the default: an agent plans as soon as its leg ends, on
    the map of every capture so far, its teammates' targets in flight claimed; :mod:`prednbv.planning.team`) or
    'rounds' (synchronous: every agent gets a view, the legs are flown at once and the next round waits for the
    longest). A team record written before the schedule existed flew rounds (:meth:`from_json`)."""
    team_judge: str = "round"
    """What a team's stop rule judges: 'round' (the captures of a round; with events every ``agents`` captures)
    or 'capture' (with events: every capture as it lands, as a single agent's, the quiet run counted in
    captures; the team stops once the rule held at every agent's latest capture) or 'counted' (as 'round', and a
    quiet judgement counts the captures it judged in the quiet run: a planner asking two quiet captures in a row
    stops a team of two or more on one quiet judgement)."""
    hold: float = 0.0
    """An agent whose best open view promises under this share of the best view's gain with nothing claimed (its
    teammates' claimed views take the rest; :meth:`~prednbv.planning.base.Planner.share_left`) does not fly:
    with events it waits for the next capture, with rounds it stays this round. 0: it always flies; an agent
    with nothing claimed always does (so the team never holds all at once)."""
    land_legs: bool = False
    """With events, when the stop rule stops the team, the legs still in the air fly to their end and their
    captures are taken (their distance and time counted); False: the record holds the captures taken until the
    stop, the legs in the air are left out. A stop on the view budget lands nothing."""

    def __post_init__(self):
        for name in ("max_steps", "seed"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 0:
                raise ConfigError(f"{name} must be a whole number >= 0, got {value!r}")
        if not 0 < self.stop_ratio <= 1:
            raise ConfigError(f"stop_ratio must be in (0, 1], got {self.stop_ratio}")
        for name in ("voxel_size", "coverage_radius", "map_resolution", "safety_radius", "collision_clearance",
                     "max_free_range"):
            value = getattr(self, name)
            if value is not None and not (np.isfinite(value) and value > 0):
                raise ConfigError(f"{name} must be positive metres or None, got {value}")
        check_choice("start", self.start, START_POLICIES)
        if not (self.start_distance > 1.0 and self.plan_time > 0 and self.surface_samples > 0):
            raise ConfigError("need start_distance > 1 (× bounding radius), plan_time > 0 and surface_samples > 0")
        if not isinstance(self.look_ahead, bool):
            raise ConfigError(f"look_ahead must be True or False, got {self.look_ahead!r}")
        if self.start_pose is not None and np.shape(self.start_pose) != (4, 4):
            raise ConfigError(f"start_pose must be a (4, 4) transform, got shape {np.shape(self.start_pose)}")
        self._check_team()

    def _check_team(self) -> None:
        if isinstance(self.agents, bool) or not isinstance(self.agents, numbers.Integral) or self.agents < 1:
            raise ConfigError(f"agents must be a whole number >= 1, got {self.agents!r}")
        check_choice("selection", self.selection, TEAM_SELECTIONS)
        check_choice("team_start", self.team_start, TEAM_STARTS)
        check_choice("schedule", self.schedule, TEAM_SCHEDULES)
        check_choice("team_judge", self.team_judge, TEAM_JUDGES)
        if self.team_judge == "capture" and self.schedule != "events":
            raise ConfigError("team_judge='capture' judges each capture as it lands: needs schedule='events'")
        if isinstance(self.effort, bool) or not isinstance(self.effort, numbers.Real) or not (
                np.isfinite(self.effort) and self.effort >= 0):
            raise ConfigError(f"effort must be a weight >= 0, got {self.effort}")
        if not isinstance(self.land_legs, bool):
            raise ConfigError(f"land_legs must be True or False, got {self.land_legs!r}")
        if isinstance(self.hold, bool) or not isinstance(self.hold, numbers.Real) or not 0 <= self.hold <= 1:
            raise ConfigError(f"hold must be a share from 0 to 1, got {self.hold}")
        if self.separation is not None and not (np.isfinite(self.separation) and self.separation > 0):
            raise ConfigError(f"separation must be positive metres or None, got {self.separation}")
        if self.start_poses is not None and np.shape(self.start_poses) != (self.agents, 4, 4):
            raise ConfigError(f"start_poses must be ({self.agents}, 4, 4), one start per agent, got shape "
                              f"{np.shape(self.start_poses)}")
        if self.agents > 1 and self.look_ahead:
            raise ConfigError("look_ahead watches a single agent's legs; a team flies its legs blind")
        if self.agents > 1 and self.start_pose is not None:
            raise ConfigError("a team starts from start_poses (one per agent), not start_pose")

    def resolved(self, scene: Scene) -> EpisodeConfig:
        """A copy with every None length derived from ``scene``'s target."""
        extent = float(np.ptp(scene.target.bounds, axis=0).max())
        c = EpisodeConfig(**{**asdict(self), "start_pose": self.start_pose, "start_poses": self.start_poses})
        c.voxel_size = c.voxel_size or extent / 100
        c.coverage_radius = c.coverage_radius or 2 * c.voxel_size
        c.map_resolution = c.map_resolution or extent / 50
        c.safety_radius = c.safety_radius or 2.5 * c.map_resolution
        c.collision_clearance = c.collision_clearance or c.safety_radius / 2
        c.max_free_range = c.max_free_range or 3 * scene.target_radius
        c.separation = c.separation or 2 * c.safety_radius
        return c

    def to_json(self) -> dict:
        """Every field; a single agent's leaves out the team's (:data:`TEAM_FIELDS`), as records before teams."""
        d = asdict(self)
        for key in ("start_pose", "start_poses"):
            d[key] = None if getattr(self, key) is None else np.asarray(getattr(self, key)).tolist()
        if not self.look_ahead:  # records before the option existed flew blind
            del d["look_ahead"]
        return d if self.agents > 1 else {k: v for k, v in d.items() if k not in TEAM_FIELDS}

    @classmethod
    def from_json(cls, data: dict) -> EpisodeConfig:
        """The config :meth:`to_json` wrote (unknown fields are a ConfigError); a team's without a schedule flew
        rounds (the default before events)."""
        fields = known_fields(cls, data, "EpisodeConfig")
        if fields.get("agents", 1) > 1 and "schedule" not in fields:
            fields["schedule"] = "rounds"
        return cls(**fields)


