"""Ablation of the robust Pred-NBV: each mechanism on and off, against the frontier baseline, on a suite.

Variants (labels in the tables): ``paper`` (PredNBVOptions.paper(): the paper's algorithm), ``release`` (the authors'
code), ``+calibrate+hybrid`` (trust-weighted predicted + frontier gain), ``+stop`` (the map's word on stopping),
``+move`` / ``move0.2`` (minimum useful move: 0.3 / 0.2 of the prediction's radius), ``patient`` (the stop before the
consensus one), ``patient3`` (three quiet captures), ``best_always`` (the check view before every stop), ``tau0.45``,
``tau0.5``, ``tau0.8``, ``rotations4`` (test-time rotations, predicted points weighted by agreement), ``exact_hpr`` /
``exact_map`` (every gain / the map's frontier gains by exact hidden-point removal), ``hpr_map`` / ``rays_map`` (the
defaults before the fourth sitting / in it: the map's frontier gains by HPR on 3000 points / by lines of sight,
neither with the ``map_exhausted`` stop), ``sitting4`` / ``sitting5`` / ``sitting6`` / ``sitting7`` (the fourth /
fifth / sixth / seventh sitting's default), ``surface0.003`` / ``surface0.006`` (a capture adds little too when its
new surface is under that share of the points seen), ``target0.3`` / ``target0.4`` (the map's shares count the
frontier voxels next to the target alone; the map disagrees with a stop from 0.3 / 0.4 of the episode's largest;
``target0.3`` with ``quiet_surface`` 0.006), ``target0.3+surface0.003`` (the sixth sitting's default when it ran),
``disagree0.8`` / ``disagree0.9`` (where the map disagrees with a stop, the nearest view keeping that share of the
best hybrid gain instead of the best one; ``+remaining0.2``: the map disagrees from 0.2), ``checktarget`` (that view
ranked by the target frontier it sees, at 0.9; ``+remaining0.2`` / ``+remaining0.25``; ``+remaining0.2+disagree0.8``,
the seventh sitting's default), ``quiet1`` (one quiet capture is enough for the map's word: a check view where it
disagrees), ``stale0`` / ``stale3`` (on the seventh sitting's default: frontier voxels never stale / stale after 3
captures), ``voxels20`` / ``voxels30`` / ``voxels40`` (on ``stale3``: the map disagrees only while the best next view
sees that many target frontier voxels; ``voxels30`` is the eighth sitting's default), ``rings0.85`` / ``rings0.9``
(the candidate rings at 0.85 / 0.9 of the paper's radii), ``sitting8`` / ``empty0.05`` / ``empty0.15`` (the episode
ends before the next flight where no view sees that share of the episode's most target frontier: never, the eighth
sitting's default / 0.05 / 0.15; the ninth sitting's default is 0.1), ``exhausted0.15`` (one quiet capture stops only
where no view sees 0.15 of the episode's most target frontier; ``+remaining0.15``: the map disagrees with a stop from
0.15 too), ``stale`` / ``stale+ground`` / ``stale+next`` (the fifth sitting's steps: stale frontiers, the frontier box
down to the ground, the next views' word on disagreeing), ``next0.3``, ``map_finish`` / ``map_finish_always`` (the
frontier baseline finishes where the map disagrees with a stop / every episode), ``default`` (PredNBVOptions(), every
mechanism), and the frontier baseline. Each variant changes the defaults of the code it runs on, so older variants ran
on older defaults (RESULTS names them; ``sitting4`` to ``sitting8`` pin those sittings'). Prints, per variant: mean
points seen / frontier's, the worst per-object coverage / frontier's, mean distance / frontier's, collisions; the
episodes and tables land in OUT (resumable).

Run: .venv/bin/python benchmarks/bench_planner_ablation.py --suite real-dev --out runs/ablation-real-dev --jobs 2
     [--objects N] [--names OBJECT ...] [--variants paper default ...] [--base oracle] [--seeds N]
     [--only-seeds S ...] [--episodes OBJECT:SEED ...]
"""

import argparse
from dataclasses import replace

import numpy as np

from prednbv.experiments import PlannerConfig, run_experiments, suite

