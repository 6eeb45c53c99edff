"""A completer that needs no training: the symmetries of the observed cloud, mirrored into space not yet seen.

The objects a UAV inspects stand upright and are mostly built symmetric: towers, tanks, chimneys and cans turn about
a vertical axis; hulls, fuselages, buildings and boxes mirror about vertical planes. :class:`SymmetryCompleter`
looks for both in the observed cloud (world frame, Z up) and returns the cloud with its turned or mirrored copies,
following Thrun and Wegbreit, "Shape from Symmetry" (ICCV 2005): hypothesise, score by agreement where the copy
meets observed surface, keep what agrees, refine, and copy into the rest.

1. Rotation about a vertical axis (``symmetry_fit.fit_vertical_axis``): in every horizontal slice a surface of
   revolution is
   a circle about one common axis. One linear least-squares fit (each slice's own radius eliminated by centring)
   gives the axis; points off their slice's circle are trimmed and the fit repeated. The symmetry holds when most
   points lie within ``tolerance`` of their circle, the arcs span enough angle to pin the centre down, and the
   radii are of the object's size (a flat wall fits an enormous circle).
2. Reflection about vertical planes (``symmetry_fit.find_planes``): plane normals every ``180 / angles`` degrees, each
   through the middle of the cloud's extent along it. A mirrored point near observed surface agrees when it lies
   on that surface (within ``tolerance`` of the nearest observed point's tangent plane, and within the sampling
   gap of it: a point that continues a seen face past its seen edge would have been seen); mirrored points far
   from every observed point land in space not yet seen and count neither way. A hypothesis scores the share of
   agreeing points among those near observed surface; the best are refined by Gauss-Newton on the point-to-plane
   distances (symmetric ICP).
3. The judge (``complete_many(points, free_space)``: an occupancy map, or one view's
   :class:`~prednbv.completion.free_space.ViewFreeSpace`): a copied point in space a sensor saw empty is wrong.
   With a judge, a mirrored point counts against a plane only where the judge says free (not for lying past the
   sampling gap of a seen face: a LiDAR's scan lines leave gaps the judge knows were never seen), an axis is kept
   only when at most ``max_against`` of its turned points are free, and the copied points the judge says are free
   are dropped. A single view overlaps its own mirror little, so the free space is most of the evidence there is:
   with it the real-dev table's views that predict double (``benchmarks/RESULTS.md``, issue 25).
4. A witness (``witness``: an independent completer, the shipped PoinTr-C): a hypothesis too weak to stand alone
   (score at least ``witness_score``, no overlap asked) keeps the copied points the witness predicts too (within
   ``witness_radius``): two sources that agree point by point. Registered as ``symmetry_pointr``.

5. Gap filling (``fill_gap`` > 0, registered as ``symmetry_fill``): a sensor samples what it sees sparsely (a
   camera's pixels 1-3 % of the radius apart on the object, a LiDAR's channels 5-10 %), so most of the visible
   surface is farther than 1 % from every observed point. Chords between neighbouring observed points up to
   ``fill_gap`` long, sampled every ``fill_step`` (:func:`~prednbv.completion.symmetry_fit.fill_gaps`), lie within
   d² / 8ρ of a smooth surface; the judge drops the chords across silhouettes. The symmetries are found in the
   observed cloud and copy the filled one.

6. Gravity not known (``orientation='free'``, registered as ``symmetry_free``; ``'both'``: gravity first, then
   these): the hypotheses come from the cloud itself, its principal axes and those of its normals
   (:func:`~prednbv.completion.symmetry_fit.principal_directions`). An axis is sought along each, leaned until the
   slices' circles share one centre (:func:`~prednbv.completion.symmetry_fit.fit_axis`); mirror normals are the
   directions themselves and those around their great circles, refined with a free tilt. Table I's perturbation (a
   rotation about a random axis by a random angle) takes Z up away; a UAV's planner knows it.

The output is spread over the space the cloud and its copies cover
(:func:`~prednbv.completion.symmetry_fit.spread_sample`), not drawn at random: a copy made of a dense region does not
crowd a sparse one out of the ``num_points``. Observed points are returned unchanged (the same float64 values), so a
benchmark can tell prediction from echo.
"""

from __future__ import annotations

import numbers

import numpy as np
from scipy.spatial import cKDTree

