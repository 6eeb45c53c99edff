"""Table I of the paper on held-out objects: each model without and with perturbation, per class and mean.

Protocol (what ``prednbv evaluate`` runs)
-----------------------------------------
- Test objects: the ``test`` split of a PCN-layout dataset (objects never seen in training), view 00 of each
  partial folder: ``partial`` (depth camera) and ``partial_lidar`` (LiDAR), reported separately.
- Without perturbation the object is in its canonical frame. With perturbation it is rotated about a random axis by
  an angle uniform in [0, 360°] and translated uniformly in a ball of radius 0.5 (the last curriculum stage),
  with the same draw for every model (seeded by the object's index).
- Each model receives the partial cloud the way it was trained (its checkpoint's ``train_config``): ``canonical``
  models (PoinTr) get it as it lies; ``partial`` models (PoinTr-C) get it normalised by its own centroid and radius,
  as Pred-NBV's completer does; an official checkpoint without a training config counts as ``canonical``.
  ``--frame`` forces one frame for all models.
- A completer by name (``--completer symmetry``, :func:`~prednbv.completion.registry.make_completer`) gets the
  partial's points as they lie (Z up, metres of the unit-sphere frame; perturbed: rotated and moved), through
  :meth:`~prednbv.completion.base.Completer.complete`, as the planner calls it; no view's free space is known here.
  A completer that returns no points is scored on the points it was given.
- Metrics (:func:`prednbv.completion.metrics.compute_metrics`, batch size 1): F-score@1 %, CD-ℓ1 ×1000, CD-ℓ2 ×1000,
  on the fine output mapped back to the canonical unit-sphere frame, against all 16384 ground-truth points.
  Class mean = mean over its objects; overall = mean over class means (the official aggregation).
"""

from __future__ import annotations

import csv
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
import torch

from prednbv.completion.base import Completer
from prednbv.errors import ConfigError, check_choice
from prednbv.training import curriculum as cur
from prednbv.training.data import CAMERA_DIR, LIDAR_DIR

METRICS = ("F-Score", "CDL1", "CDL2")
SENSORS = {"camera": CAMERA_DIR, "lidar": LIDAR_DIR}


@dataclass
class Model:
    """A model under evaluation: its label, network and input recipe."""

    label: str
    net: torch.nn.Module | None
    frame: str
    sampling: str
    n_points: int
    completer: Completer | None = None
    """A completer by name in place of ``net`` (see the module's protocol)."""


def load_model(path, label: str | None = None, frame: str | None = None) -> Model:
    """Load a checkpoint with :func:`~prednbv.completion.load_pointr` and its input recipe from ``train_config``."""
    from prednbv.completion import load_pointr
    from prednbv.completion.checkpoint import read_checkpoint

    ckpt = read_checkpoint(path)
    tc = ckpt.get("train_config") or {}
    net = load_pointr(path, ckpt.get("config") or tc.get("model"))
    default = "PoinTr-C" if tc.get("curriculum") else "PoinTr"
    return Model(label or default, net, frame or tc.get("input_frame", "canonical"),
                 tc.get("sampling", "zero_pad"), int(tc.get("n_points", 2048)))


def named_completer(name: str) -> Model:
    """The registered completer ``name`` as a model under evaluation (ConfigError for an unknown name)."""
    from prednbv.completion.registry import make_completer

    return Model(name, None, "canonical", "zero_pad", 2048, make_completer(name).completer)


def load_models(paths: Sequence[str], labels: Sequence[str | None], frames: Sequence[str | None],
                completers: Sequence[str] = ()) -> list[Model]:
    """The named completers, then each checkpoint with its label and input frame (None: its own)."""
    return [*map(named_completer, completers),
            *(load_model(p, lab, fr) for p, lab, fr in zip(paths, labels, frames, strict=True))]


class Row(NamedTuple):
    """One evaluated (model, sensor, perturbation, object)."""

    model: str
    sensor: str
    perturbed: bool
    taxonomy: str
    model_id: str
    metrics: dict


def _input(model: Model, partial: np.ndarray, index: int, seed: int) -> torch.Tensor:
    from prednbv.training.datasets import RandomSamplePoints, UpSamplePoints

    sampler = (RandomSamplePoints if model.sampling == "zero_pad" else UpSamplePoints)(model.n_points)
    return torch.from_numpy(sampler(partial, np.random.default_rng([seed, index])).astype(np.float32))


