"""Compare two benchmark folders episode by episode: the same planner, object and seed must give the same episode
(every step's pose, path, points, coverage, choice, gains, diagnostics and the stop reason), timings aside.

Run: .venv/bin/python benchmarks/compare_runs.py runs/before runs/after [--ignore accuracy completeness]
(``--ignore``: record fields left out too, e.g. ones the newer code adds)
     .venv/bin/python benchmarks/compare_runs.py runs/before runs/after --figures
(``--figures``: where the episodes are meant to differ, each shared episode's coverage, views, metres and
collisions in both, the means and totals, and the legs ``look_ahead`` re-planned or cut short)
Prints one line per differing episode and a summary; exits 1 if any episode differs or none is shared.
"""

import argparse
import sys
from pathlib import Path

import numpy as np

from prednbv.planning.episode import EpisodeRecord

IGNORED = {"wall_s", "timings", "machine", "experiment"}
"""Timings, where it ran and the experiment's JSON (its options' layout may change while behaviour does not)."""


def episodes(folder: Path) -> dict[str, Path]:
    """Every episode file of a benchmark folder by its path below ``episodes/``."""
    root = folder / "episodes"
    return {str(p.relative_to(root)): p for p in sorted(root.rglob("*.json"))}


def difference(a, b, where: str = "", ignored=IGNORED) -> str:
    """Where JSON-like values ``a`` and ``b`` first differ ('' if equal); None-valued dict entries and ``ignored``
    keys count as absent, numbers compare exactly."""
    if isinstance(a, dict) and isinstance(b, dict):
        a = {k: v for k, v in a.items() if v is not None and k not in ignored}
        b = {k: v for k, v in b.items() if v is not None and k not in ignored}
        if a.keys() != b.keys():
            return f"{where}: keys {sorted(a.keys() ^ b.keys())}"
        return next((d for k in a if (d := difference(a[k], b[k], f"{where}.{k}", ignored))), "")
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        if len(a) != len(b):
            return f"{where}: length {len(a)} != {len(b)}"
        return next((d for i, (x, y) in enumerate(zip(a, b, strict=True))
                     if (d := difference(x, y, f"{where}[{i}]", ignored))), "")
    same = a == b or (isinstance(a, float) and isinstance(b, float) and np.isnan(a) and np.isnan(b))
    return "" if same else f"{where}: {a!r} != {b!r}"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", type=Path)
    parser.add_argument("after", type=Path)
    parser.add_argument("--ignore", nargs="*", default=[], metavar="FIELD", help="record fields left out too")
    parser.add_argument("--figures", action="store_true", help="print the figures side by side instead")
    args = parser.parse_args()
    ignored = IGNORED | set(args.ignore)
    before, after = episodes(args.before), episodes(args.after)
    shared = sorted(before.keys() & after.keys())
    if args.figures:
        return figures([(name, EpisodeRecord.load(before[name]), EpisodeRecord.load(after[name])) for name in shared])
    differing = 0
    for name in shared:
        a, b = (EpisodeRecord.load(p[name]).to_json(arrays=True) for p in (before, after))
        if d := difference(a, b, ignored=ignored):
            differing += 1
            print(f"DIFFERS {name}{d}")
    only = len(before.keys() ^ after.keys())
    print(f"{len(shared)} episodes in both folders, {differing} differ; {only} in one folder only")
    return 1 if differing or not shared else 0


def figures(pairs) -> int:
    """Print each (name, before, after) record pair's figures and the totals; 0."""
    table = np.array([[a.coverage, b.coverage, a.views, b.views, a.distance, b.distance, a.collisions, b.collisions]
                      for _, a, b in pairs], dtype=float).reshape(-1, 8)
    for (name, _, _), row in zip(pairs, table, strict=True):
        print(f"{name:34s} coverage {row[0]:.4f} -> {row[1]:.4f} ({row[1] - row[0]:+.4f})  views {row[2]:.0f} -> "
              f"{row[3]:.0f}  {row[4]:.1f} -> {row[5]:.1f} m  collisions {row[6]:.0f} -> {row[7]:.0f}")
    watched = [s.diagnostics["look_ahead"] for _, _, b in pairs for s in b.steps if "look_ahead" in s.diagnostics]
    change = table[:, 1] - table[:, 0]
    print(f"{len(table)} episodes: mean coverage {table[:, 0].mean():.4f} -> {table[:, 1].mean():.4f} "
          f"({change.mean():+.4f}; worst {change.min():+.4f}, {pairs[int(np.argmin(change))][0]}), views "
          f"{table[:, 2].mean():.2f} -> {table[:, 3].mean():.2f}, {table[:, 4].sum():.0f} -> {table[:, 5].sum():.0f} m "
          f"({table[:, 5].sum() / table[:, 4].sum():.2f}x), collisions {table[:, 6].sum():.0f} -> "
          f"{table[:, 7].sum():.0f}")
    if watched:
        print(f"look_ahead: {len(watched)} legs, {sum(w['looks'] for w in watched)} looks, "
              f"{sum(w['replans'] > 0 for w in watched)} legs re-planned, {sum(w['cut_short'] for w in watched)} "
              "cut short")
    return 0


if __name__ == "__main__":
    sys.exit(main())
