"""The limit, as a reference: the ``offline`` planner is handed the true scene before take-off.

At its first decision it (1) scores a dense set of candidate views, the paper's three rings about the true surface
and more (spheres of several radii about the target's centre, at several elevations, every camera aimed at the
centre), by which of S true surface samples each one sees, by ray casting on the scene's meshes with the robot's
sensor model (:func:`visibility`); (2) picks few views that together see ``coverage`` (95 %) of the coverable samples
(those some candidate or the start view sees: an object on the ground hides its underside from every view) by
greedy set cover, the start view counting as taken; (3) orders them in a short open tour from the robot's start:
RRT-Connect distances between every pair of views (straight where the straight segment is free) through the true
meshes, closed under shortest paths, and a TSP heuristic of networkx (greedy nearest neighbour, then threshold
accepting), with the tour's start fixed by a dummy node. Each ``select`` then returns the next view of the tour
with its path, and ``ViewDecision.none('tour complete')`` after the last; the points-seen stop rule does not
apply (:meth:`OfflinePlanner.stop_reason`), the episode's ``max_steps`` does.

Paths go through the true meshes (dense samples of every mesh as obstacles, the safety radius kept), not through
the occupancy map: this planner knows the world, and the reference is what the shortest tour to 95 % could be.
No online planner can fly much less for that coverage.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import trimesh

from prednbv.errors import ConfigError, PlanningError, check_choice
from prednbv.geometry import look_at_many
from prednbv.planning.base import Planner, PlannerState, ViewDecision
from prednbv.planning.mapping.paths import Path, PathPlanner
from prednbv.planning.registry import PlannerInputs, register_planner
from prednbv.planning.views.candidates import ring_candidates
from prednbv.planning.views.scorer import to_camera
from prednbv.sensors.base import Sensor

TOURS = ("greedy", "threshold_accepting", "simulated_annealing")
_CHUNK = 1 << 21  # (candidate, sample) pairs per visibility chunk


@dataclass(frozen=True)
class OfflineOptions:
    """Settings of the ``offline`` reference planner."""

    coverage: float = 0.95
    """Fraction of the coverable surface samples the chosen views (with the start view) must see together."""
    radii: tuple[float, ...] = (1.2, 1.5, 2.0)
    """Candidate sphere radii, in bounding radii of the true target about its centre (Pred-NBV's rings use 1.2
    and 1.5)."""
    elevations_deg: tuple[float, ...] = (-30.0, 0.0, 30.0, 60.0, 90.0)
    """Candidate elevations above the centre's height (90: one view straight above per radius). Views below the
    lowest altitude allowed are lifted to it, still aimed at the centre."""
    azimuth_step_deg: float = 30.0
    """Azimuths 0, step, ... below 360°."""
    rings: bool = True
    """Also the paper's three rings about the true surface (36 views)."""
    visibility_tolerance: float | None = None
    """A sample is seen when the ray toward it hits nothing more than this many metres before it (and, for a
    LiDAR, a laser passes this near it); None: 2 × the observed cloud's voxel, the episode's coverage radius."""
    tour: str = "threshold_accepting"
    """The TSP heuristic from networkx.algorithms.approximation: 'greedy' (nearest neighbour from the start), or
    greedy improved by 'threshold_accepting' or 'simulated_annealing' (seeded by the episode)."""
    obstacle_density: float = 16.0
    """Mesh samples per safety-radius squared of surface, as path obstacles (16: a mean spacing of 1/4 of the
    safety radius, so no gap between samples lets a path come nearer to a mesh than ~0.8 safety radii)."""

    def __post_init__(self):
        if not 0 < self.coverage <= 1:
            raise ConfigError(f"OfflineOptions.coverage must be a fraction in (0, 1], got {self.coverage}")
        check_lattice("OfflineOptions", self.radii, self.elevations_deg, self.azimuth_step_deg, "bounding radii")
        if self.visibility_tolerance is not None and not self.visibility_tolerance > 0:
            raise ConfigError(f"OfflineOptions.visibility_tolerance must be positive metres or None, got "
                              f"{self.visibility_tolerance}")
        check_choice("OfflineOptions.tour", self.tour, TOURS)
        if not self.obstacle_density > 0:
            raise ConfigError(f"OfflineOptions.obstacle_density must be positive, got {self.obstacle_density}")