def prepare(model: Model, partial: torch.Tensor, gt: torch.Tensor, perturbed: bool, index: int, seed: int,
            perturbation: tuple[float, float]) -> cur.Perturbed:
    """One object's (1, N, 3) input in the model's frame, perturbed with the object's own draw when asked."""
    if not perturbed:
        return cur.to_input_frame(partial[None], gt[None], model.frame)
    gen = torch.Generator().manual_seed(int(seed) * 1_000_003 + int(index))
    rot, trans = perturbation
    # translate before the frame change: the object moved relative to its canonical frame
    rotation = cur.random_rotations(1, rot, gen)
    shift = cur.random_translations(1, trans, gen)
    p = partial[None] @ rotation.transpose(1, 2)
    p = torch.where(cur.valid_rows(partial[None]).unsqueeze(-1), p + shift[:, None], p)
    g = gt[None] @ rotation.transpose(1, 2) + shift[:, None]
    return cur.to_input_frame(p, g, model.frame)


@torch.no_grad()
def run_model(model: Model, batches: list[cur.Perturbed]) -> list[tuple[dict, np.ndarray]]:
    """Metrics and the canonical-frame fine prediction of each prepared (1, N, 3) input."""
    from prednbv.completion.metrics import compute_metrics

    out = []
    for batch in batches:
        fine = _complete(model.completer, batch.partial) if model.completer else model.net(batch.partial)[1]
        pred, gt = batch.norm.to_canonical(fine), batch.norm.to_canonical(batch.gt)
        out.append((compute_metrics(pred, gt), pred[0].numpy()))
    return out


def _complete(completer: Completer, partial: torch.Tensor) -> torch.Tensor:
    """(1, K, 3) prediction of a completer from a (1, N, 3) zero-padded input (its points, if it predicts none)."""
    points = partial[0][cur.valid_rows(partial)[0]].double().numpy()
    cloud = np.asarray(completer.complete(points), dtype=np.float64)
    return torch.from_numpy(cloud if len(cloud) else points).float()[None]


def evaluate(models: Sequence[Model], root, split: str = "test", sensors: Sequence[str] = ("camera", "lidar"),
             max_per_class: int = 0, seed: int = 0, perturbation: tuple[float, float] = cur.PAPER_STAGES[-1],
             keep_predictions: int = 0, progress: bool = True):
    """Evaluate every model on every (sensor, perturbation) condition.

    Returns
    -------
    rows : list of Row
    examples : dict (sensor, perturbed, index) -> {'input', 'gt', <label>: prediction} in the canonical frame for the
        first ``keep_predictions`` objects of each class (for the figure)
    names : dict taxonomy id -> class name
    """
    from tqdm import tqdm

    from prednbv.training.datasets import PCNDataset

    rows, examples, names = [], {}, {}
    for sensor in sensors:
        if sensor not in SENSORS:
            raise ConfigError(f"unknown sensor {sensor!r}; choose from {list(SENSORS)}")
        data = PCNDataset(root, split, partial_dirs=(SENSORS[sensor],), mirror_axes=None, complete_points=None)
        names.update(data.taxonomy_names)
        chosen = _per_class(data.items, max_per_class)
        bar = tqdm(chosen, desc=f"evaluate {sensor}", unit="obj", disable=not progress, dynamic_ncols=True)
        for rank, index in bar:
            raw_partial, raw_gt = data.load(index, 0)
            tid, mid = data.items[index]
            gt = torch.from_numpy(raw_gt)
            for perturbed in (False, True):
                key = (sensor, perturbed, index)
                for model in models:
                    partial = _input(model, raw_partial, index, seed)
                    batch = prepare(model, partial, gt, perturbed, index, seed, perturbation)
                    (metrics, pred), = run_model(model, [batch])
                    rows.append(Row(model.label, sensor, perturbed, tid, mid, metrics))
                    if rank < keep_predictions:
                        ex = examples.setdefault(key, {"gt": batch.norm.to_canonical(batch.gt)[0].numpy(),
                                                        "class": names[tid], "model_id": mid})
                        inp = batch.norm.to_canonical(batch.partial)[0].numpy()
                        ex.setdefault("input", inp[np.abs(batch.partial[0].numpy()).sum(1) > 0])
                        ex[model.label] = pred
    return rows, examples, names


def _evaluate_sensor(paths: Sequence[str], labels: Sequence[str | None], frames: Sequence[str | None], root,
                     split: str, sensor: str, max_per_class: int, seed: int, keep_predictions: int, threads: int,
                     completers: Sequence[str]):
    """One sensor in a worker process: load the models there and run :func:`evaluate`."""
    if threads:
        torch.set_num_threads(threads)
    models = load_models(paths, labels, frames, completers)
    return evaluate(models, root, split, (sensor,), max_per_class, seed, keep_predictions=keep_predictions,
                    progress=False)