VARIANTS = {
    "paper": (("calibrate", False), ("frontier_gain", False), ("stop", "paper"), ("min_move", 0.0)),
    "release": (("release", True),),
    "+calibrate+hybrid": (("stop", "paper"), ("min_move", 0.0)),
    "+stop": (("min_move", 0.0),),
    "+move": (("min_move", 0.3),),
    "move0.2": (("min_move", 0.2),),
    "stop2.5": (("stop_frontiers", 0.025),),
    "stop2.5+tau0.8": (("stop_frontiers", 0.025), ("tau", 0.8)),
    "stop2.5+tau0.6": (("stop_frontiers", 0.025), ("tau", 0.6)),
    "patient": (("stop", "patient"),),
    "patient3": (("stop", "patient"), ("quiet_captures", 3)),
    "best_always": (("map_remaining", 0.0),),
    "tau0.45": (("tau", 0.45),),
    "tau0.5": (("tau", 0.5),),
    "tau0.8": (("tau", 0.8),),
    "rotations4": (("rotations", 4),),
    "exact_hpr": (("hpr_points", None), ("frontier_visibility", "hpr"), ("frontier_hpr_points", None),
                  ("map_exhausted", 0.0)),
    "exact_map": (("frontier_visibility", "hpr"), ("frontier_hpr_points", None), ("map_exhausted", 0.0)),
    "hpr_map": (("frontier_visibility", "hpr"), ("map_exhausted", 0.0)),
    "rays_map": (("frontier_visibility", "rays"), ("map_exhausted", 0.0)),
    "rays_map+tau0.45": (("frontier_visibility", "rays"), ("tau", 0.45), ("map_exhausted", 0.0)),
    "sitting4": (("stale_frontier", 0), ("frontier_floor", "flight"), ("disagree_by", "chosen"),
                 ("map_remaining", 0.7), ("quiet_surface", 0.0), ("map_share", "weighted"), ("disagree_tau", 1.0),
                 ("check_gain", "hybrid"), ("disagree_voxels", 0), ("map_empty", 0.0)),
    "sitting5": (("quiet_surface", 0.0), ("map_share", "weighted"), ("map_remaining", 0.4), ("disagree_tau", 1.0),
                 ("check_gain", "hybrid"), ("stale_frontier", 2), ("disagree_voxels", 0), ("map_empty", 0.0)),
    "sitting6": (("disagree_tau", 1.0), ("check_gain", "hybrid"), ("map_remaining", 0.3), ("stale_frontier", 2),
                 ("disagree_voxels", 0), ("map_empty", 0.0)),
    "sitting7": (("stale_frontier", 2), ("disagree_voxels", 0), ("map_empty", 0.0)),
    "stale": (("frontier_floor", "flight"), ("disagree_by", "chosen"), ("map_remaining", 0.7)),
    "stale+ground": (("disagree_by", "chosen"), ("map_remaining", 0.7)),
    "stale+next": (("frontier_floor", "flight"),),
    "next0.3": (("map_share", "weighted"), ("map_remaining", 0.3)),
    "surface0.003": (("quiet_surface", 0.003), ("map_share", "weighted"), ("map_remaining", 0.4)),
    "surface0.006": (("quiet_surface", 0.006), ("map_share", "weighted"), ("map_remaining", 0.4)),
    "target0.3": (("map_share", "target"), ("map_remaining", 0.3), ("quiet_surface", 0.006)),
    "target0.4": (("map_share", "target"), ("map_remaining", 0.4)),
    "target0.3+surface0.003": (("map_share", "target"), ("map_remaining", 0.3), ("quiet_surface", 0.003)),
    "disagree0.8": (("disagree_tau", 0.8), ("check_gain", "hybrid"), ("map_remaining", 0.3)),
    "disagree0.9": (("disagree_tau", 0.9), ("check_gain", "hybrid"), ("map_remaining", 0.3)),
    "disagree0.9+remaining0.2": (("disagree_tau", 0.9), ("check_gain", "hybrid"), ("map_remaining", 0.2)),
    "checktarget": (("check_gain", "target"), ("disagree_tau", 0.9), ("map_remaining", 0.3)),
    "checktarget+remaining0.2": (("check_gain", "target"), ("disagree_tau", 0.9), ("map_remaining", 0.2)),
    "checktarget+remaining0.25": (("check_gain", "target"), ("disagree_tau", 0.9), ("map_remaining", 0.25)),
    "checktarget+remaining0.2+disagree0.8": (("check_gain", "target"), ("disagree_tau", 0.8), ("map_remaining", 0.2)),
    "quiet1": (("quiet_captures", 1),),
    "stale0": (("stale_frontier", 0), ("disagree_voxels", 0)),
    "stale3": (("stale_frontier", 3), ("disagree_voxels", 0)),
    "rings0.85": (("ring_scale", 0.85),),
    "rings0.9": (("ring_scale", 0.9),),
    "voxels20": (("disagree_voxels", 20),),
    "voxels30": (("disagree_voxels", 30),),
    "voxels40": (("disagree_voxels", 40),),
    "sitting8": (("map_empty", 0.0),),
    "empty0.05": (("map_empty", 0.05),),
    "empty0.15": (("map_empty", 0.15),),
    "exhausted0.15": (("map_exhausted", 0.15),),
    "exhausted0.15+remaining0.15": (("map_exhausted", 0.15), ("map_remaining", 0.15)),
    "map_finish": (("map_view", True),),
    "map_finish_always": (("map_view", True), ("map_remaining", 0.0)),
    "default": (),
}