def check_lattice(owner: str, radii, elevations_deg, azimuth_step_deg, unit: str) -> None:
    """ConfigError unless a :func:`sphere_views` lattice is sound: ``radii`` in ``unit`` > 1 (outside the
    object), elevations in [-90, 90], an azimuth step in (0, 360]."""
    if not radii or not all(np.isfinite(r) and r > 1 for r in radii):
        raise ConfigError(f"{owner}.radii must be {unit} > 1 (outside the object), got {radii}")
    if not all(-90 <= e <= 90 for e in elevations_deg):
        raise ConfigError(f"{owner}.elevations_deg must lie in [-90, 90], got {elevations_deg}")
    if not 0 < azimuth_step_deg <= 360:
        raise ConfigError(f"{owner}.azimuth_step_deg must be in (0, 360], got {azimuth_step_deg}")


class Tour(NamedTuple):
    """The offline plan.

    poses : (M, 4, 4) T_world_sensor of the chosen views, in flying order.
    legs : M paths, leg m from the previous view (the start for m = 0) to view m.
    gains : (M,) samples each view sees that neither the start view nor an earlier view of the tour saw.
    covered : fraction of the coverable samples the start view and the tour see together.
    coverable : fraction of all samples that the start view or some candidate sees.
    candidates : number of candidate views scored.
    """

    poses: np.ndarray
    legs: list
    gains: np.ndarray
    covered: float
    coverable: float
    candidates: int


# ----------------------------------------------------------------------------- candidates and visibility
def sphere_views(center: np.ndarray, radii: np.ndarray, elevations_deg, azimuth_step_deg: float) -> np.ndarray:
    """(K, 3) positions on spheres of ``radii`` (metres) about ``center`` (3,), world frame, at every elevation and
    azimuth (one position per radius at ±90°)."""
    az = np.radians(np.arange(0.0, 360.0 - 1e-9, azimuth_step_deg))
    r, el, a = (g.ravel() for g in np.meshgrid(radii, np.radians(elevations_deg), az, indexing="ij"))
    offsets = r[:, None] * np.stack([np.cos(el) * np.cos(a), np.cos(el) * np.sin(a), np.sin(el)], axis=1)
    return np.unique(np.round(center + offsets, 9), axis=0)


def in_view(sensor, points_sensor: np.ndarray, tolerance: float) -> np.ndarray:
    """(...) bool: (..., 3) points in the frame of ``sensor.ray_frames`` (the pose's optical frame for a camera)
    inside the sensor's field of view: :meth:`~prednbv.sensors.Sensor.in_view` (a camera's image and depth range;
    a LiDAR's range, with a laser passing within ``tolerance`` metres of the point)."""
    if not isinstance(sensor, Sensor):
        raise ConfigError(f"the offline planner scores views with a prednbv Sensor, got {type(sensor).__name__}")
    return sensor.in_view(points_sensor, tolerance)