def evaluate_checkpoints(paths: Sequence[str], labels: Sequence[str | None], frames: Sequence[str | None], root,
                         split: str = "test", sensors: Sequence[str] = ("camera", "lidar"), max_per_class: int = 0,
                         seed: int = 0, keep_predictions: int = 1, processes: int = 1, threads: int = 0,
                         completers: Sequence[str] = ()):
    """:func:`evaluate` of the named ``completers`` and the checkpoint paths (one label and input frame, or None,
    per path), one sensor per worker process when ``processes > 1``. ConfigError for a negative count, fewer than
    one process or an unknown completer."""
    check_counts(max_per_class=max_per_class, keep_predictions=keep_predictions, threads=threads)
    if processes < 1:
        raise ConfigError(f"processes must be at least 1, got {processes}")
    if processes == 1 or len(sensors) == 1:
        if threads:
            torch.set_num_threads(threads)
        models = load_models(paths, labels, frames, completers)
        return evaluate(models, root, split, sensors, max_per_class, seed, keep_predictions=keep_predictions)
    import multiprocessing as mp

    from prednbv.completion.registry import COMPLETERS

    for name in completers:  # an unknown name fails here, not in a worker
        check_choice("completer", name, tuple(COMPLETERS), ConfigError)
    jobs = [(list(paths), list(labels), list(frames), str(root), split, s, max_per_class, seed, keep_predictions,
             threads, list(completers)) for s in sensors]
    with mp.get_context("spawn").Pool(min(processes, len(sensors))) as pool:
        parts = pool.starmap(_evaluate_sensor, jobs)
    rows, examples, names = [], {}, {}
    for r, e, n in parts:
        rows += r
        examples.update(e)
        names.update(n)
    return rows, examples, names


def check_counts(**counts: int) -> None:
    """ConfigError naming the first count that is not a whole number >= 0 (0 means all / none / default)."""
    for name, value in counts.items():
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise ConfigError(f"{name} must be a whole number >= 0, got {value!r}")


def _per_class(items: list[tuple[str, str]], max_per_class: int) -> list[tuple[int, int]]:
    """(rank within class, index) of the first ``max_per_class`` items of each class (0 = all)."""
    seen: dict[str, int] = defaultdict(int)
    out = []
    for index, (tid, _) in enumerate(items):
        if max_per_class and seen[tid] >= max_per_class:
            continue
        out.append((seen[tid], index))
        seen[tid] += 1
    return out


# ------------------------------------------------------------------------------------------------------------------
# Aggregation and reports
# ------------------------------------------------------------------------------------------------------------------


def aggregate(rows: Sequence[Row]) -> dict[tuple[str, str, bool], dict[str, dict[str, float]]]:
    """(model, sensor, perturbed) -> {class id or 'mean': {metric: value, 'n': count}} (mean over class means)."""
    groups: dict = defaultdict(lambda: defaultdict(list))
    for r in rows:
        groups[(r.model, r.sensor, r.perturbed)][r.taxonomy].append(r.metrics)
    out = {}
    for key, per_class in groups.items():
        table = {tid: {m: float(np.mean([x[m] for x in ms])) for m in METRICS} | {"n": len(ms)}
                 for tid, ms in sorted(per_class.items())}
        table["mean"] = {m: float(np.mean([table[t][m] for t in per_class])) for m in METRICS}
        table["mean"]["n"] = sum(len(ms) for ms in per_class.values())
        out[key] = table
    return out


def write_csv(path: Path, summary: dict, names: dict[str, str]) -> Path:
    """One row per (model, sensor, perturbation, class|mean) with F-Score, CDL1, CDL2 (×1000) and n."""
    with open(path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["model", "sensor", "perturbation", "class", "n", *METRICS])
        for (model, sensor, perturbed), table in summary.items():
            for tid, vals in table.items():
                writer.writerow([model, sensor, int(perturbed), names.get(tid, tid), vals["n"],
                                 *(f"{vals[m]:.4f}" for m in METRICS)])
    return path


