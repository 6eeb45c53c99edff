"""Teams of UAVs (issue 27): N = 1, 2, 4 agents on a few objects, rate (the default), joint, greedy and independent
selection; Table II for teams, each team against the single agent (time and total distance to the single agent's
final coverage), each selection against independent (and joint) at equal time, Pred-NBV's team against
frontier's at equal total distance, and coverage against time for N = 1, 2, 4.

Each (N, selection) runs as a resumable benchmark of its own (``OUT/<suite>/n<N>-<selection>``, as
``prednbv benchmark --agents N --team-selection S`` would); the team tables and the figure go to ``OUT``.

Run: OMP_NUM_THREADS=1 PYTHONPATH=src .venv/bin/python benchmarks/bench_team.py --out runs/bench_team
     [--suites paper20 real-dev] [--objects airplane-0 tower-0 bottle dog] [--planners prednbv frontier]
     [--agents 1 2 4] [--seeds 1]
"""

import argparse
from dataclasses import replace
from pathlib import Path

from prednbv.analysis.team import against_single, must_holds, plot_coverage_vs_time, table2, team_of
from prednbv.experiments import SUITES, run_experiments
from prednbv.experiments.arguments import parse_planner_options


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="runs/bench_team")
    parser.add_argument("--suites", nargs="+", default=["paper20", "real-dev"])
    parser.add_argument("--objects", nargs="*", default=["airplane-0", "tower-0", "bottle", "dog"],
                        help="scene labels to keep (each from whichever suite has it)")
    parser.add_argument("--planners", nargs="+", default=["prednbv", "frontier"])
    parser.add_argument("--agents", nargs="+", type=int, default=[1, 2, 4])
    parser.add_argument("--selections", nargs="+", default=["rate", "independent"],
                        choices=["rate", "joint", "independent", "greedy"])
    parser.add_argument("--starts", nargs="+", default=["spread"], choices=["spread", "together"],
                        help="where teams start (EpisodeConfig.team_start); 'together' runs go to n<N>-<selection>-"
                             "together")
    parser.add_argument("--schedules", nargs="+", default=["events"], choices=["rounds", "events"],
                        help="when teams plan (EpisodeConfig.schedule); 'events' runs go to n<N>-<selection>[-<start>]"
                             "-events")
    parser.add_argument("--team-judge", default="round", choices=["round", "capture", "counted"],
                        help="what the stop rule judges (EpisodeConfig.team_judge); 'capture' runs go to "
                             "n<N>-...-capture")
    parser.add_argument("--effort", type=float, default=1.0,
                        help="the weight of control effort with --selections greedy (EpisodeConfig.effort); other "
                             "weights' runs go to n<N>-...-effort=W")
    parser.add_argument("--hold", type=float, default=0.0,
                        help="EpisodeConfig.hold: an agent whose best view promises under this share of the best "
                             "with nothing claimed does not fly; runs with a hold go to n<N>-...-hold=H")
    parser.add_argument("--land-legs", action="store_true",
                        help="EpisodeConfig.land_legs: the legs in the air when the team stops land and capture; "
                             "such runs go to n<N>-...-land")
    parser.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                        help="a planner option (as prednbv run's) for the planners that take it; they are labelled "
                             "NAME[KEY=VALUE] and their runs go to n<N>-...-KEY=VALUE")
    parser.add_argument("--seeds", type=int, default=1)
    parser.add_argument("--report", action="store_true",
                        help="run nothing: tabulate every episode saved under --out (all planners and seeds)")
    parser.add_argument("--report-seeds", nargs="+", type=int,
                        help="with --report, only these seeds' episodes (e.g. the held-out seed)")
    args = parser.parse_args()
    records = saved(args.out) if args.report else run(args)
    records = [r for r in records if args.report_seeds is None or r.seed in args.report_seeds]
    if not records:
        raise SystemExit(f"no episodes under {args.out}")
    write_tables(Path(args.out), records, list(dict.fromkeys(r.planner for r in records)))


def run(args) -> list:
    """Run (or resume) every (N, selection) benchmark; their records."""
    suites = {name: _only(SUITES[name], args.objects) for name in args.suites}
    options = parse_planner_options(args.option, False)
    records = []
    teams = [(1, "joint", "spread", "rounds")] if 1 in args.agents else []
    teams += [(n, sel, start, schedule) for n in args.agents if n > 1 for schedule in args.schedules
              for start in args.starts for sel in args.selections]
    for agents, selection, start, schedule in teams:  # smaller teams first: a run cut short compares them everywhere
        for name, chosen in suites.items():
            if chosen is None:
                continue
            folder = (f"{args.out}/{name}/n{agents}-{selection}" + ("" if start == "spread" else f"-{start}")
                      + ("" if schedule == "rounds" else f"-{schedule}") + "".join(f"-{o}" for o in args.option)
                      + ("" if args.team_judge == "round" else f"-{args.team_judge}")
                      + ("" if args.effort == 1.0 or selection != "greedy" else f"-effort={args.effort:g}")
                      + ("" if args.hold == 0 else f"-hold={args.hold:g}") + ("-land" if args.land_legs else ""))
            team = {} if agents == 1 else {"agents": agents, "selection": selection, "team_start": start,
                                           "schedule": schedule, "team_judge": args.team_judge,
                                           "effort": args.effort, "hold": args.hold, "land_legs": args.land_legs}
            experiments = [replace(e, planner=replace(e.planner, label=_label(e.planner)))
                           for e in chosen.experiments(args.planners, args.seeds, options=options, team=team)]
            outcome = run_experiments(experiments, folder, title=f"prednbv benchmark: {name}, {args.seeds} seed(s)")
            records += outcome.records
            for error in outcome.errors:
                print("error:", error)
    return records


def _label(planner) -> str:
    """A planner's table name: NAME, or NAME[KEY=VALUE,...] with options."""
    return planner.name + (f"[{','.join(f'{k}={v}' for k, v in planner.options)}]" if planner.options else "")


def saved(out) -> list:
    """Every episode record saved under ``out``."""
    from prednbv.planning.episode import EpisodeRecord

    return [EpisodeRecord.load(p) for p in sorted(Path(out).glob("*/n*-*/episodes/*/*.json"))]


def write_tables(out: Path, records, planners) -> None:
    """team.md (Table II for teams, the comparisons) and coverage_vs_time.png in ``out``; printed too."""
    text = (f"## Table II for teams\n\n{table2(records)}\n\n## Against the single agent\n\n{must_holds(records)}\n\n"
            f"Within 0.01 of the single agent's final coverage:\n\n{against_single(records, slack=0.01)}\n")
    (out / "team.md").write_text(text)
    plot_coverage_vs_time(out / "coverage_vs_time.png", records, planners)
    print(text)
    for r in sorted(records, key=lambda r: (r.scene, r.seed, r.planner, r.agents)):
        print(f"  {r.scene} s{r.seed} {r.planner} N={r.agents} {team_of(r)[2] if r.agents > 1 else ''}: coverage "
              f"{r.coverage:.3f}, distance {r.distance:.1f}, makespan {r.makespan if r.agents > 1 else r.distance:.1f}"
              f", views {r.views}, waits {r.waits}, stop: {r.stop_reason}")


def _only(chosen, labels):
    """``chosen`` with only the scenes labelled ``labels`` (None if it has none of them)."""
    scenes = tuple(s for s in chosen.scenes() if s.label in labels)
    return replace(chosen, scenes=lambda: scenes) if scenes else None


if __name__ == "__main__":
    main()