from prednbv.completion.base import AGREEMENT_RADIUS, Completer, Predictions, agreement, cloud_radius, validate_points
from prednbv.completion.cloud_sampling import (
    cell_ids,
    fill_gaps,
    linearity,
    spread_sample,
)
from prednbv.completion.symmetry_fit import (
    Axis,
    fit_axis,
    fit_vertical_axis,
    frame_towards,
    principal_directions,
    reflect,
    surface,
    turn_about_axis,
)
from prednbv.completion.symmetry_planes import (
    distinct_planes,
    find_planes,
    verdict,
)
from prednbv.errors import ConfigError, check_choice

__all__ = ["SymmetryCompleter"]

#: A cloud whose neighbourhoods are this linear (:func:`~prednbv.completion.symmetry_fit.linearity`) is made of scan
#: lines: on the real-dev views a camera's 0.17-0.32, a LiDAR's 0.45-1.00.
LINES = 0.4

#: Where the hypotheses come from: ``upright`` (gravity known, Z up: a vertical axis, vertical planes), ``free`` (no
#: direction given: axes along, and mirror normals around, the cloud's own principal directions), ``both``.
ORIENTATIONS = ("upright", "free", "both")


# --------------------------------------------------------------------------------------------- completer
def copy_confidence(copies: list[np.ndarray], scores: list[float], radius: float) -> list[np.ndarray]:
    """Per-point confidence of each copy (one per accepted symmetry): its symmetry's score times the share of the
    symmetries that predict the point, its own and those of the other copies with a point within ``radius``,
    ``score · (1 + k) / K`` for K copies (one copy: its score)."""
    return [score * (1 + (agreement(copy, copies[:i] + copies[i + 1:], radius) * (len(copies) - 1))) / len(copies)
            for i, (copy, score) in enumerate(zip(copies, scores, strict=True))]


