"""A tour episode step by step: which targets drive each decision's cover, and how much of their weight is the
prediction the map already contradicts.

Reruns the experiment a saved tour episode holds (``prednbv-tour``, ``oracle-tour``, ``tour-noprediction`` or one of
their ablation variants) and prints, per decision: the trust; the target weight the candidates can see, predicted
and frontier; the predicted weight in voxels the map has observed free, unknown and occupied (all of it, and the
first view's); and the cover's views in flying order, each with its leg (straight metres), the predicted and
frontier weight it sees first; then the coverage and metres after each capture.

Run: OMP_NUM_THREADS=1 PYTHONPATH=src .venv/bin/python benchmarks/trace_tour.py EPISODE.json [--option KEY=VALUE ...]
(``--option``: planner options replaced before the rerun, e.g. ``veto=true cover.order=latency``)
"""

import argparse
import json
from dataclasses import replace

import numpy as np
import yaml

from prednbv.experiments.config import Experiment
from prednbv.experiments.runner import build, fly
from prednbv.planning.mapping.occupancy import FREE, OCCUPIED, UNKNOWN
from prednbv.planning.prednbv.tour import TourPlanner

LABELS = (("free", FREE), ("unknown", UNKNOWN), ("occupied", OCCUPIED))


def traced(planner: TourPlanner, log: dict) -> None:
    """Make ``planner`` put one line per decision's plan in ``log``, by the view it decides."""
    plan = planner._plan

    def logged(state):
        tour = plan(state)
        log[state.step + 1] = breakdown(planner, state, tour)
        return tour

    planner._plan = logged


def breakdown(planner: TourPlanner, state, tour) -> str:
    targets, poses = planner.targets(state), planner.candidates(state)
    seen = targets.seen & planner.not_revisited(state, poses)[:, None]
    predicted = np.zeros(seen.shape[1], dtype=bool)
    if planner.options.cover.targets != "map":
        predicted[:planner._predicted_targets(state, 1.0).seen.shape[1]] = True
    coverable, w = seen.any(axis=0), targets.weights
    labels = state.occupancy.labels(targets.points)
    first = seen[tour.views[0]] if len(tour.views) else np.zeros(seen.shape[1], dtype=bool)
    where = ", ".join(f"{name} {w[predicted & coverable & (labels == v)].sum():.1f} "
                      f"(first view {w[predicted & first & (labels == v)].sum():.1f})" for name, v in LABELS)
    legs, covered, at = [], np.zeros(seen.shape[1], dtype=bool), state.position
    for k in tour.views:
        new = seen[k] & ~covered
        legs.append(f"{np.linalg.norm(poses[k, :3, 3] - at):.1f} m: {w[new & predicted].sum():.1f} predicted + "
                    f"{w[new & ~predicted].sum():.1f} frontier")
        covered, at = covered | seen[k], poses[k, :3, 3]
    return (f"trust {planner.trust:.2f}; weight in sight: predicted {w[coverable & predicted].sum():.1f}, frontier "
            f"{w[coverable & ~predicted].sum():.1f}; predicted by the map's label: {where}\n    cover: "
            + "; ".join(legs))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("episode", help="a saved tour episode (JSON)")
    parser.add_argument("--option", nargs="*", default=[], metavar="KEY=VALUE")
    args = parser.parse_args()
    experiment = Experiment.from_json(json.loads(open(args.episode).read())["experiment"])
    if args.option:
        changed = tuple((k, yaml.safe_load(v)) for k, v in (o.split("=", 1) for o in args.option))
        planner = experiment.planner
        experiment = replace(experiment, planner=replace(planner, options=tuple(planner.options) + changed))
    built, log = build(experiment), {}
    traced(built.planner, log)
    record = fly(experiment, built)
    print(f"{record.planner} on {record.object_name} s{record.seed}: coverage {record.coverage:.3f}, "
          f"{record.distance:.1f} m, {record.views} views; stop: {record.stop_reason}")
    for step in record.steps[1:]:
        plan = log.get(step.step, "no tour (the default's decision)")
        print(f"view {step.step}: coverage {step.coverage:.3f} after {step.distance:.1f} m; planned for it: {plan}")


if __name__ == "__main__":
    main()