def experiments(suite_name, variants, objects, base="prednbv", names=None, seeds=1, episodes=None):
    chosen = suite(suite_name)
    runs = chosen.experiments(["frontier"], seeds)
    scenes = [s for s in dict.fromkeys(e.scene for e in runs) if not names or s.label in names][:objects]
    runs = [e for e in runs if e.scene in scenes]
    template = chosen.experiments([base], seeds)
    for name in variants:
        runs += [replace(e, planner=PlannerConfig(base, VARIANTS[name], label=name)) for e in template
                 if e.scene in scenes]
    if episodes:  # "OBJECT:SEED" pairs
        runs = [e for e in runs if f"{e.scene.label}:{e.seed}" in episodes]
    return runs


def figures(records, variants):
    by = {(r.planner, (r.object_name, r.experiment["episode"]["seed"])): r for r in records}
    names = list(dict.fromkeys(name for _, name in by))
    print("| variant | points / frontier (mean) | worst coverage / frontier | distance / frontier (mean) | "
          "collisions | episodes |")
    print("|---|---:|---:|---:|---:|---:|")
    for v in variants:
        pairs = [(by[(v, n)], by[("frontier", n)]) for n in names if (v, n) in by and ("frontier", n) in by]
        if not pairs:
            continue
        points = np.mean([a.points_seen / b.points_seen for a, b in pairs])
        worst = min(a.coverage / b.coverage for a, b in pairs)
        dist = np.mean([a.distance / b.distance for a, b in pairs])
        print(f"| {v} | {points:.3f} | {worst:.3f} | {dist:.3f} | {sum(a.collisions for a, _ in pairs)} | "
              f"{len(pairs)} |")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--suite", default="real-dev")
    parser.add_argument("--out", required=True)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--objects", type=int, default=100)
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS))
    parser.add_argument("--base", default="prednbv", help="prednbv, or oracle for the perfect-prediction check")
    parser.add_argument("--names", nargs="+", help="only these objects of the suite")
    parser.add_argument("--seeds", type=int, default=1, help="episodes per object (seeds 0 .. N-1)")
    parser.add_argument("--only-seeds", type=int, nargs="+", help="these seeds instead (e.g. held-out ones)")
    parser.add_argument("--episodes", nargs="+", help="only these OBJECT:SEED episodes (of the seeds run)")
    args = parser.parse_args()
    seeds = args.only_seeds or args.seeds
    runs = experiments(args.suite, args.variants, args.objects, args.base, args.names, seeds, args.episodes)
    outcome = run_experiments(runs, args.out, jobs=args.jobs, title=f"ablation on {args.suite}")
    for error in outcome.errors:
        print("failed:", error)
    figures(outcome.records, args.variants)


if __name__ == "__main__":
    main()