def _check_fraction(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not 0 <= value <= 1:
        raise ConfigError(f"{name} must be a number in [0, 1], got {value!r}")
    return float(value)


class SymmetryCompleter(Completer):
    """Completes a cloud with its rotational symmetry about a vertical axis or its vertical mirror planes.

    Parameters
    ----------
    num_points : int
        Points returned (the observed cloud and its copies, subsampled; fewer when there are fewer), >= 1.
    turns : int
        Copies of a rotationally symmetric cloud, turned by ``2π k / turns``, >= 2.
    tolerance : float
        Fraction of the cloud's radius a point may lie off its circle and still be on the surface of revolution
        (default 0.5 %: half the F-score threshold, so the copies stay within it); at least a judge's voxel
        (:meth:`metres`).
    min_rotation_score : float
        Share of points that must lie on the surface of revolution, in [0, 1].
    min_span_deg : float
        Median angle the slices' arcs must cover about the axis (a short arc pins no centre down).
    min_plane_score, min_plane_support, min_plane_new : float
        A plane is kept when, of the mirrored points near observed surface, at least ``min_plane_score`` lie on it,
        at least ``min_plane_support`` of all mirrored points do, and at least ``min_plane_new`` land in space not
        yet seen (a plane that maps the view onto itself predicts nothing); in [0, 1].
    max_against : float
        With a judge, the largest share of an axis's turned points that may lie in space seen empty, in [0, 1].
    witness : Completer, optional
        An independent completer (the shipped PoinTr-C): hypotheses too weak to stand alone (:meth:`witnessed`) keep
        the copied points it predicts too, within ``witness_radius``.
    witness_score : float
        The score (plane or axis) a hypothesis needs when the witness confirms its copies point by point; support
        is not required; in [0, 1].
    witness_radius : float
        Fraction of the cloud's radius within which the witness must place a point to confirm a copied one
        (default 1 %: twice ``tolerance``, the F-score's threshold), in (0, 1).
    sample_points : int
        Observed points mirrored to score each plane hypothesis.
    plane_offsets : sequence of float
        Offsets of the plane hypotheses, fractions of the cloud's extent along each normal about its middle
        (:func:`~prednbv.completion.symmetry_fit.find_planes`; planes near the edges buy nothing on real-dev:
        ``benchmarks/RESULTS.md``, issue 25).
    fill_step, fill_gap : float
        Gap filling (class notes, 5): chords between observed points up to ``fill_gap`` of the cloud's radius long
        (0: no filling), sampled every ``fill_step`` of it; in (0, 1) and [0, 1].
    fill_neighbours : int
        Nearest neighbours of each observed point that a chord may join, >= 1.
    line_fill_gap : float, optional
        ``fill_gap`` for a cloud made of scan lines (a LiDAR's: :func:`~prednbv.completion.symmetry_fit.linearity`
        above :data:`LINES`), whose lines lie farther apart than a camera's pixels; default ``fill_gap``.
    orientation : {'upright', 'free', 'both'}
        Where the hypotheses come from (:data:`ORIENTATIONS`): ``upright`` assumes gravity along Z (a UAV knows it);
        ``free`` assumes no direction (Table I's perturbed objects, turned at random): axes are sought along the
        cloud's principal directions and those of its normals and leaned until the slices share a centre
        (:func:`~prednbv.completion.symmetry_fit.fit_axis`), mirror normals around their great circles and tilted
        freely; ``both`` keeps the upright hypotheses first (gravity known) and adds the free ones: a free axis
        where no vertical one passes, free planes after the vertical ones that pass.
    pole_angles : int
        Mirror normals tried around each pole's great circle (``orientation`` free or both), >= 1.
    lean_points : int
        Points (every k-th) on which each pole's axis is leaned and screened; the best is fitted on all, >= 8.
    fit_filled : bool
        Find the symmetries in the cloud with its gaps filled, not in the observed points alone (measured on Table I,
        not kept: ``benchmarks/RESULTS.md``, issue 25).
    seed : int
        Seed of the subsampling: one cloud and one seed give one completion.

    Notes
    -----
    :meth:`complete_many` returns one prediction whose agreement is a confidence: a copied point carries the score of
    the symmetry that made it times the share of the accepted symmetries that predict it (:func:`copy_confidence`),
    an observed or filled point the best symmetry's score. A cloud with no symmetry comes back alone (with its filled
    gaps) with confidence 0: the completer says it predicts nothing, and the robust planner then ranks by its map alone
    (:meth:`~prednbv.planning.prednbv.robust.PredNBVPlanner.predicts`).
    """

    def __init__(self, num_points: int = 4096, turns: int = 24, tolerance: float = 0.005,
                 min_rotation_score: float = 0.6, min_span_deg: float = 60.0, min_plane_score: float = 0.8,
                 min_plane_support: float = 0.2, min_plane_new: float = 0.05, max_against: float = 0.1,
                 witness: Completer | None = None, witness_score: float = 0.3, witness_radius: float = 0.01,
                 sample_points: int = 300, plane_offsets=(0.0,), fill_step: float = 0.01, fill_gap: float = 0.0,
                 fill_neighbours: int = 32, line_fill_gap: float | None = None, orientation: str = "upright",
                 fit_filled: bool = False, pole_angles: int = 18, lean_points: int = 1024, seed: int = 0):
        if isinstance(num_points, bool) or not isinstance(num_points, (int, np.integer)) or num_points < 1:
            raise ConfigError(f"num_points must be an integer >= 1, got {num_points!r}")
        if isinstance(turns, bool) or not isinstance(turns, (int, np.integer)) or turns < 2:
            raise ConfigError(f"turns must be an integer >= 2 (copies about the axis), got {turns!r}")
        if not (isinstance(tolerance, numbers.Real) and 0 < tolerance < 1):
            raise ConfigError(f"tolerance must be in (0, 1) (a fraction of the cloud's radius), got {tolerance!r}")
        self.num_points, self.turns, self.tolerance = int(num_points), int(turns), float(tolerance)
        self.min_rotation_score = _check_fraction("min_rotation_score", min_rotation_score)
        self.min_plane_score = _check_fraction("min_plane_score", min_plane_score)
        self.min_plane_support = _check_fraction("min_plane_support", min_plane_support)
        self.min_plane_new = _check_fraction("min_plane_new", min_plane_new)
        self.min_span_deg, self.sample_points, self.seed = float(min_span_deg), int(sample_points), int(seed)
        self.max_against = _check_fraction("max_against", max_against)
        if witness is not None and not isinstance(witness, Completer):
            raise ConfigError(f"witness must be a Completer (e.g. the shipped PoinTr-C), got {type(witness).__name__}")
        self.witness, self.witness_score = witness, _check_fraction("witness_score", witness_score)
        if not (isinstance(witness_radius, numbers.Real) and 0 < witness_radius < 1):
            raise ConfigError(f"witness_radius must be in (0, 1) (a fraction of the cloud's radius), got "
                              f"{witness_radius!r}")
        self.witness_radius = float(witness_radius)
        self.plane_offsets = tuple(float(v) for v in plane_offsets)
        if not (isinstance(fill_step, numbers.Real) and 0 < fill_step < 1):
            raise ConfigError(f"fill_step must be in (0, 1) (a fraction of the cloud's radius), got {fill_step!r}")
        self.fill_step, self.fill_gap = float(fill_step), _check_fraction("fill_gap", fill_gap)
        if isinstance(fill_neighbours, bool) or not isinstance(fill_neighbours, (int, np.integer)) \
                or fill_neighbours < 1:
            raise ConfigError(f"fill_neighbours must be an integer >= 1, got {fill_neighbours!r}")
        self.fill_neighbours = int(fill_neighbours)
        self.line_fill_gap = self.fill_gap if line_fill_gap is None else _check_fraction("line_fill_gap", line_fill_gap)
        self.orientation = check_choice("orientation", orientation, ORIENTATIONS, ConfigError)
        self.fit_filled = bool(fit_filled)
        for name, value, least in (("pole_angles", pole_angles, 1), ("lean_points", lean_points, 8)):
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < least:
                raise ConfigError(f"{name} must be an integer >= {least}, got {value!r}")
        self.pole_angles, self.lean_points = int(pole_angles), int(lean_points)

    def complete(self, points: np.ndarray) -> np.ndarray:
        """(N, 3) float64 world -> (M, 3) float64 world, M <= num_points: observed points and symmetric copies."""
        return self.complete_many(points).cloud

    def complete_many(self, points: np.ndarray, free_space=None) -> Predictions:
        """One prediction and its per-point confidence in [0, 1] (see the class notes); ``free_space`` (anything
        with ``is_free((Q, 3)) -> (Q,) bool``: an occupancy map, a :class:`~prednbv.completion.free_space.
        ViewFreeSpace`) judges every hypothesis and drops the copied points it contains."""
        pts = validate_points(points, what="observed cloud")
        rng = np.random.default_rng(self.seed)
        filled = self.filled(pts, rng, free_space)
        source = np.concatenate([pts, filled])
        if len(source) > self.num_points:
            source = source[spread_sample(source, self.num_points, rng)]
        copies, scores = self.copies(source if self.fit_filled else pts, rng, free_space, source)
        if self.witness is not None:
            more, more_scores = self.witnessed(pts, rng, copies, free_space, source)
            copies, scores = copies + more, scores + more_scores
        if free_space is not None:  # the judge drops copied points in space seen empty, and copies it empties
            judged = [c[~np.asarray(free_space.is_free(c), dtype=bool)] for c in copies]
            copies, scores = [c for c in judged if len(c)], [v for c, v in zip(judged, scores, strict=True) if len(c)]
        confidence = copy_confidence(copies, scores, AGREEMENT_RADIUS * cloud_radius(pts))
        cloud = np.concatenate([pts, filled, *copies])
        seen = max(scores, default=0.0)
        confidence = np.concatenate([np.full(len(pts) + len(filled), seen), *confidence])
        if len(cloud) > self.num_points:
            keep = spread_sample(cloud, self.num_points, rng)
            cloud, confidence = cloud[keep], confidence[keep]
        return Predictions((cloud,), confidence)

    def filled(self, points: np.ndarray, rng: np.random.Generator, free_space=None) -> np.ndarray:
        """(F, 3) points in the gaps of the observed (N, 3) cloud (:func:`~prednbv.completion.symmetry_fit.fill_gaps`,
        ``fill_step`` apart across gaps up to ``fill_gap`` of the radius), less those ``free_space`` holds, at most
        ``num_points`` spread over them; none when ``fill_gap`` is 0."""
        radius = cloud_radius(points) if len(points) >= 8 else 0.0
        if not (self.fill_gap > 0 and radius > 0):
            return np.zeros((0, 3))
        step = self.fill_step * radius
        thinned = points[np.unique(cell_ids(points, step), return_index=True)[1]]  # a LiDAR's lines: no gaps along
        gap = self.line_fill_gap if linearity(thinned) > LINES else self.fill_gap
        filled = fill_gaps(thinned, step, gap * radius, self.fill_neighbours)
        filled = filled[np.unique(cell_ids(filled, step), return_index=True)[1]]
        if len(filled) > 2 * self.num_points:
            filled = filled[spread_sample(filled, 2 * self.num_points, rng)]
        if free_space is not None and len(filled):
            filled = filled[~np.asarray(free_space.is_free(filled), dtype=bool)]
        return filled[spread_sample(filled, self.num_points, rng)] if len(filled) > self.num_points else filled

    def copies(self, points: np.ndarray, rng: np.random.Generator, free_space=None,
               source: np.ndarray | None = None) -> tuple[list[np.ndarray], list[float]]:
        """The symmetric copies of a (N, 3) cloud and each copy's score: turned copies, else mirrored ones. The
        symmetries are found in ``points``; what is copied is ``source`` (default ``points``; the cloud with its
        gaps filled), for an axis the part of it within ``tolerance`` of the axis's inliers."""
        if len(points) < 8:
            return [], []
        radius = cloud_radius(points)
        if not radius > 0:
            return [], []
        source = points if source is None else source
        surf = surface(points)
        poles = principal_directions(points, surf.normals) if self.orientation != "upright" else None
        axis = self.rotation(points, radius, surf, free_space, poles)
        if axis is not None:
            near = cKDTree(points[axis.inliers]).query(source, distance_upper_bound=self.fill_step * radius)[0]
            inliers = source[np.isfinite(near)]
            turns = np.arange(1, self.turns) * 2 * np.pi / self.turns
            return [np.concatenate([turn_about_axis(inliers, axis.centre, a, axis.frame) for a in turns])], \
                [axis.score]
        return self.mirrors(points, rng, surf, free_space, source, poles)

    def witnessed(self, points: np.ndarray, rng: np.random.Generator, accepted: list[np.ndarray],
                  free_space=None, source: np.ndarray | None = None) -> tuple[list[np.ndarray], list[float]]:
        """The copies of hypotheses scoring at least ``witness_score`` (no support asked), each cut to the points
        the witness's completion (less what ``free_space`` holds) has a point near, and to those no ``accepted``
        copy already holds; with their hypotheses' scores."""
        weak = SymmetryCompleter(turns=self.turns, tolerance=self.tolerance, min_rotation_score=self.witness_score,
                                 min_span_deg=self.min_span_deg, min_plane_score=self.witness_score,
                                 min_plane_support=0.0, min_plane_new=self.min_plane_new,
                                 max_against=self.max_against, sample_points=self.sample_points,
                                 plane_offsets=self.plane_offsets, orientation=self.orientation,
                                 pole_angles=self.pole_angles, lean_points=self.lean_points)
        copies, scores = weak.copies(points, rng, free_space, source)
        seen = np.asarray(self.witness.complete(points), dtype=np.float64) if copies else np.zeros((0, 3))
        if free_space is not None:
            seen = seen[~np.asarray(free_space.is_free(seen), dtype=bool)]
        if not len(seen):
            return [], []
        held, radius = [np.concatenate(accepted)] if accepted else [], self.witness_radius * cloud_radius(points)
        kept = [c[(agreement(c, [seen], radius) > 0) & (agreement(c, held, 1e-9) == 0 if held else True)]
                for c in copies]
        return [c for c in kept if len(c)], [v for c, v in zip(kept, scores, strict=True) if len(c)]

    def metres(self, radius: float, free_space=None) -> float:
        """The tolerance in metres for a cloud of ``radius``: ``tolerance · radius``, and at least one voxel of a
        judge that decides per voxel (its ``resolution``, an occupancy map's): a copy that voxel-filtered points
        place within a voxel of the surface is where the map can tell it from the surface no finer."""
        return max(self.tolerance * radius, float(getattr(free_space, "resolution", 0.0)))

    def rotation(self, points: np.ndarray, radius: float, surf=None, free_space=None,
                 poles: np.ndarray | None = None) -> Axis | None:
        """The axis the cloud turns about: the vertical one (``orientation`` upright or both), else the one along
        ``poles`` (K, 3) (free or both) of the two that score best on at most ``lean_points`` of the points, the
        first that passes when fitted on all of them; None when neither passes the thresholds (with
        ``free_space``: also when more than ``max_against`` of the turned points are against the evidence)."""
        tolerance = self.metres(radius, free_space)
        if self.orientation != "free":
            axis = fit_vertical_axis(points, tolerance, self.slice_height(points, tolerance))
            axis = self.checked(points, axis, radius, surf, tolerance, free_space)
            if axis is not None or poles is None:  # gravity first
                return axis
        few = points[::max(1, -(-len(points) // self.lean_points))]  # each pole screened on every k-th point
        screened = [fit_axis(few, pole, tolerance, self.slice_height(few @ frame_towards(pole).T, tolerance))
                    for pole in (() if poles is None else poles)]
        for best in sorted((a for a in screened if a is not None), key=lambda a: -a.score)[:2]:
            local = points @ best.frame.T  # the two best screened axes, fitted on all points
            axis = fit_vertical_axis(local, tolerance, self.slice_height(local, tolerance))
            axis = self.checked(points, None if axis is None else axis._replace(frame=best.frame), radius, surf,
                                tolerance, free_space)
            if axis is not None:
                return axis
        return None

    @staticmethod
    def slice_height(points: np.ndarray, tolerance: float) -> float:
        """Height of an axis fit's slices: a 40th of the cloud's height, at least twice the tolerance."""
        return max(float(np.ptp(points[:, 2])) / 40, 2 * tolerance)

    def checked(self, points: np.ndarray, axis: Axis | None, radius: float, surf, tolerance: float,
                free_space=None) -> Axis | None:
        """``axis`` if it passes the thresholds (score, span, radius and centre of the object's size; with
        ``free_space`` at most ``max_against`` of its turned points against the evidence), else None."""
        if axis is None or axis.score < self.min_rotation_score or axis.span_deg < self.min_span_deg:
            return None
        local = points if axis.frame is None else points @ axis.frame.T
        centroid_gap = np.linalg.norm(local[:, :2].mean(axis=0) - axis.centre)
        if not (axis.radius < 2 * radius and centroid_gap < 2 * radius):
            return None
        if free_space is None:
            return axis
        inliers = points[axis.inliers]
        sample = inliers[np.linspace(0, len(inliers) - 1, min(self.sample_points, len(inliers))).astype(int)]
        turned = np.concatenate([turn_about_axis(sample, axis.centre, 2 * np.pi * k / self.turns, axis.frame)
                                 for k in range(1, self.turns)])
        against = verdict(turned, surf, tolerance, free_space).against.mean()
        return axis if against <= self.max_against else None

    def passing(self, planes: list) -> list:
        """The distinct ``planes`` (best first) that pass the thresholds (score, support and new)."""
        return [p for p in distinct_planes(planes) if p.score >= self.min_plane_score
                and p.support >= self.min_plane_support and p.new >= self.min_plane_new]

    def mirrors(self, points: np.ndarray, rng: np.random.Generator, surf=None, free_space=None,
                source: np.ndarray | None = None, poles: np.ndarray | None = None) \
            -> tuple[list[np.ndarray], list[float]]:
        """Copies of ``source`` (default ``points``) mirrored in up to two distinct planes of ``points`` that pass
        the thresholds, and in both together: vertical planes (``orientation`` upright or both), then planes
        around ``poles`` (K, 3) (free or both)."""
        surf = surface(points) if surf is None else surf
        sample = points[rng.choice(len(points), min(self.sample_points, len(points)), replace=False)]
        tolerance = self.metres(cloud_radius(points), free_space)
        planes = [] if self.orientation == "free" else self.passing(
            find_planes(surf, sample, tolerance, offsets=self.plane_offsets, free_space=free_space))
        if poles is not None:  # gravity first: free planes after the vertical ones, none within 20° of one
            planes = distinct_planes(planes + self.passing(
                find_planes(surf, sample, tolerance, angles=self.pole_angles, offsets=self.plane_offsets,
                            free_space=free_space, poles=poles)))
        planes = planes[:2]
        copies = [reflect(points if source is None else source, p.normal, p.offset) for p in planes]
        scores = [p.score for p in planes]
        if len(planes) == 2:
            copies.append(reflect(copies[0], planes[1].normal, planes[1].offset))
            scores.append(planes[0].score * planes[1].score)
        return copies, scores
