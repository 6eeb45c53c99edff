"""``prednbv demo`` (what ``make demo`` runs): Pred-NBV and the frontier baseline around an airplane parked beside
a hangar and a control tower, as in the paper's Fig. 1; prints a short table and where the reports are."""

from __future__ import annotations

from pathlib import Path

from prednbv.commands.run import DEFAULT_CAMERA, Job, job_extra, parse_camera, run_job

HELP = "Pred-NBV vs the frontier baseline on a built-in airplane scene (hangar + tower); reports in --out"

DEMO_PLANNERS = ("prednbv", "frontier")
DEMO_STEPS = 15


def add_arguments(parser) -> None:
    parser.add_argument("--out", type=Path, default=Path("runs/demo"), help="output folder (default runs/demo)")
    parser.add_argument("--seed", type=int, default=0, help="scene and episode seed")
    parser.add_argument("--max-steps", type=int, default=DEMO_STEPS, help=f"views after the first ({DEMO_STEPS})")
    parser.add_argument("--camera", default="{}x{}".format(*DEFAULT_CAMERA), metavar="WxH",
                        help="depth-camera resolution")
    parser.add_argument("--size", type=float, help="airplane wingspan-scale in metres (default: realistic)")
    parser.add_argument("--checkpoint", type=Path, help="PoinTr checkpoint (default: the shipped PoinTr-C)")


def demo_jobs(args) -> list[Job]:
    from prednbv.errors import ConfigError

    if args.max_steps < 0 or args.seed < 0:
        raise ConfigError(f"--max-steps and --seed must be >= 0, got {args.max_steps}, {args.seed}")
    checkpoint = None if args.checkpoint is None else str(args.checkpoint)
    return [Job(planner, "airplane", None, args.size, "z", "airport", args.seed, args.seed, args.max_steps,
                parse_camera(args.camera), 90.0, checkpoint, f"airplane-{args.seed}-airport")
            for planner in DEMO_PLANNERS]


def run(args) -> int:
    from prednbv import benchmarking as bm
    from prednbv.reports import plot_comparison, write_report

    results, lines = [], []
    for job in demo_jobs(args):
        print(f"running {job.planner} ...", flush=True)
        record, setup = run_job(job)
        data = {**record.to_json(), **job_extra(job, setup)}
        files = write_report(args.out / job.planner, record, setup.scene, extra=job_extra(job, setup))
        results.append(data)
        lines.append(f"  {job.planner:9s} {files.html}")
    comparison = plot_comparison(args.out / "coverage_vs_distance.png", results, title=results[0]["scene"])
    summaries = bm.summarize(results)
    print()
    print(short_table(bm.planner_table(summaries)), end="")
    rows = bm.table2(summaries)
    if rows:
        print(f"\nPred-NBV saw {rows[0].improvement:+.1f} % points compared with the frontier baseline "
              f"({rows[0].ours:.0f} vs {rows[0].baseline:.0f}); completer: {results[0]['completer']}")
    print("\ninteractive reports (open in a browser):", *lines, f"comparison plot: {comparison}", sep="\n")
    return 0


def short_table(rows) -> str:
    """Planner, points seen, coverage, metres flown, views, collisions and coverage AUC, in Markdown."""
    lines = ["| planner | points seen | coverage | distance [m] | views | collisions | AUC coverage-distance |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    lines += [f"| {r.planner} | {r.points_seen:.0f} | {r.coverage:.3f} | {r.distance:.1f} | {r.views:.0f} | "
              f"{r.collisions:.0f} | {r.auc_distance:.3f} |" for r in rows]
    return "\n".join(lines) + "\n"