def visibility(scene, poses: np.ndarray, samples: np.ndarray, sensor, tolerance: float,
               normals: np.ndarray | None = None) -> np.ndarray:
    """(K, S) bool: which of (S, 3) world-frame surface samples each of (K, 4, 4) T_world_sensor poses sees.

    A sample is seen when it is in the sensor's field of view (:func:`in_view`), the sensor samples the surface
    there finely enough for a measured point to fall within ``tolerance`` of it (the spacing of neighbouring rays
    on the surface, range × ray spacing / |cos incidence|, is at most 2 × ``tolerance``: a grazing view measures
    few points), and the ray from the sensor toward it hits no mesh of ``scene`` (target or obstacle) more than
    ``tolerance`` metres before it. normals : (S, 3) unit surface normals at the samples (None: from the meshes).
    """
    normals = sample_normals(scene, samples) if normals is None else normals
    seen = np.zeros((len(poses), len(samples)), dtype=bool)
    spacing = sensor.ray_spacing
    step = max(1, _CHUNK // max(len(samples), 1))
    for a in range(0, len(poses), step):
        chunk = poses[a:a + step]
        k, s = np.nonzero(in_view(sensor, to_camera(samples, sensor.ray_frames(chunk)), tolerance))
        delta = samples[s] - chunk[k, :3, 3]
        length = np.linalg.norm(delta, axis=1)
        cosine = np.abs(np.einsum("ij,ij->i", normals[s], delta)) / np.maximum(length, 1e-12)
        fine = length * spacing <= 2 * tolerance * cosine
        k, s, delta, length = k[fine], s[fine], delta[fine], length[fine]
        t_hit, _ = scene.cast(np.concatenate([chunk[k, :3, 3], delta], axis=1).astype(np.float32))
        ok = t_hit * length >= length - tolerance
        seen[a + k[ok], s[ok]] = True
    return seen


def sample_normals(scene, samples: np.ndarray) -> np.ndarray:
    """(S, 3) unit normals of the mesh faces nearest to (S, 3) world-frame samples (any sign)."""
    import open3d as o3d

    query = o3d.core.Tensor.from_numpy(np.ascontiguousarray(samples, dtype=np.float32))
    return scene.raycaster.compute_closest_points(query)["primitive_normals"].numpy().astype(np.float64)


def greedy_cover(seen: np.ndarray, covered: np.ndarray, goal: float, weights: np.ndarray | None = None) -> list[int]:
    """Rows of (K, S) bool ``seen`` picked greedily (most samples not yet covered first, ties: the lowest row)
    until at least ``goal`` samples are covered; ``covered`` (S,) bool are covered already. weights : (S,) float
    what each sample counts (None: 1 each; ``goal`` is then in those units)."""
    covered, picks = covered.copy(), []

    def count(mask):  # (..., S) bool -> (...) samples counted
        return mask.sum(axis=-1) if weights is None else mask @ np.asarray(weights, np.float64)

    while count(covered) < goal:
        new = count(seen & ~covered)
        k = int(np.argmax(new))
        if new[k] <= 0:
            break
        picks.append(k)
        covered |= seen[k]
    return picks


# ----------------------------------------------------------------------------- the tour
def mesh_obstacles(scene, spacing: float, density: float, seed: int = 0, cap: int = 400_000) -> np.ndarray:
    """(P, 3) samples of every mesh of ``scene``, ``density`` per ``spacing``² of surface (at most ``cap``)."""
    meshes = scene.meshes
    areas = np.array([m.area for m in meshes])
    counts = np.ceil(areas * density / spacing**2).astype(int)
    counts = np.maximum(np.minimum(counts, np.ceil(cap * areas / areas.sum()).astype(int)), 64)
    parts = [trimesh.sample.sample_surface(m, int(c), seed=seed + i)[0] for i, (m, c) in
             enumerate(zip(meshes, counts, strict=True))]
    return np.concatenate(parts).astype(np.float64)


def pair_paths(planner: PathPlanner, positions: np.ndarray, time_limit: float) -> tuple[np.ndarray, dict]:
    """(N, N) path lengths between (N, 3) positions (inf where none was found) and the paths by (i, j), i < j.

    Straight segments are checked for every pair at once; RRT-Connect runs for the blocked ones.
    """
    dist, paths = straight_lengths(planner, positions), {}
    i, j = np.triu_indices(len(positions), 1)
    for a, b, ok in zip(i, j, np.isfinite(dist[i, j]), strict=True):
        path = Path(positions[[a, b]], float(np.linalg.norm(positions[b] - positions[a]))) if ok else \
            planner.plan(positions[a], positions[b], time_limit)
        if path is not None:
            paths[a, b], dist[a, b], dist[b, a] = path, path.length, path.length
    return dist, paths


def straight_lengths(planner: PathPlanner, positions: np.ndarray) -> np.ndarray:
    """(N, N) straight-line lengths between (N, 3) positions where ``planner`` finds the segment free (every pair
    checked at once), inf where it is blocked."""
    n = len(positions)
    dist = np.full((n, n), np.inf)
    np.fill_diagonal(dist, 0.0)
    i, j = np.triu_indices(n, 1)
    free = planner.segments_valid(positions[i], positions[j]) if len(i) else np.zeros(0, dtype=bool)
    length = np.linalg.norm(positions[j] - positions[i], axis=1)
    dist[i[free], j[free]] = dist[j[free], i[free]] = length[free]
    return dist


def tour_order(dist: np.ndarray, method: str = "threshold_accepting", seed: int = 0) -> list[int]:
    """Order of nodes 0..N-1 for an open tour from node 0 over the finite (N, N) metric ``dist``.

    A dummy node joined to node 0 at no cost and to every other node at a cost larger than any tour closes the
    open tour into a cycle, so networkx's cycle heuristics solve it; the dummy is the cycle's fixed source.
    """
    import networkx as nx
    from networkx.algorithms import approximation

    n = len(dist)
    if n <= 2:
        return list(range(n))
    big = 10.0 * n * float(dist.max()) + 1.0
    graph = nx.Graph()
    graph.add_weighted_edges_from((a, b, float(dist[a, b])) for a in range(n) for b in range(a + 1, n))
    graph.add_weighted_edges_from([(n, 0, 0.0)] + [(n, b, big) for b in range(1, n)])
    cycle = approximation.greedy_tsp(graph, source=n)
    if method != "greedy":
        improve = getattr(approximation, f"{method}_tsp")
        scale = {"threshold": 0.1 * float(dist[dist > 0].mean())} if method == "threshold_accepting" else {
            "temp": float(dist[dist > 0].mean())}
        cycle = improve(graph, cycle, source=n, seed=seed, **scale)
    order = cycle[1:-1]
    return order if order[0] == 0 else order[::-1]


def leg(paths: dict, predecessors: np.ndarray, a: int, b: int) -> Path:
    """The shortest path from node ``a`` to node ``b`` through the pairwise ``paths`` (scipy predecessors)."""
    chain = [b]
    while chain[-1] != a:
        chain.append(int(predecessors[a, chain[-1]]))
    chain = chain[::-1]
    parts = [paths[u, v].waypoints if u < v else paths[v, u].waypoints[::-1]
             for u, v in zip(chain[:-1], chain[1:], strict=True)]
    waypoints = np.concatenate([parts[0]] + [p[1:] for p in parts[1:]])
    return Path(waypoints, float(np.linalg.norm(np.diff(waypoints, axis=0), axis=1).sum()))


class OfflinePlanner(Planner):
    """The offline reference (module docstring).

    scene : the :class:`~prednbv.scene.scene.Scene` it is handed (target and obstacle meshes).
    options : :class:`OfflineOptions` (None: the defaults). surface_samples : true surface samples scored.
    """

    name = "offline"

    def __init__(self, scene, options: OfflineOptions | None = None, surface_samples: int = 20000):
        if options is not None and not isinstance(options, OfflineOptions):
            raise ConfigError(f"options must be OfflineOptions, got {type(options).__name__}")
        if int(surface_samples) != surface_samples or surface_samples < 1:
            raise ConfigError(f"surface_samples must be a whole number >= 1, got {surface_samples}")
        self.scene, self.options = scene, options or OfflineOptions()
        self.samples = scene.surface_samples(int(surface_samples), seed=1)
        self.rng = np.random.default_rng(0)
        self.tour: Tour | None = None
        self.taken, self.plan_timings = 0, {}

    def reset(self, rng: np.random.Generator) -> None:
        super().reset(rng)
        self.tour, self.taken = None, 0

    def stop_reason(self, state: PlannerState, before: int, ratio: float) -> str:
        """Never the points-seen ratio: the tour is the plan, and it ends with 'tour complete' (a view of the
        cover that adds less than 5 % of the points is still needed for 95 % coverage)."""
        return ""

    def candidates(self, state: PlannerState) -> np.ndarray:
        """(K, 4, 4) every candidate view scored by the set cover, aimed at the target's centre."""
        o, scene = self.options, self.scene
        positions = sphere_views(scene.target_center, np.asarray(o.radii) * scene.target_radius, o.elevations_deg,
                                 o.azimuth_step_deg)
        if o.rings:
            positions = np.concatenate([positions, ring_candidates(self.samples, bounds=state.bounds).positions])
        positions[:, 2] = np.maximum(positions[:, 2], state.bounds[0, 2])
        inside = np.all((positions >= state.bounds[0]) & (positions <= state.bounds[1]), axis=1)
        return look_at_many(positions[inside], scene.target_center)

    def plan(self, state: PlannerState) -> Tour:
        """The whole offline plan from ``state`` (the start view taken); stage times go to ``plan_timings``."""
        t0 = time.perf_counter()
        planner = self._path_planner(state)
        poses = self.candidates(state)
        poses = poses[planner.valid(poses[:, :3, 3])]
        tolerance = self.options.visibility_tolerance or 2 * state.observed.voxel_size
        normals = sample_normals(self.scene, self.samples)
        seen = visibility(self.scene, poses, self.samples, state.sensor, tolerance, normals)
        start = visibility(self.scene, state.pose[None], self.samples, state.sensor, tolerance, normals)[0]
        coverable = start | seen.any(axis=0)
        picks = greedy_cover(seen, start, int(np.ceil(self.options.coverage * coverable.sum())))
        t1 = time.perf_counter()
        positions = np.concatenate([state.position[None], poses[picks, :3, 3]])
        dist, paths = pair_paths(planner, positions, state.plan_time)
        tour = self._tour(poses[picks], seen[picks], start, coverable, dist, paths, len(poses))
        self.plan_timings = {"scoring": t1 - t0, "path_planning": time.perf_counter() - t1}
        return tour

    def _tour(self, chosen, seen, start, coverable, dist, paths, candidates) -> Tour:
        from scipy.sparse.csgraph import shortest_path

        closure, predecessors = shortest_path(np.where(np.isfinite(dist), dist, 0.0), return_predecessors=True)
        reachable = np.flatnonzero(np.isfinite(closure[0]))  # node 0 is the start
        order = reachable[tour_order(closure[np.ix_(reachable, reachable)], self.options.tour,
                                     int(self.rng.integers(2**31)))]
        views = order[1:] - 1
        before = np.logical_or.accumulate(np.vstack([start, seen[views]]), axis=0)  # seen before each tour view
        gains = (seen[views] & ~before[:-1]).sum(axis=1).astype(np.float64)
        covered = before[-1]
        legs = [leg(paths, predecessors, int(a), int(b)) for a, b in zip(order[:-1], order[1:], strict=True)]
        return Tour(chosen[views], legs, gains, float((covered & coverable).sum() / max(coverable.sum(), 1)),
                    float(coverable.mean()), candidates)

    def _path_planner(self, state: PlannerState) -> PathPlanner:
        """RRT-Connect through the true meshes (their dense samples as obstacles) inside the flight box."""
        points = mesh_obstacles(self.scene, state.safety_radius, self.options.obstacle_density)
        return PathPlanner(None, points, state.bounds, state.safety_radius, True,
                           seed=int(self.rng.integers(2**31)), keep_free=state.position)

    def select(self, state: PlannerState) -> ViewDecision:
        timings = {}
        if self.tour is None:
            self.tour = self.plan(state)
            timings = dict(self.plan_timings)
        tour, m = self.tour, self.taken
        if m == len(tour.poses):
            return ViewDecision.none("tour complete", tour.poses, tour.gains, timings=timings)
        path = tour.legs[m]
        if np.linalg.norm(path.waypoints[0] - state.position) > 1e-6:
            raise PlanningError("the offline tour was planned from another position; reset the planner "
                                "before a new episode")
        self.taken += 1
        paths = [None] * len(tour.poses)
        paths[m] = path
        keep = np.arange(len(tour.poses)) == m
        return self.choose(tour.poses, tour.gains, paths, keep, "tour complete", timings=timings)


@register_planner("offline", options=OfflineOptions, needs="scene", predicts_with="true surface",
                  summary="the limit: the true mesh before take-off, a set cover of views flown as one short tour")
def _offline(inputs: PlannerInputs) -> OfflinePlanner:
    return OfflinePlanner(inputs.scene, inputs.options, surface_samples=inputs.surface_samples)
