"""Rerun the episodes of a benchmark folder with this checkout's code, from the experiment each record holds, into
another folder with the same layout; `compare_runs.py` then compares the two record by record.

Run: OMP_NUM_THREADS=1 .venv/bin/python benchmarks/rerun_episodes.py runs/before runs/after [--planners frontier ...]
     [--seeds 0 ...] [--objects airplane-0 ...] [--episode look_ahead=true ...]
(``--episode``: EpisodeConfig fields set on every rerun episode, a JSON value each)
"""

import argparse
import json
from pathlib import Path

from tqdm import tqdm

from prednbv.experiments.config import Experiment
from prednbv.experiments.runner import run_experiment


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("source", type=Path, help="a benchmark folder (its episodes/ are rerun)")
    parser.add_argument("out", type=Path, help="where the rerun episodes go (done ones are skipped)")
    parser.add_argument("--planners", nargs="*", help="only these planners' episodes (default: all)")
    parser.add_argument("--seeds", nargs="*", type=int, help="only these seeds (default: all)")
    parser.add_argument("--objects", nargs="*", help="only these objects (default: all)")
    parser.add_argument("--episode", nargs="*", default=[], metavar="FIELD=JSON",
                        help="EpisodeConfig fields to set on every episode, e.g. look_ahead=true")
    args = parser.parse_args()
    changes = {key: json.loads(value) for key, value in (item.split("=", 1) for item in args.episode)}
    root = args.source / "episodes"
    files = [p for p in sorted(root.rglob("*.json"))
             if (not args.planners or p.stem.rsplit("-s", 1)[0] in args.planners)
             and (not args.seeds or int(p.stem.rsplit("-s", 1)[1]) in args.seeds)
             and (not args.objects or p.parent.name in args.objects)]
    for path in tqdm(files, desc="episodes", unit="ep"):
        target = args.out / "episodes" / path.relative_to(root)
        if target.exists():
            continue
        experiment = Experiment.from_json(json.loads(path.read_text())["experiment"]).with_episode(**changes)
        record = run_experiment(experiment)
        target.parent.mkdir(parents=True, exist_ok=True)
        record.save(target)


if __name__ == "__main__":
    main()
