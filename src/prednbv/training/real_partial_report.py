"""Real partial views reported: per-kind means, the Markdown table with its targets, the CSV, and the figure of each
view's partial, prediction and truth."""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from prednbv.errors import ConfigError
from prednbv.training.partial_metrics import THRESHOLD, Scores, nearest_distances
from prednbv.training.real_partial import SENSORS, TARGET_IMPROVED_SHARE, TARGET_RECALL_GAINED, Row, Summary, View

MEAN_FIELDS = (*Scores._fields[2:], "delta_f", "f_ceiling")
GREY, GREEN, RED, BLUE = ([0.82, 0.82, 0.82], [0.1, 0.65, 0.2], [0.85, 0.15, 0.1], [0.15, 0.35, 0.85])


def _value(row: Row, name: str) -> float:
    """A field of ``row.scores`` (``delta_f`` included) or ``f_ceiling``."""
    return row.f_ceiling if name == "f_ceiling" else getattr(row.scores, name)


def _values(rows: Sequence[Row], name: str) -> np.ndarray:
    """(len(rows),) float64 of one field (see :func:`_value`)."""
    return np.array([_value(r, name) for r in rows], dtype=np.float64)


def summarise(rows: Sequence[Row]) -> list[Summary]:
    """One :class:`Summary` per sensor present (in :data:`SENSORS` order) and one over all views (``'all'``)."""
    groups = [(s, [r for r in rows if r.sensor == s]) for s in SENSORS] + [("all", list(rows))]
    out = []
    for sensor, group in groups:
        if not group:
            continue
        means = {name: _nanmean(_values(group, name)) for name in MEAN_FIELDS}
        improved = float(np.mean(_values(group, "delta_f") > 0))
        out.append(Summary(sensor, len(group), means, improved))
    return out


def _nanmean(values: np.ndarray) -> float:
    finite = values[np.isfinite(values)]
    return float(finite.mean()) if len(finite) else float("nan")


def _fmt(value: float, digits: int = 3) -> str:
    return "—" if not np.isfinite(value) else f"{value:.{digits}f}"


TABLE_COLUMNS = {"f_partial": "F partial", "f_union": "F partial+pred", "delta_f": "ΔF",
                 "precision_predicted": "precision predicted", "unseen_share": "unseen share",
                 "recall_gained": "recall gained (unseen)", "hidden_share": "hidden share",
                 "recall_gained_hidden": "recall gained (hidden)", "f_completion": "F completion",
                 "f_ceiling": "F ceiling"}


TABLE_HEADER = "| mesh | kind | dist. (radii) | partial pts | " + " | ".join(TABLE_COLUMNS.values()) + " |"


def _table_row(label: str, kind: str, distance: str, n_partial: str, values: Sequence[float]) -> str:
    return "| " + " | ".join([label, kind, distance, n_partial, *(_fmt(v) for v in values)]) + " |"


def markdown(rows: Sequence[Row], title: str = "Real partial views (real-dev, one view per sensor)",
             threshold: float = THRESHOLD, notes: Sequence[str] = ()) -> str:
    """The real-partial table: per sensor, one line per mesh and the mean; then the issue's targets.

    Parameters
    ----------
    rows : sequence of Row
    title : str
    threshold : float
        The threshold the rows were scored at (for the caption).
    notes : sequence of str
        Extra lines (command, completer, timing) put under the title.
    """
    cols = tuple(TABLE_COLUMNS)
    lines = [f"# {title}", "", *((*notes, "") if notes else ()),
             f"Threshold t = {threshold:g} in the ground truth's unit-sphere frame ({threshold:.0%} of the object's "
             "radius). ΔF = F(partial + predicted) − F(partial). Recall gained = share of the ground truth farther "
             "than t from the partial cloud (the unseen share) that lies within t of a predicted point. "
             "Hidden = the part of the ground truth outside the sensor's field of view or out of its line of sight; "
             "recall gained (hidden) = share of it within t of a predicted point. "
             "F completion = F-score of the completer's whole output alone (as Table I). "
             "F ceiling = F-score of an independent perfect sample of the surface (what a perfect completion "
             "scores at t with this many ground-truth samples).", ""]
    summaries = {s.sensor: s for s in summarise(rows)}
    for sensor in SENSORS:
        group = [r for r in rows if r.sensor == sensor]
        if not group:
            continue
        lines += [f"## {sensor}", "", TABLE_HEADER, "|" + "---|" * (4 + len(cols))]
        for r in group:
            lines.append(_table_row(r.mesh, r.kind, f"{r.distance:.2f}", str(r.scores.n_partial),
                                    [_value(r, c) for c in cols]))
        s = summaries[sensor]
        lines.append(_table_row(f"**mean ({s.views} views)**", "", f"{np.mean([r.distance for r in group]):.2f}",
                                f"{np.mean([r.scores.n_partial for r in group]):.0f}", [s.means[c] for c in cols]))
        lines.append("")
    lines += _targets(summaries)
    return "\n".join(lines) + "\n"


def _targets(summaries: dict) -> list[str]:
    lines = ["## Targets (issue 9)", "",
             f"partial + prediction has a higher F-score than the partial alone on at least "
             f"{TARGET_IMPROVED_SHARE:.0%} of views, with mean recall of the unseen surface up by at least "
             f"{TARGET_RECALL_GAINED:.2f}.", "",
             "| views | improved share | mean recall gained | improved ≥ 80 % | recall gained ≥ 0.10 |",
             "|---|---|---|---|---|"]
    for sensor in (*SENSORS, "all"):
        if sensor in summaries:
            s = summaries[sensor]
            met = ["met" if ok else "**not met**" for ok in s.targets_met]
            lines.append(f"| {sensor} ({s.views}) | {s.improved:.3f} | {s.means['recall_gained']:.3f} | "
                         f"{met[0]} | {met[1]} |")
    return [*lines, ""]


