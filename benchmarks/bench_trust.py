"""The robust Pred-NBV's trust in its prediction over an episode, per completer, on real-dev meshes.

Each mesh of the ``real-dev`` suite (camera, suite settings, seed 0 or ``--seed``) is flown by the default planner
(``prednbv``) once per completer: the shipped PoinTr-C, the symmetry completer, the observed cloud (``identity``, no
prediction) and, as the bound, the true surface (``oracle``, the ``oracle`` planner). Printed per episode: the trust
at each decision (0 where the prediction promised nothing: the map alone ranked), the coverage at the stop, the views,
the metres and the seconds; at the end the calibration per completer (realised / promised coverage over the flown views
that had a prediction, ``analysis.reports.calibration``). ``--veto``: the same planner with the map's veto
(``PredNBVOptions.veto=True``). ``--out DIR`` keeps every record (``DIR/<mesh>-<completer>.json``) and reuses the
ones already there, so a run resumes. ``--planner``: another planner of the family (``prednbv-tour``,
``tour-noprediction``), its records named ``<mesh>-<planner>-<completer>.json``; ``--seed N`` (not 0) adds
``-seedN`` to the mesh's part of the name.

    OMP_NUM_THREADS=1 nice -n 15 .venv/bin/python benchmarks/bench_trust.py --meshes milk_carton bread omron_base --veto
"""

import argparse
import sys
import time
from pathlib import Path

from prednbv.analysis.reports import calibration, calibration_markdown
from prednbv.completion.registry import make_completer
from prednbv.experiments.presets import suite
from prednbv.experiments.runner import build, fly
from prednbv.planning.episode import EpisodeRecord


def parse(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--meshes", nargs="+", default=["milk_carton", "bread", "omron_base"])
    parser.add_argument("--completers", nargs="+", default=["pointr_c", "symmetry", "identity"],
                        help="completer names, and 'oracle' for the true surface")
    parser.add_argument("--veto", action="store_true", help="the default planner with the map's veto")
    parser.add_argument("--seed", type=int, default=0, help="the episodes' seed (default 0)")
    parser.add_argument("--planner", default="prednbv", help="the planner the completers fly (default prednbv)")
    parser.add_argument("--out", type=Path, help="keep the records here, and reuse the ones already there")
    return parser.parse_args(argv)


def episode(mesh: str, name: str, options, planner: str = "prednbv", seed: int = 0) -> EpisodeRecord:
    """The real-dev episode of ``mesh`` (camera) by ``planner`` with completer ``name`` (or the oracle planner)."""
    planner = "oracle" if name == "oracle" else planner
    experiment = next(e for e in suite("real-dev").experiments(planners=[planner], seeds=[seed], options=options)
                      if e.scene.name == mesh)
    setup = build(experiment)
    if name != "oracle":
        setup.planner.completer = make_completer(name).completer
    return fly(experiment, setup._replace(completer=name))


def main(argv=None) -> int:
    args = parse(argv)
    options = (("veto", True),) if args.veto else ()
    records = {name: [] for name in args.completers}
    for mesh in args.meshes:
        for name in args.completers:
            stem = mesh if args.planner == "prednbv" else f"{mesh}-{args.planner}"
            stem = stem if args.seed == 0 else f"{stem}-seed{args.seed}"
            path = args.out / f"{stem}-{name}.json" if args.out else None
            tic = time.perf_counter()
            record = EpisodeRecord.load(path) if path and path.exists() else episode(mesh, name, options,
                                                                                     args.planner, args.seed)
            if path and not path.exists():
                path.parent.mkdir(parents=True, exist_ok=True)
                record.save(path)
            records[name].append(record)
            trust = [step.diagnostics.get("trust") for step in record.steps if step.diagnostics]
            print(f"{mesh:12s} {name:9s} views {len(record.steps):2d} distance {record.distance:6.2f} m coverage "
                  f"{record.coverage:.3f} ({time.perf_counter() - tic:4.0f} s) trust "
                  + " ".join(f"{t:.2f}" for t in trust if t is not None), flush=True)
    for name, group in records.items():
        for planner, (promised, realised) in calibration(group).items():
            print(f"calibration, {name}:\n" + calibration_markdown({planner: (promised, realised)}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
