"""The frontier finish's stop, simulated exactly on recorded episodes: how much flying would a laxer one save?

With ``map_view`` the frontier baseline finishes an episode from the first time the map disagrees with a stop
(the first step with ``map_view`` in its diagnostics) until a capture adds less than 5 % of the points seen (the
episode's ratio rule, 0.95). A laxer ratio only truncates that finish (no view depends on it), so it is exact on
the recorded episodes; so is a gate on the map's share at the first stop (``map_remaining`` > 0: below it the
episode ends where the finish would have begun). Per folder: mean points seen / frontier's, the worst coverage /
frontier's, episodes below 0.97x, distance / frontier's (mean of the per-episode ratios; the ratio of the mean
distances in brackets).

Run: .venv/bin/python benchmarks/sim_finish_ratio.py map_finish_always FOLDER [FOLDER ...]
     (the label of bench_planner_ablation.py's variant; its frontier episodes in the same folder)
"""

import sys
from pathlib import Path

import numpy as np

from prednbv.planning.episode import EpisodeRecord

RULES = [(0.0, ratio) for ratio in (0.95, 0.92, 0.9, 0.85, 0.8, 0.0)] + [(gate, 0.95) for gate in (0.3, 0.5)]
"""(map_remaining, finish ratio) pairs; ratio 0: the finish takes one view and stops."""


def outcome(record: EpisodeRecord, gate: float, ratio: float):
    """(coverage, distance, points seen) of ``record`` under ``gate`` and the finish's ``ratio``."""
    steps = record.steps
    first = next((i for i, s in enumerate(steps) if s.diagnostics.get("map_view")), None)
    if first is None:
        return record.coverage, record.distance, record.points_seen
    gains = [g for g in (s.diagnostics.get("frontier_gain") for s in steps[1:first]) if g is not None]
    share = gains[-1] / max(gains) if gains and max(gains) > 0 else 0.0
    end = steps[first - 1] if share < gate else next(
        (s for s in steps[first:] if (s.points_seen - s.new_points) / s.points_seen >= ratio), steps[-1])
    return end.coverage, end.distance, end.points_seen


def main(label, folders):
    for gate, ratio in RULES:
        cells = []
        for folder in folders:
            rows = []
            for path in sorted(Path(folder, "episodes").glob(f"*/{label}-s*.json")):
                frontier = EpisodeRecord.load(path.with_name(path.name.replace(label, "frontier")))
                coverage, distance, points = outcome(EpisodeRecord.load(path), gate, ratio)
                rows.append((points / frontier.points_seen, coverage / frontier.coverage,
                             distance / frontier.distance, distance, frontier.distance))
            r = np.array(rows)
            cells.append(f"{r[:, 0].mean():.3f} / {r[:, 1].min():.3f} / {int((r[:, 1] < 0.97).sum())} of {len(r)} / "
                         f"{r[:, 2].mean():.3f} ({r[:, 3].sum() / r[:, 4].sum():.3f})")
        print(f"| map_remaining {gate}, finish_ratio {ratio} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2:])
