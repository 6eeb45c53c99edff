"""The tour (issue 24) against a whole suite's saved planners, and where its metres go beside the default's.

``suite``: the must-hold figures for ``prednbv-tour`` episodes gathered from several benchmark folders (the same
object and seed in two folders must be the same episode) against the other planners' rows of the suite's
``episodes.csv`` (``benchmarks/SUITE/episodes.csv``: five seeds of every object): mean coverage and distance, the
AUC over distance (each object's longest flight of every planner, the tour included: a saved planner's AUC is
stretched over the longer span holding its final coverage), coverage and distance over the default's, the worst
coverage over frontier's per episode and per model (mean over its seeds), over offline's, and per model.

``beside``: tour and default episodes of the same objects and seeds in two folders: the metres the tour flew until
it reached the default's final coverage and beyond it, and the metres both flew to quiet captures (new surface
under ``QuietOptions.surface`` × the points seen) and to check views.

Run: PYTHONPATH=src .venv/bin/python benchmarks/tour_protocol.py suite real-dev runs/a runs/b ... [--seeds 1]
     [--exclude train-0]
     PYTHONPATH=src .venv/bin/python benchmarks/tour_protocol.py beside real-dev runs/tour runs/default [--seeds 2 3 4]
"""

import argparse
import csv
from collections import defaultdict
from pathlib import Path

import numpy as np

from prednbv.analysis.tables import episode_curves, step_auc
from prednbv.planning.episode import EpisodeRecord
from prednbv.planning.prednbv.options import QuietOptions

TOUR = "prednbv-tour"
SAVED = ("prednbv", "prednbv-paper", "basic_nbv", "frontier", "offline")


def tour_episodes(folders, suite: str, planner: str = TOUR, seeds=None) -> dict:
    """{(object, seed): record} of ``planner``'s episodes under FOLDER/SUITE/episodes (duplicates must agree)."""
    found = {}
    for folder in folders:
        for path in sorted(Path(folder, suite, "episodes").glob(f"*/{planner}-s*.json")):
            record = EpisodeRecord.load(path)
            key = (record.object_name, record.seed)
            if seeds and record.seed not in seeds:
                continue
            if key in found and (found[key].coverage, found[key].distance) != (record.coverage, record.distance):
                raise SystemExit(f"{path}: not the episode another folder holds for {key}")
            found[key] = record
    return found


def saved_rows(suite: str) -> dict:
    """{(planner, object, seed): {coverage, distance, auc_distance}} from benchmarks/SUITE/episodes.csv."""
    with open(Path(__file__).parent / suite / "episodes.csv") as f:
        return {(r["planner"], r["object_name"], int(r["seed"])): {k: float(r[k]) for k in
                ("coverage", "distance", "auc_distance")} for r in csv.DictReader(f)}


def suite_figures(suite: str, folders, seeds=None, exclude=()) -> None:
    tour, saved = tour_episodes(folders, suite, seeds=seeds), saved_rows(suite)
    tour = {k: r for k, r in tour.items() if k[0] not in exclude}
    keys = sorted(tour)
    span = defaultdict(float)
    for (_, name, _), row in saved.items():
        span[name] = max(span[name], row["distance"])
    wide = {name: max(span[name], *(tour[k].distance for k in keys if k[0] == name)) for name, _ in keys}

    def auc(planner, name, seed):
        if planner == TOUR:
            c = episode_curves(tour[(name, seed)])
            return step_auc(c.distance, c.coverage, wide[name])
        row = saved[(planner, name, seed)]
        return (row["auc_distance"] * span[name] + row["coverage"] * (wide[name] - span[name])) / wide[name]

    def figures(planner):
        if planner == TOUR:
            return np.array([(tour[k].coverage, tour[k].distance) for k in keys])
        return np.array([(saved[(planner, *k)]["coverage"], saved[(planner, *k)]["distance"]) for k in keys])

    names = sorted({name for name, _ in keys})
    print(f"{suite}: {len(keys)} tour episodes, {len(names)} objects, seeds per object "
          f"{sorted({sum(k[0] == n for k in keys) for n in names})}; "
          f"collisions {sum(r.collisions for r in tour.values())}")
    print("| planner | coverage | distance (m) | AUC over distance |\n|---|---:|---:|---:|")
    for planner in (TOUR, *SAVED):
        f = figures(planner)
        print(f"| `{planner}` | {f[:, 0].mean():.4f} | {f[:, 1].mean():.1f} | "
              f"{np.mean([auc(planner, *k) for k in keys]):.4f} |")
    ours, default, frontier, offline = (figures(p) for p in (TOUR, "prednbv", "frontier", "offline"))
    print(f"over the default's: coverage {ours[:, 0].mean():.4f} vs {default[:, 0].mean():.4f} (mean of ratios "
          f"{np.mean(ours[:, 0] / default[:, 0]):.4f}); distance mean of ratios "
          f"{np.mean(ours[:, 1] / default[:, 1]):.3f}, summed {ours[:, 1].sum() / default[:, 1].sum():.3f}")
    ratio = ours[:, 0] / frontier[:, 0]
    worst = int(np.argmin(ratio))
    model = {n: np.mean([ours[i, 0] for i, k in enumerate(keys) if k[0] == n]) /
             np.mean([frontier[i, 0] for i, k in enumerate(keys) if k[0] == n]) for n in names}
    low = min(model, key=model.get)
    print(f"over frontier's coverage: worst episode {ratio[worst]:.3f} ({keys[worst][0]} s{keys[worst][1]}), "
          f"{int((ratio < 0.97).sum())} under 0.97; worst model {model[low]:.3f} ({low}), "
          f"models under 0.97: {[n for n in names if model[n] < 0.97]}")
    print(f"over offline's: coverage mean of ratios {np.mean(ours[:, 0] / offline[:, 0]):.3f}, distance summed "
          f"{ours[:, 1].sum() / offline[:, 1].sum():.3f}")
    print("per model, coverage − the default's and distance / the default's (means over seeds): " + ", ".join(
        f"{n} {np.mean([ours[i, 0] - default[i, 0] for i, k in enumerate(keys) if k[0] == n]):+.3f} "
        f"{np.mean([ours[i, 1] / default[i, 1] for i, k in enumerate(keys) if k[0] == n]):.2f}" for n in names))


