"""Teams of UAVs against a single one: coverage against time and against total distance, Table II for teams
(N agents, joint or independent selection) and the comparisons issue 27 asks, from episode records.

Time is the clock of a team's steps (:attr:`~prednbv.planning.episode.StepRecord.time`: metres at the team's one
constant speed; with rounds each round lasts its longest leg, with events a capture lands when its leg ends) and
a single agent's distance. A curve is a step
function: the coverage of the last view in the map by time t.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from prednbv.io import pyplot, save_figure


def team_of(record) -> tuple[str, int, str]:
    """(planner, agents, selection) of a record: 'rate', 'joint', 'greedy' or 'independent', '/together' added for
    a team that started side by side, '/events' for the asynchronous schedule, '/capture' for a stop judged on every
    capture ('/counted': its quiet run counted in captures), '/effort=W' for a greedy team's effort other than 1,
    '/hold=H' for a team that holds and '/land' for one that lands its legs in the air at the stop ('joint' for a
    single agent, whose views nobody shares)."""
    if record.agents == 1:
        return record.planner, 1, "joint"
    c = record.config
    start, schedule, judge = c.get("team_start", "spread"), c.get("schedule", "rounds"), c.get("team_judge", "round")
    effort, hold = c.get("effort", 1.0) if c["selection"] == "greedy" else 1.0, c.get("hold", 0.0)
    return record.planner, record.agents, (c["selection"] + ("" if start == "spread" else f"/{start}")
                                           + ("" if schedule == "rounds" else f"/{schedule}")
                                           + ("" if judge == "round" else f"/{judge}")
                                           + ("" if effort == 1.0 else f"/effort={effort:g}")
                                           + ("" if hold == 0 else f"/hold={hold:g}")
                                           + ("/land" if c.get("land_legs") else ""))


def alone(planner: str) -> str:
    """The planner a label flies as a single agent and as independent agents: NAME of NAME[KEY=VALUE] (the team
    options of a label act on claimed views only, as ``team_effort`` did before it became the selection 'rate')."""
    return planner.partition("[")[0]


def clocks(record) -> np.ndarray:
    """(S,) the time of each step: the team's round clock, or a single agent's distance flown."""
    return np.array([s.distance if s.time is None else s.time for s in record.steps], np.float64)


def coverage_at(record, t: float, by: str = "time") -> float:
    """Coverage once time (``by='time'``) or total distance (``by='distance'``) ``t`` has passed."""
    x = clocks(record) if by == "time" else np.array([s.distance for s in record.steps])
    seen = np.flatnonzero(x <= t + 1e-9)
    return float(record.steps[seen[-1]].coverage) if len(seen) else 0.0


def mean_coverage(record, t: float) -> float:
    """The record's coverage averaged over time 0 to ``t`` (the area under its step curve over ``t``)."""
    times = np.minimum(np.append(clocks(record), np.inf), t)
    coverage = np.array([s.coverage for s in record.steps], np.float64)
    return float(np.sum(coverage * np.diff(times)) / t) if t > 0 else 0.0


class Reach(NamedTuple):
    """When a record first reaches a coverage (all inf when it never does)."""

    time: float
    """Its clock then."""
    makespan: float
    """The longest agent distance by then."""
    distance: float
    """The team's total distance by then."""


def reach(record, coverage: float) -> Reach:
    """The :class:`Reach` of the first moment ``record`` has ``coverage`` (less 1e-9) or more."""
    t = clocks(record)
    hit = np.flatnonzero([s.coverage >= coverage - 1e-9 for s in record.steps])
    if len(hit) == 0:
        return Reach(np.inf, np.inf, np.inf)
    by = t <= t[hit[0]] + 1e-9
    agents = np.array([0 if s.agent is None else s.agent for s in record.steps])
    lengths = np.array([s.path_length for s in record.steps])
    per_agent = np.bincount(agents[by], weights=lengths[by], minlength=record.agents)
    return Reach(float(t[hit[0]]), float(per_agent.max()), float(per_agent.sum()))


def final_time(record) -> float:
    """The clock of the record's last view."""
    return float(clocks(record).max(initial=0.0))


