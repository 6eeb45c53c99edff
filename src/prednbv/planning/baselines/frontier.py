"""The frontier baseline: Aleotti et al. 2014 as the Pred-NBV paper modified it (§IV-C).

Frontier voxels (free voxels next to unknown ones) of the occupancy map near the target are the information;
frontiers next to observed target voxels (the segmentation) weigh ``target_weight`` times more. Candidates are the
same three rings, about the observed cloud, each camera aimed at the observed centre; a view's gain is the weighted
number of frontier voxels it sees (inside the image, not hidden behind observed points), and the reachable view
with the highest gain is taken (ties: the shorter path). The episode's stop rule is the same as Pred-NBV's.

"Not hidden" is hidden-point removal over the observed cloud and the frontier voxels (the paper's operator,
``visibility='hpr'``), or a line of sight in the map (``visibility='rays'``: the segment from the view to the
voxel crosses no occupied voxel), which predicts what a capture adds better and is several times faster
(benchmarks/HISTORY.md); Pred-NBV's hybrid gain scores the map's frontiers so by default.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.spatial import cKDTree

from prednbv.errors import ConfigError, check_choice
from prednbv.planning.base import Planner, PlannerState, ViewDecision
from prednbv.planning.registry import PlannerInputs, register_planner
from prednbv.planning.views.candidates import RING_HEIGHTS, ring_candidates
from prednbv.planning.views.scorer import ViewScorer, to_camera
from prednbv.planning.views.selection import plan_winners

VISIBILITIES = ("hpr", "rays")
FLOORS = ("flight", "ground")


class FrontierPlanner(Planner):
    """Frontier-based NBV weighted toward the target.

    target_weight : weight of a frontier voxel within ``near_target`` map voxels of an observed target point
        (others weigh 1).
    margin : the frontier search box is the observed cloud's box grown by ``margin`` × its largest extent.
    near_target : in map voxels.
    hpr_points : points drawn per hull with ``visibility='hpr'`` (None: all, exact).
    visibility : 'hpr' (the paper's: hidden-point removal over observed and frontier points) or 'rays' (a line
        of sight through the map's occupied voxels).
    floor : where the frontier search box ends below: 'flight' (the flight floor, the baseline's) or 'ground'
        (the flight floor less the safety radius), so that frontiers beside a low target's sides count too.
    """

    name = "frontier"

    def __init__(self, target_weight: float = 10.0, margin: float = 0.25, near_target: float = 2.0,
                 ring_heights: str = "paper", hpr_points: int | None = None, visibility: str = "hpr",
                 floor: str = "flight"):
        if not (target_weight >= 1 and margin >= 0 and near_target > 0):
            raise ConfigError(f"need target_weight >= 1, margin >= 0, near_target > 0; got {target_weight}, "
                              f"{margin}, {near_target}")
        check_choice("ring_heights", ring_heights, RING_HEIGHTS)
        check_choice("visibility", visibility, VISIBILITIES)
        check_choice("floor", floor, FLOORS)
        self.target_weight, self.margin, self.near_target = target_weight, margin, near_target
        self.ring_heights, self.hpr_points, self.visibility, self.floor = ring_heights, hpr_points, visibility, floor

    def candidates(self, state: PlannerState) -> np.ndarray:
        return ring_candidates(state.observed.points, self.ring_heights, bounds=state.bounds).poses

    def search_box(self, state: PlannerState) -> np.ndarray:
        """(2, 3) the box frontiers are searched in: the observed cloud's box grown by ``margin`` × its largest
        extent and two map voxels, its floor at ``floor``."""
        points = state.observed.points
        grow = self.margin * np.ptp(points, axis=0).max() + 2 * state.occupancy.resolution
        box = np.stack([points.min(axis=0) - grow, points.max(axis=0) + grow])
        floor = state.bounds[0, 2] - (state.safety_radius if self.floor == "ground" else 0.0)
        box[0, 2] = max(box[0, 2], floor)
        return box

    def frontiers(self, state: PlannerState) -> tuple[np.ndarray, np.ndarray]:
        """(F, 3) frontier voxel centres near the target and their (F,) weights; those the teammates' claimed
        views (``state.claimed``) have in sight weigh 0 (they stay, as hidden-point removal's occluders)."""
        frontier, weights = self._frontiers(state)
        if len(state.claimed) == 0 or len(frontier) == 0:
            return frontier, weights
        weights = weights.copy()
        weights[self.sight(state, state.claimed, frontier)[1]] = 0.0
        return frontier, weights

    def _frontiers(self, state: PlannerState) -> tuple[np.ndarray, np.ndarray]:
        """(F, 3) frontier voxel centres near the target and their (F,) weights."""
        points = state.observed.points
        frontier = state.occupancy.frontier_voxels(self.search_box(state))
        if len(frontier) == 0:
            return frontier, np.zeros(0)
        distance, _ = cKDTree(points).query(frontier, k=1)
        near = distance <= self.near_target * state.occupancy.resolution
        return frontier, np.where(near, self.target_weight, 1.0)

    def gains(self, state: PlannerState, poses: np.ndarray, frontier: np.ndarray, weights: np.ndarray):
        """(K,) weighted frontier voxels seen by each candidate (inside the image and not hidden, see
        ``visibility``)."""
        view, voxel = self.sight(state, poses, frontier)
        return np.bincount(view, weights=weights[voxel], minlength=len(poses))

    def sight(self, state: PlannerState, poses: np.ndarray, frontier: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(S,) candidate and (S,) frontier indices of every pair where the candidate sees the voxel: in the
        field of view of the robot's sensor (:meth:`~prednbv.sensors.Sensor.in_view`) and not hidden."""
        sensor, frames = state.sensor, state.sensor.ray_frames(poses)
        tolerance = state.occupancy.resolution  # a laser that passes within a voxel sees it
        if self.visibility == "rays":
            view, voxel = np.nonzero(sensor.in_view(to_camera(frontier, frames), tolerance))
            seen = state.occupancy.line_of_sight(poses[view, :3, 3], frontier[voxel])
            return view[seen], voxel[seen]
        scorer = ViewScorer(sensor, hpr_points=self.hpr_points)
        cloud = np.concatenate([state.observed.points, frontier])
        cam = to_camera(cloud, frames)
        inside = sensor.in_view(cam, tolerance)
        is_frontier = np.arange(len(cloud)) >= len(state.observed.points)
        seen = scorer.visible(cloud, cam, inside & is_frontier, inside=inside) & inside & is_frontier
        return np.nonzero(seen[:, is_frontier])

    def select(self, state: PlannerState) -> ViewDecision:
        t0 = time.perf_counter()
        poses = self.candidates(state)
        frontier, weights = self.frontiers(state)
        if len(frontier) == 0:
            return ViewDecision.none("no frontier voxels left near the target", poses)
        gains = self.gains(state, poses, frontier, weights)
        t1 = time.perf_counter()
        winners = plan_winners(state.path_planner(state.observed.points), state.position, poses[:, :3, 3], gains,
                               np.ones(len(poses), dtype=bool), time_limit=state.plan_time)
        timings = {"scoring": t1 - t0, "path_planning": time.perf_counter() - t1}
        return self.choose(poses, gains, winners.paths, winners.keep, f"all {len(poses)} candidates unreachable",
                           timings=timings)


@register_planner("frontier", summary="our stronger baseline: frontier voxels weighted toward the target")
def _frontier(inputs: PlannerInputs) -> FrontierPlanner:
    return FrontierPlanner()
