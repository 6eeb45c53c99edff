"""Earlier stops simulated exactly on benchmark episodes: could a stop rule buy back distance without a collapse?

A stop rule only truncates an episode (no decision depends on it before it fires), so "the default's stop, or RULE,
whichever fires first" is exact on the default's recorded episodes. Per suite folder and rule: mean points seen /
frontier's, the worst per-object coverage / frontier's, mean distance / frontier's (mean of the per-object ratios).
Rules: together the last 2 or 3 captures add less than a share of the points seen; the last 2 hops' new points per
metre are below a share of the episode's; the consensus stop's thresholds raised (``map_exhausted``: a quiet capture
after which the next views' best frontier count is below a share of the episode's largest, their ``frontier_best``
or, with ``map_share='target'``, ``frontier_target_best`` in the next step's diagnostics; a capture is quiet by the
ratio rule or by the record's ``quiet_surface``; ``map_remaining`` with ``disagree_by='next'``: an escalation to the
check view with that share below the threshold); a stop wherever that share is low, quiet or not.

Every seed a folder holds counts, each paired with frontier's episode of the same seed.

Run: .venv/bin/python benchmarks/sim_stop_rules.py runs/paper20_v7 runs/realdev_v7 [--planner LABEL]
"""

import argparse
from pathlib import Path

import numpy as np

from prednbv.planning.episode import EpisodeRecord

QUIET = 0.95  # the episodes' stop ratio: a capture is quiet when points before / after >= it


def episodes(folder, planner="prednbv"):
    """(planner's steps' points, coverage, distance, next share, escalated, quiet arrays; frontier's final points,
    coverage, distance) per object and seed (see :func:`map_shares`, :func:`quiet`)."""
    out = []
    for path in sorted(Path(folder, "episodes").glob(f"*/{planner}-s*.json")):
        ours = EpisodeRecord.load(path)
        frontier = EpisodeRecord.load(path.with_name(path.name.replace(planner, "frontier", 1)))
        steps = np.array([(s.points_seen, s.coverage, s.distance) for s in ours.steps], dtype=np.float64)
        resolved = ours.experiment.get("planner", {}).get("resolved", {})
        share_of = "frontier_target_best" if resolved.get("map_share") == "target" else "frontier_best"
        steps = np.column_stack([steps, *map_shares(ours.steps, share_of),
                                 quiet(ours.steps, resolved.get("quiet_surface", 0.0))])
        name = f"{path.parent.name} {path.stem.rsplit('-', 1)[1]}"
        out.append((name, steps, (frontier.points_seen, frontier.coverage, frontier.distance)))
    return out


def map_shares(steps, share_of="frontier_best") -> tuple[np.ndarray, np.ndarray]:
    """(T,) after each capture, the next decision's largest frontier count ``share_of`` (the diagnostic its
    ``map_share`` compares) / the largest any decision had up to it (NaN where unknown: the last step, or before the
    map was scored), and (T,) whether the next view was taken because the map disagreed with a stop."""
    best = [s.diagnostics.get(share_of) for s in steps]
    share, escalated = np.full(len(steps), np.nan), np.zeros(len(steps))
    for t in range(len(steps) - 1):
        seen = [b for b in best[:t + 2] if b is not None]
        if best[t + 1] is not None and len(seen) > 1 and max(seen) > 0:
            share[t] = best[t + 1] / max(seen)
        escalated[t] = bool(steps[t + 1].diagnostics.get("best_view", False))
    return share, escalated


def quiet(steps, quiet_surface: float) -> np.ndarray:
    """(T,) whether each capture added little: the ratio rule (points before / after >= QUIET) or, with the
    planner's ``quiet_surface``, its new surface under that share of the points seen."""
    flags = np.zeros(len(steps))
    for t in range(1, len(steps)):
        after, surface = steps[t].points_seen, steps[t].new_surface
        flags[t] = (steps[t - 1].points_seen / after >= QUIET
                    or (surface is not None and surface < quiet_surface * after))
    return flags


def truncated(suite, rule):
    """Mean points ratio, (worst coverage ratio, object), mean distance ratio when ``rule`` may stop earlier."""
    ratios = []
    for name, steps, frontier in suite:
        stop = next((t for t in range(2, len(steps)) if rule(*steps[:t + 1, [0, 2, 3, 4, 5]].T)), len(steps) - 1)
        ratios.append((*(steps[stop, :3] / frontier), name))
    worst = min(ratios, key=lambda r: r[1])
    return np.mean([r[0] for r in ratios]), (worst[1], worst[3]), np.mean([r[2] for r in ratios])


# Each rule sees the steps up to a capture: points seen, distance, the next views' map share, escalated, quiet.
RULES = {"the default's stop alone": lambda p, d, m, e, q: False}
for share in (0.05, 0.08, 0.10):
    RULES[f"last 2 captures add < {share:.0%}"] = lambda p, d, m, e, q, s=share: p[-1] - p[-3] < s * p[-1]
    RULES[f"last 3 captures add < {1.5 * share:.1%}"] = lambda p, d, m, e, q, s=share: (
        len(p) > 3 and p[-1] - p[-4] < 1.5 * s * p[-1])
for share in (0.2, 0.4):
    RULES[f"last 2 hops' points/m < {share} x the episode's"] = lambda p, d, m, e, q, s=share: (
        (p[-1] - p[-3]) / max(d[-1] - d[-3], 1e-9) < s * (p[-1] - p[0]) / max(d[-1], 1e-9))
for share in (0.25, 0.3):
    RULES[f"map_exhausted {share}"] = lambda p, d, m, e, q, s=share: q[-1] > 0 and m[-1] < s
for share in (0.5, 0.6):
    RULES[f"map_remaining {share} (disagree_by 'next')"] = lambda p, d, m, e, q, s=share: e[-1] > 0 and m[-1] < s
for share in (0.05, 0.1, 0.2):
    RULES[f"the next views' map share < {share}, quiet or not"] = lambda p, d, m, e, q, s=share: m[-1] < s


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", nargs="+")
    parser.add_argument("--planner", default="prednbv", help="the planner label whose episodes are truncated")
    args = parser.parse_args()
    folders = args.folders
    suites = {folder: episodes(folder, args.planner) for folder in folders}
    print("| rule | " + " | ".join(f"{Path(f).name}: points / worst coverage (object) / distance" for f in folders)
          + " |")
    print("|---|" + "---|" * len(folders))
    for label, rule in RULES.items():
        cells = [truncated(suite, rule) for suite in suites.values()]
        print(f"| {label} | " + " | ".join(f"{p:.3f} / {w:.3f} ({n}) / {d:.3f}" for p, (w, n), d in cells) + " |")


if __name__ == "__main__":
    main()