# ----------------------------------------------------------------------------- tables
def table2(records) -> str:
    """Markdown Table II for teams: per planner, team size and selection, means over episodes."""
    rows = ["| planner | agents | selection | episodes | points seen | coverage | total distance (m) | makespan (m) "
            "| clock (m) | views | collisions | separation violations | waits |",
            "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for key in sorted({team_of(r) for r in records}):
        mine = [r for r in records if team_of(r) == key]
        rows.append(f"| `{key[0]}` | {key[1]} | {key[2]} | {len(mine)} | {_mean(mine, 'points_seen'):.0f} | "
                    f"{_mean(mine, 'coverage'):.3f} | {_mean(mine, 'distance'):.1f} | "
                    f"{np.mean([_makespan(r) for r in mine]):.1f} | {np.mean([final_time(r) for r in mine]):.1f} | "
                    f"{_mean(mine, 'views'):.1f} | {sum(r.collisions for r in mine)} | "
                    f"{sum(r.separation_violations for r in mine)} | {sum(r.waits for r in mine)} |")
    return "\n".join(rows)


def _mean(records, field: str) -> float:
    return float(np.mean([getattr(r, field) for r in records]))


def _makespan(record) -> float:
    return record.makespan if record.agents > 1 else record.distance


def must_holds(records) -> str:
    """Markdown: each team against the single agent (:func:`against_single`), joint against independent at equal
    time, and Pred-NBV's team against frontier's at equal total distance."""
    by = {(r.scene, r.seed, *team_of(r)): r for r in records}
    return "\n".join([against_single(records), "", _joint_vs_independent(records, by), "",
                      _prednbv_vs_frontier(records, by), "", distance_split(records)])


def saturation(record, within: float = 0.005) -> tuple[float, float, int]:
    """(metres flown until the record's coverage first comes within ``within`` of its final, metres after, views
    after), all agents together."""
    lengths = np.array([s.path_length for s in record.steps])
    first = int(np.flatnonzero([s.coverage >= record.coverage - within for s in record.steps])[0])
    return float(lengths[:first + 1].sum()), float(lengths[first + 1:].sum()), len(lengths) - first - 1


def with_single(records):
    """Yield (team, pairs) for each team (:func:`team_of`, agents > 1) in order: its records paired with the single
    agent's on the same object and seed, (team record, single record), those without one (or that did not fly) left
    out; teams with no pair are skipped."""
    by = {(r.scene, r.seed, *team_of(r)): r for r in records}
    for key in sorted({team_of(r) for r in records if r.agents > 1}):
        pairs = [(r, by.get((r.scene, r.seed, alone(key[0]), 1, "joint"))) for r in records if team_of(r) == key]
        pairs = [(r, s) for r, s in pairs if s is not None and s.distance > 0]
        if pairs:
            yield key, pairs


def distance_split(records) -> str:
    """Markdown: where each team's total distance goes (:func:`saturation`), over the single agent's total on the
    same object and seed (means), and the views after saturation (the single agent's alongside)."""
    rows = ["| planner | agents | selection | episodes | to saturation / single's total | after | views after "
            "(single's) | total / single's (median) |", "|---|---:|---|---:|---:|---:|---:|---:|"]
    for key, pairs in with_single(records):
        split = np.array([[*saturation(r), saturation(s)[2], r.distance / s.distance, s.distance] for r, s in pairs])
        rows.append(f"| `{key[0]}` | {key[1]} | {key[2]} | {len(pairs)} | {np.mean(split[:, 0] / split[:, 5]):.2f} "
                    f"| {np.mean(split[:, 1] / split[:, 5]):.2f} | {split[:, 2].mean():.1f} ({split[:, 3].mean():.1f}) "
                    f"| {split[:, 4].mean():.2f} ({np.median(split[:, 4]):.2f}) |")
    return "\n".join(rows)


def against_single(records, slack: float = 0.0) -> str:
    """Markdown: each team against the single agent on the same object and seed: time and total distance to the
    single agent's final coverage less ``slack``, over its makespan and distance."""
    less = f" − {slack:g}" if slack else ""
    rows = [f"| planner | agents | selection | reached | time to single's coverage{less} / single's makespan "
            "(median, max) | total distance then / single's (median, max) | final total distance / single's "
            "(median) |", "|---|---:|---|---:|---:|---:|---:|"]
    for key, pairs in with_single(records):
        reached = [reach(r, s.coverage - slack) for r, s in pairs]
        time = np.array([h.time / s.distance for h, (_, s) in zip(reached, pairs, strict=True)])
        dist = np.array([h.distance / s.distance for h, (_, s) in zip(reached, pairs, strict=True)])
        final = np.array([r.distance / s.distance for r, s in pairs])
        rows.append(f"| `{key[0]}` | {key[1]} | {key[2]} | {np.isfinite(time).sum()}/{len(pairs)} | "
                    f"{np.median(time):.2f}, {time.max():.2f} | {np.median(dist):.2f}, {dist.max():.2f} | "
                    f"{np.median(final):.2f} |")
    return "\n".join(rows)


def _joint_vs_independent(records, by) -> str:
    """Rate, joint and greedy teams against independent ones, and rate and greedy against joint ones
    (:func:`_at_equal_time`)."""
    return "\n\n".join(_at_equal_time(records, by, mine, theirs) for mine, theirs in
                        (("rate", "independent"), ("joint", "independent"), ("greedy", "independent"),
                         ("rate", "joint"), ("greedy", "joint")))


def _counterpart(by, r, planner: str, agents: int, selection: str, theirs: str):
    """The team of selection ``theirs`` with ``r``'s object, seed, start and schedule (planner: ``planner``),
    judged as ``r`` or, failing that, per round; None if none was run."""
    parts = [p for p in selection.split("/")[1:] if not p.startswith(("effort=", "hold=")) and p != "land"]
    for tail in dict.fromkeys(["/".join(parts), "/".join(p for p in parts if p not in ("capture", "counted"))]):
        other = by.get((r.scene, r.seed, planner, agents, f"{theirs}/{tail}" if tail else theirs))
        if other is not None:
            return other
    return None


def _at_equal_time(records, by, mine: str, theirs: str) -> str:
    """Markdown: coverage of the teams of selection ``mine`` less that of ``theirs`` (same object, seed, start
    and schedule) at equal time and at 0.25 / 0.5 × the single agent's makespan."""
    rows = [f"| planner | agents | start/schedule | episodes | coverage {mine} − {theirs} at equal time (mean, min) "
            "| averaged over time to then (mean, min) | at 0.25 / 0.5 × the single agent's makespan (mean, min) |",
            "|---|---:|---|---:|---:|---:|---:|"]
    for planner, agents, selection in sorted({team_of(r) for r in records if r.agents > 1}):
        if not selection.startswith(mine):
            continue
        gaps, means, early = [], [], []
        for r in records:
            base = planner if theirs != "independent" else alone(planner)
            other = _counterpart(by, r, base, agents, selection, theirs)
            if team_of(r) == (planner, agents, selection) and other is not None:
                t = min(final_time(r), final_time(other))
                gaps.append(coverage_at(r, t) - coverage_at(other, t))
                means.append(mean_coverage(r, t) - mean_coverage(other, t))
                single = by.get((r.scene, r.seed, alone(planner), 1, "joint"))
                if single is not None:
                    early.append([coverage_at(r, f * single.distance) - coverage_at(other, f * single.distance)
                                  for f in (0.25, 0.5)])
        if gaps:
            at = " / ".join(f"{np.mean(g):+.3f}, {np.min(g):+.3f}" for g in np.array(early).reshape(-1, 2).T) \
                if early else "—"
            rows.append(f"| `{planner}` | {agents} | {selection.partition('/')[2] or 'spread'} | {len(gaps)} | "
                        f"{np.mean(gaps):+.3f}, {np.min(gaps):+.3f} | {np.mean(means):+.3f}, {np.min(means):+.3f} | "
                        f"{at} |")
    return "\n".join(rows)


def _prednbv_vs_frontier(records, by) -> str:
    rows = ["| planner | agents | selection | episodes | coverage − frontier's at equal total distance (mean, min) |",
            "|---|---:|---|---:|---:|"]
    for planner, agents, selection in sorted({team_of(r) for r in records if alone(r.planner) == "prednbv"}):
        gaps = []
        for r in records:
            other = by.get((r.scene, r.seed, "frontier", agents, selection)) or by.get(
                (r.scene, r.seed, "frontier", agents, selection.replace("rate", "joint", 1)))  # its rate is joint
            if team_of(r) == (planner, agents, selection) and other is not None:
                d = min(r.distance, other.distance)
                gaps.append(coverage_at(r, d, "distance") - coverage_at(other, d, "distance"))
        if gaps:
            rows.append(f"| `{planner}` | {agents} | {selection} | {len(gaps)} | {np.mean(gaps):+.3f}, "
                        f"{np.min(gaps):+.3f} |")
    return "\n".join(rows)


# ----------------------------------------------------------------------------- figure
def plot_coverage_vs_time(path, records, planners) -> None:
    """Mean coverage against time over the single agent's makespan (same object and seed), one panel per planner,
    a line per team size (solid: joint, dashed: independent)."""
    plt = pyplot()
    by = {(r.scene, r.seed, *team_of(r)): r for r in records}
    grid = np.linspace(0.0, 1.5, 151)
    fig, axes = plt.subplots(1, len(planners), figsize=(5 * len(planners), 4), squeeze=False)
    for ax, planner in zip(axes[0], planners, strict=True):
        for key in sorted(k for k in {team_of(r) for r in records} if k[0] == planner):
            curves = []
            for r in (r for r in records if team_of(r) == key):
                single = by.get((r.scene, r.seed, alone(planner), 1, "joint"))
                if single is not None and single.distance > 0:
                    curves.append([coverage_at(r, g * single.distance) for g in grid])
            if curves:
                ax.plot(grid, np.mean(curves, axis=0), ls="-" if key[2].startswith(("rate", "joint")) else "--",
                        label=f"N={key[1]}" + ("" if key[1] == 1 else f" {key[2]}"))
        ax.set(title=planner, xlabel="time / single agent's makespan", ylabel="coverage", ylim=(0, 1.02))
        ax.grid(alpha=0.3)
        ax.legend()
    save_figure(fig, path)
