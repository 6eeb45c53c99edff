"""``prednbv demo`` (what ``make demo`` runs): the ``demo`` suite, Pred-NBV, the frontier baseline and Pred-NBV with
the paper's settings around an airplane parked beside a hangar and a control tower, as in the paper's Fig. 1; prints
a short table and where the reports are."""

from __future__ import annotations

from pathlib import Path

from prednbv.experiments import DEFAULT_CAMERA, arguments

HELP = ("Pred-NBV vs the frontier baseline (and the paper's Pred-NBV) on a built-in airplane scene (hangar + tower); "
        "reports in --out")


def add_arguments(parser) -> None:
    parser.add_argument("--out", type=Path, default=Path("runs/demo"), help="output folder (default runs/demo)")
    parser.add_argument("--seed", type=int, default=0, help="scene and episode seed")
    parser.add_argument("--max-steps", type=int, help="views after the first (default: the demo suite's, 15)")
    parser.add_argument("--camera", default="{}x{}".format(*DEFAULT_CAMERA), metavar="WxH",
                        help="depth-camera resolution")
    parser.add_argument("--size", type=float, help="airplane wingspan-scale in metres (default: realistic)")
    parser.add_argument("--checkpoint", type=Path, help="PoinTr checkpoint (default: the shipped PoinTr-C)")
    arguments.add_sensor_arguments(parser)


def experiments(args) -> list:
    """The demo suite's experiments with this command's overrides."""
    from prednbv.experiments import suite

    arguments.check_seed("--seed", args.seed)
    arguments.check_whole("--max-steps", args.max_steps)
    demo = suite("demo")
    return demo.experiments(seeds=[args.seed], checkpoint=None if args.checkpoint is None
                            else str(args.checkpoint), camera=arguments.parse_camera(args.camera),
                            max_steps=args.max_steps, sensor=arguments.sensor_from_args(args, demo.sensor),
                            scene_changes=dict(size=arguments.check_size(args.size), seed=args.seed,
                                               name=f"airplane-{args.seed}-airport"))


def run(args) -> int:
    from prednbv.analysis import tables
    from prednbv.analysis.reports import plot_comparison, write_report
    from prednbv.experiments.runner import build, fly
    from prednbv.outputs import claim, output_folder

    chosen = experiments(args)
    claim(args.out, "demo")
    records, lines = [], []
    with output_folder(args.out, "demo") as staging:
        for experiment in chosen:
            print(f"running {experiment.planner.name} ...", flush=True)
            setup = build(experiment)
            record = fly(experiment, setup)
            write_report(staging / experiment.planner.name, record, setup.scene)
            records.append(record)
            lines.append(f"  {record.planner:9s} {args.out / experiment.planner.name / 'report.html'}")
        plot_comparison(staging / "coverage_vs_distance.png", records, title=records[0].scene)
    comparison = args.out / "coverage_vs_distance.png"
    summaries = tables.summarize(records)
    print()
    print(short_table(tables.planner_table(summaries)), end="")
    print()
    for ours, name in (("prednbv", "Pred-NBV"), ("prednbv-paper", "Pred-NBV with the paper's settings")):
        for row in tables.table2(summaries, ours=ours):
            print(f"{name} saw {row.improvement:+.1f} % points compared with the frontier baseline "
                  f"({row.ours:.0f} vs {row.baseline:.0f})")
    print(f"completer: {records[0].completer}")
    print("\ninteractive reports (open in a browser):", *lines, f"comparison plot: {comparison}", sep="\n")
    return 0


def short_table(rows) -> str:
    """Planner, points seen, coverage, metres flown, views, collisions and coverage AUC, in Markdown."""
    lines = ["| planner | points seen | coverage | distance [m] | views | collisions | AUC coverage-distance |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    lines += [f"| {r.planner} | {r.points_seen:.0f} | {r.coverage:.3f} | {r.distance:.1f} | {r.views:.0f} | "
              f"{r.collisions:.0f} | {r.auc_distance:.3f} |" for r in rows]
    return "\n".join(lines) + "\n"