CSV_FIELDS = ("mesh", "kind", "sensor", "distance", *Scores._fields, "delta_f", "f_ceiling")


def write_csv(rows: Sequence[Row], path) -> Path:
    """One line per view with every field of :class:`Row` and :class:`Scores` (``delta_f`` included)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(CSV_FIELDS)
        for r in rows:
            writer.writerow([r.mesh, r.kind, r.sensor, f"{r.distance:.4f}",
                             *(v if isinstance(v, int) else f"{v:.6f}" for v in r.scores),
                             f"{r.scores.delta_f:.6f}", f"{r.f_ceiling:.6f}"])
    return path


# -------------------------------------------------------------------------------------------------------- figure
def pick_meshes(rows: Sequence[Row], count: int = 3, sensor: str = "camera") -> list[str]:
    """Up to ``count`` meshes spread over ``sensor``'s ΔF: the best, the worst and evenly spaced between."""
    ranked = sorted((r for r in rows if r.sensor == sensor), key=lambda r: -r.scores.delta_f)
    if not ranked:
        return []
    picks = np.unique(np.round(np.linspace(0, len(ranked) - 1, min(count, len(ranked)))).astype(int))
    return [ranked[i].mesh for i in picks]


def _subsample(points: np.ndarray, limit: int, rng: np.random.Generator) -> np.ndarray:
    """Indices of at most ``limit`` of the (N, 3) points, drawn without replacement, sorted."""
    return np.sort(rng.choice(len(points), limit, replace=False)) if len(points) > limit else np.arange(len(points))


def figure(views: Sequence[View], path, meshes: Sequence[str] | None = None, threshold: float = THRESHOLD,
           max_points: int = 4000, dpi: int = 90) -> Path:
    """Partial cloud / predicted points / ground truth, one row per (mesh, sensor) of ``meshes``.

    Predicted points are green within t of the ground truth and red otherwise; ground-truth samples are blue where
    the partial cloud has a point within t, green where only the prediction has one and light grey where neither
    has. Default meshes: :func:`pick_meshes` on the camera views.
    """
    from prednbv.io import pyplot, save_figure

    plt = pyplot()

    meshes = list(meshes) if meshes is not None else pick_meshes([v.row for v in views])
    chosen = [v for name in meshes for v in views if v.row.mesh == name]
    if not chosen:
        raise ConfigError(f"no views of {meshes}; choose from {sorted({v.row.mesh for v in views})}")
    fig = plt.figure(figsize=(12.0, 3.6 * len(chosen)))
    rng = np.random.default_rng(0)
    for k, view in enumerate(chosen):
        for j, (points, colours, label) in enumerate(_panels(view, threshold)):
            ax = fig.add_subplot(len(chosen), 3, 3 * k + j + 1, projection="3d")
            idx = _subsample(points, max_points, rng)
            ax.scatter(*points[idx].T, c=colours[idx], s=1.5, depthshade=False, linewidths=0)
            _frame(ax, view)
            ax.set_title(label, fontsize=10)
    fig.suptitle("blue: partial cloud; predicted points green within t of the true surface, red farther; ground "
                 "truth: blue seen, green recovered by the prediction only, grey missed", fontsize=9)
    fig.subplots_adjust(left=0, right=1, bottom=0, top=1 - 0.25 / len(chosen), wspace=0, hspace=0.1)
    return save_figure(fig, path, dpi=dpi)


def _panels(view: View, threshold: float):
    """[(points (N, 3), colours (N, 3), title)] for the partial, predicted and ground-truth panels."""
    r, s = view.row, view.row.scores
    good = nearest_distances(view.predicted, view.gt) < threshold
    seen = nearest_distances(view.gt, view.partial) < threshold
    recovered = nearest_distances(view.gt, view.predicted) < threshold
    gt_colours = np.where(seen[:, None], BLUE, np.where(recovered[:, None], GREEN, GREY))
    return [(view.partial, np.tile(BLUE, (len(view.partial), 1)),
             f"{r.mesh} ({r.sensor}): partial, {s.n_partial} pts, F {s.f_partial:.3f}"),
            (view.predicted, np.where(good[:, None], GREEN, RED),
             f"predicted {s.n_predicted} pts, precision {_fmt(s.precision_predicted)}; F with partial {s.f_union:.3f}"),
            (view.gt, gt_colours, f"ground truth: unseen {s.unseen_share:.2f}, recall gained {s.recall_gained:.3f}")]


def _frame(ax, view: View) -> None:
    """Equal axes around the ground truth, seen from 60° to the side of the sensor, 25° up."""
    lo, hi = view.gt.min(axis=0), view.gt.max(axis=0)
    mid, half = (lo + hi) / 2, (hi - lo).max() / 2 * 1.05
    ax.set(xlim=(mid[0] - half, mid[0] + half), ylim=(mid[1] - half, mid[1] + half),
           zlim=(mid[2] - half, mid[2] + half))
    ax.set_box_aspect((1, 1, 1), zoom=1.3)
    ax.view_init(elev=25, azim=float(np.degrees(np.arctan2(view.eye[1], view.eye[0]))) + 60)
    ax.set_axis_off()