def idle_metres(record) -> tuple[float, float]:
    """Metres ``record`` flew to quiet captures and to check views."""
    quiet = check = 0.0
    for step in record.steps[1:]:
        if (step.diagnostics or {}).get("best_view"):
            check += step.path_length
        elif (step.new_surface or 0) < QuietOptions().surface * step.points_seen:
            quiet += step.path_length
    return quiet, check


def beside(suite: str, tour_folder, default_folder, seeds) -> None:
    tours = tour_episodes([tour_folder], suite, seeds=seeds)
    defaults = tour_episodes([default_folder], suite, "prednbv", seeds=seeds)
    keys = sorted(set(tours) & set(defaults))
    total = defaultdict(float)
    for key in keys:
        ours, theirs = episode_curves(tours[key]), episode_curves(defaults[key])
        hit = np.flatnonzero(ours.coverage >= theirs.coverage[-1])
        reach = ours.distance[hit[0]] if len(hit) else ours.distance[-1]
        total["never"] += not len(hit)
        for name, value in (("ours", ours.distance[-1]), ("theirs", theirs.distance[-1]), ("reach", reach),
                            ("cov_ours", ours.coverage[-1]), ("cov_theirs", theirs.coverage[-1])):
            total[name] += value
        for who, record in (("ours", tours[key]), ("theirs", defaults[key])):
            quiet, check = idle_metres(record)
            total[f"quiet_{who}"] += quiet
            total[f"check_{who}"] += check
    t = total
    print(f"{suite}, {len(keys)} episodes: coverage {t['cov_ours'] / len(keys):.3f} vs the default's "
          f"{t['cov_theirs'] / len(keys):.3f}; metres {t['ours']:.0f} vs {t['theirs']:.0f} "
          f"({t['ours'] / t['theirs']:.3f}x)")
    print(f"  the tour's metres until it reached the default's final coverage {t['reach']:.0f} "
          f"({t['reach'] / t['theirs']:.3f}x the default's; {int(t['never'])} never did: whole flight), beyond it "
          f"{t['ours'] - t['reach']:.0f}")
    for who, label in (("ours", "tour"), ("theirs", "default")):
        print(f"  {label}: metres to quiet captures {t[f'quiet_{who}']:.0f}, to check views {t[f'check_{who}']:.0f} "
              f"({(t[f'quiet_{who}'] + t[f'check_{who}']) / t[who]:.2f} of its metres)")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mode", choices=("suite", "beside"))
    parser.add_argument("suite")
    parser.add_argument("folders", nargs="+")
    parser.add_argument("--seeds", type=int, nargs="*", help="only these seeds")
    parser.add_argument("--exclude", nargs="*", default=(), help="with 'suite': leave these objects out")
    args = parser.parse_args()
    if args.mode == "suite":
        suite_figures(args.suite, args.folders, args.seeds, args.exclude)
    else:
        beside(args.suite, *args.folders, args.seeds)


if __name__ == "__main__":
    main()