def markdown(summary: dict, names: dict[str, str], labels: Sequence[str]) -> str:
    """Table I (means) per sensor, the PoinTr-C/PoinTr F-score ratio, and per-class tables."""
    lines = []
    for sensor in sorted({k[1] for k in summary}):
        lines += [f"### {sensor}: mean over classes", "",
                  "| Perturbation | Approach | F-Score ↑ | CD-ℓ1 ×1000 ↓ | CD-ℓ2 ×1000 ↓ |", "|---|---|---|---|---|"]
        for perturbed in (False, True):
            for label in labels:
                m = summary.get((label, sensor, perturbed), {}).get("mean")
                if m:
                    lines.append(f"| {'✓' if perturbed else '✗'} | {label} | {m['F-Score']:.3f} | {m['CDL1']:.3f} | "
                                 f"{m['CDL2']:.3f} |")
        lines += ["", *_ratios(summary, sensor, labels), ""]
        lines += _per_class_table(summary, names, labels, sensor)
    return "\n".join(lines) + "\n"


def _ratios(summary: dict, sensor: str, labels: Sequence[str]) -> list[str]:
    """F-score ratio of the last model (PoinTr-C) to each other one, without and with perturbation."""
    out = []
    for other in labels[:-1]:
        for perturbed in (False, True):
            a, b = (summary.get((lab, sensor, perturbed), {}).get("mean") for lab in (other, labels[-1]))
            if a and b and a["F-Score"] > 0:
                out.append(f"- F-score ratio {labels[-1]} / {other} {'with' if perturbed else 'without'} "
                           f"perturbation: {b['F-Score'] / a['F-Score']:.3f}")
    return out


def _per_class_table(summary: dict, names: dict, labels: Sequence[str], sensor: str) -> list[str]:
    classes = sorted({t for k, tab in summary.items() if k[1] == sensor for t in tab if t != "mean"})
    head = "| Perturbation | Approach | " + " | ".join(names.get(t, t) for t in classes) + " |"
    lines = [f"#### {sensor}: F-Score / CD-ℓ1 ×1000 per class", "", head, "|---|---|" + "---|" * len(classes)]
    for perturbed in (False, True):
        for label in labels:
            tab = summary.get((label, sensor, perturbed))
            if tab:
                cells = " | ".join(f"{tab[t]['F-Score']:.3f} / {tab[t]['CDL1']:.1f}" for t in classes)
                lines.append(f"| {'✓' if perturbed else '✗'} | {label} | {cells} |")
    return [*lines, ""]


def figure(path: Path, examples: dict, labels: Sequence[str], max_rows: int = 6) -> Path:
    """PNG grid: one row per example (perturbed camera and LiDAR cases first), columns input, models, ground truth."""
    from prednbv.io import pyplot, save_figure

    plt = pyplot()

    keys = sorted(examples, key=lambda k: (not k[1], k[0] != "lidar", k[2]))
    keys = _interleave(keys, max_rows)
    cols = ["input", *labels, "gt"]
    fig = plt.figure(figsize=(3.0 * len(cols), 3.0 * len(keys)))
    for r, key in enumerate(keys):
        ex = examples[key]
        for c, col in enumerate(cols):
            ax = fig.add_subplot(len(keys), len(cols), r * len(cols) + c + 1, projection="3d")
            pts = ex.get(col)
            if pts is not None and len(pts):
                pts = pts[np.random.default_rng(0).permutation(len(pts))[:4096]]
                ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], s=0.3, c=pts[:, 2], cmap="viridis")
            ax.set_xlim(-1.2, 1.2)
            ax.set_ylim(-1.2, 1.2)
            ax.set_zlim(-1.2, 1.2)
            ax.set_axis_off()
            title = col if r == 0 else ""
            if c == 0:
                title = f"{ex['class']} ({key[0]}, {'perturbed' if key[1] else 'canonical'})\n" + title
            ax.set_title(title, fontsize=8)
    fig.tight_layout()
    return save_figure(fig, path, dpi=110)


def _interleave(keys: list, max_rows: int) -> list:
    """Up to ``max_rows`` keys, mixing sensors and perturbation so the LiDAR case is always shown."""
    buckets: dict = defaultdict(list)
    for k in keys:
        buckets[(k[1], k[0])].append(k)
    order = [buckets[b] for b in sorted(buckets, key=lambda b: (not b[0], b[1] != "lidar"))]
    out = []
    while len(out) < max_rows and any(order):
        for bucket in order:
            if bucket and len(out) < max_rows:
                out.append(bucket.pop(0))
    return out


def write_report(out_dir, rows, examples, names, labels) -> dict[str, Path]:
    """Write ``table_i.csv``, ``table_i.md`` and ``predictions.png`` under ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summary = aggregate(rows)
    paths = {"csv": write_csv(out / "table_i.csv", summary, names)}
    (out / "table_i.md").write_text(markdown(summary, names, labels))
    paths["markdown"] = out / "table_i.md"
    if examples:
        paths["figure"] = figure(out / "predictions.png", examples, labels)
    return paths
