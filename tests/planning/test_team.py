from dataclasses import replace

import numpy as np
import pytest

from prednbv.errors import ConfigError, PlanningError
from prednbv.geometry import look_at
from prednbv.planning import make_planner
from prednbv.planning.base import Planner
from prednbv.planning.episode import EpisodeConfig, EpisodeRecord, EpisodeRunner, run_episode
from prednbv.planning.episode.loop import decision_to
from prednbv.planning.episode.record import ImpossibleRecord
from prednbv.planning.team import TeamRunner, run_team_episode
from prednbv.planning.team.airspace import count_track_breaches
from prednbv.planning.team.separation import breaches, closest_approach, count_breaches, position_at, track, track_gap
from prednbv.sensors import DepthCamera

CAMERA = DepthCamera(96, 72)
CONFIG = EpisodeConfig(max_steps=3, seed=1, surface_samples=4000, map_resolution=0.08)


# ----------------------------------------------------------------------------- separation, by hand
def test_position_at_constant_speed_holds_the_end():
    leg = np.array([[0.0, 0, 0], [3, 0, 0], [3, 4, 0]])  # 3 m then 4 m
    np.testing.assert_allclose(position_at(track(leg), np.array([0.0, 1.5, 5.0, 7.0, 9.0])),
                               [[0, 0, 0], [1.5, 0, 0], [3, 2, 0], [3, 4, 0], [3, 4, 0]])
    np.testing.assert_allclose(position_at(track(leg[:1]), np.array([0.0, 2.0])), [[0, 0, 0], [0, 0, 0]])  # hovers
    np.testing.assert_allclose(position_at(track(leg, start=2.0), np.array([0.0, 3.0])), [[0, 0, 0], [1, 0, 0]])


@pytest.mark.parametrize("delay", [0.0, 2.0, 6.0])
def test_crossing_legs_closest_approach_is_exact(delay):
    # a flies x = 0 -> 10 from t = 0; b flies y = -5 -> 5 along x = 5 from t = delay: gap² = (t - 5)² + (t - delay
    # - 5)², smallest at t = 5 + delay / 2: delay / √2 (between any two samples: no sampling step)
    a = track(np.array([[0.0, 0, 0], [10, 0, 0]]))
    b = track(np.array([[5.0, -5, 0], [5, 5, 0]]), start=delay)
    assert track_gap(a, b) == pytest.approx(delay / np.sqrt(2), abs=1e-12)
    # from t = 8 on (after the closest moment for a delay under 6) the pair only draws apart: the gap at t = 8
    assert track_gap(a, b, since=8.0) == pytest.approx(np.hypot(8 - 5, 8 - delay - 5), abs=1e-12)


def test_head_on_legs_break_the_separation():
    a = np.array([[0.0, 0, 0], [10, 0, 0]])
    assert closest_approach([a, a[::-1]])[0, 1] == pytest.approx(0.0)  # they meet at x = 5 after 5 m
    assert breaches([a, a[::-1]], 1.0)[0, 1] and count_breaches([a, a[::-1]], 1.0) == 1


def test_parallel_legs_apart_keep_it():
    a = np.array([[0.0, 0, 0], [10, 0, 0]])
    b = a + [0, 3, 0]
    gaps = closest_approach([a, b])
    assert gaps[0, 1] == pytest.approx(3.0) and np.isinf(gaps[0, 0])
    assert not breaches([a, b], 2.0).any() and breaches([a, b], 3.5)[0, 1]


def test_an_agent_arriving_beside_a_hovering_one():
    # a flies 10 m to x = 10; b hovers at (10.5, 0, 0): nearest at the end, 0.5 m; a third far away never
    a, b, c = np.array([[0.0, 0, 0], [10, 0, 0]]), np.array([[10.5, 0, 0]]), np.array([[0.0, 50, 0]])
    gaps = closest_approach([a, b, c])
    assert gaps[0, 1] == pytest.approx(0.5) and gaps[1, 2] == pytest.approx(np.hypot(10.5, 50))
    assert count_breaches([a, b, c], 1.0) == 1 and count_breaches([a, b, c], 0.4) == 0


# ----------------------------------------------------------------------------- joint selection: claims
@pytest.mark.parametrize("name", ["frontier", "basic_nbv", "oracle"])
def test_a_claimed_view_leaves_nothing_for_a_teammate(scene, name):
    """The view a teammate claimed sees nothing more for the next agent (its gain is 0), and no view gains
    from a claim."""
    planner = make_planner(name, scene=scene)
    runner = EpisodeRunner(scene, planner, CAMERA, CONFIG)
    state = runner.reset()
    first = planner.select(state)
    assert first.index is not None and first.gains[first.index] > 0
    claimed = replace(state, claimed=first.pose[None], agent=1)
    second = planner.select(claimed)
    gains = second.gains if name != "oracle" else planner.scores(claimed).gains
    unclaimed = first.gains if name != "oracle" else planner.scores(state).gains
    assert gains[first.index] == 0 and np.all(gains <= unclaimed + 1e-9)
    assert second.index != first.index


# ----------------------------------------------------------------------------- team episodes
def _team(scene, agents=2, **changes):
    return run_team_episode(scene, make_planner("oracle", scene=scene), CAMERA,
                            replace(CONFIG, agents=agents, **{"schedule": "rounds", **changes}))


def test_a_team_of_one_is_the_single_agent_episode(scene):
    single = run_episode(scene, make_planner("oracle", scene=scene), CAMERA, CONFIG)
    runner = TeamRunner(scene, make_planner("oracle", scene=scene), CAMERA, CONFIG)
    runner.reset()
    while not runner.done:
        runner.round()
    team = runner.record()
    assert [s.index for s in team.steps] == [s.index for s in single.steps]
    np.testing.assert_array_equal(team.trajectory, single.trajectory)
    assert team.points_seen == single.points_seen and team.makespan == pytest.approx(single.distance)
    assert "agents" not in single.to_json() and "agent" not in single.to_json()["steps"][0]


@pytest.fixture(scope="module")
def team(scene):
    return _team(scene)


def test_team_episode_shares_the_map_and_keeps_apart(team):
    record = team
    assert record.agents == 2 and [s.agent for s in record.steps[:2]] == [0, 1]
    assert record.collisions == 0 and record.separation_violations == 0
    assert sum(record.agent_distances) == pytest.approx(record.distance)
    assert record.makespan == pytest.approx(max(record.agent_distances))
    times = [s.time for s in record.steps]
    assert times[:2] == [0.0, 0.0] and all(b >= a for a, b in zip(times, times[1:], strict=False))
    assert record.steps[-1].time >= record.makespan - 1e-9  # each round waits for its longest leg
    again = EpisodeRecord.from_json(record.to_json())
    assert again.agent_distances == record.agent_distances and again.steps[1].agent == 1


def test_team_episode_is_deterministic(scene, team):
    a, b = team, _team(scene)
    np.testing.assert_array_equal(a.trajectory, b.trajectory)
    assert [(s.agent, s.index) for s in a.steps] == [(s.agent, s.index) for s in b.steps]


def test_an_agent_whose_leg_would_break_the_separation_waits(scene):
    # the starts lie 3 bounding radii apart; with a separation just under that, legs that close in must wait
    gap = 2 * 1.5 * scene.target_radius
    record = _team(scene, separation=0.95 * gap)
    assert record.waits > 0 and record.separation_violations == 0
    for round_ in sorted({s.time for s in record.steps if s.time > 0}):
        legs = [s.waypoints for s in record.steps if s.time == round_]
        if len(legs) == 2:
            assert closest_approach(legs)[0, 1] >= 0.95 * gap


def test_team_config_and_record_refuse_the_impossible(scene, team):
    with pytest.raises(ConfigError, match="agents"):
        EpisodeConfig(agents=0)
    with pytest.raises(ConfigError, match="start_poses"):
        EpisodeConfig(agents=2, start_poses=np.eye(4)[None])
    with pytest.raises(ConfigError, match="selection"):
        EpisodeConfig(agents=2, selection="auction")
    with pytest.raises(PlanningError, match="nearer than the separation"):
        _team(scene, separation=100.0)
    data = team.to_json()
    with pytest.raises(ImpossibleRecord, match="makespan"):
        EpisodeRecord.from_json({**data, "makespan": data["makespan"] + 1})
    with pytest.raises(ImpossibleRecord, match="agent_distances"):
        EpisodeRecord.from_json({**data, "agent_distances": [1.0]})


def test_a_replayed_team_episode_gives_its_views_through_the_session(scene, team):
    from prednbv.planning.episode import episode_seeds
    from prednbv.planning.session import PlanningSession

    runner = EpisodeRunner(scene, make_planner("oracle", scene=scene), CAMERA, replace(CONFIG, agents=2))
    sensor_seed, planner_seed, _ = episode_seeds(CONFIG.seed)
    rng = np.random.default_rng(sensor_seed)
    session = PlanningSession(make_planner("oracle", scene=scene), CAMERA, runner.settings(), planner_seed)
    rounds = [[s for s in team.steps if s.time == t] for t in sorted({s.time for s in team.steps})]
    poses = np.stack([s.pose for s in rounds[0]])
    for taken, following in zip(rounds, rounds[1:], strict=False):
        before = len(session.state.observed)
        for step in taken:  # the round's captures, rebuilt from the poses, into the shared map
            session.add(CAMERA.capture(scene, step.pose, rng), step.pose, judge=False)
            poses[step.agent] = step.pose
        if taken is not rounds[0]:
            session.judge(before)
        views = session.next_views(poses, runner.config.separation)
        flown = {s.agent: s.pose for s in following}
        assert {a for a, v in enumerate(views) if v.pose is not None} == set(flown)
        for agent, pose in flown.items():
            np.testing.assert_array_equal(views[agent].pose, pose)


def test_a_team_starts_spread_or_together(scene):
    def starts(team_start):
        runner = TeamRunner(scene, make_planner("random"), CAMERA, replace(CONFIG, agents=3, team_start=team_start))
        runner.reset()
        return runner.poses[:, :3, 3], runner.config.separation

    spread, _ = starts("spread")  # 120° apart on the start ring of radius 1.5 bounding radii
    radius = 1.5 * scene.target_radius
    assert np.linalg.norm(spread[0] - spread[1]) == pytest.approx(radius * np.sqrt(3), rel=1e-6)
    together, separation = starts("together")  # 2 × separation apart along the ring: a chord a little shorter
    gap = np.linalg.norm(together[0] - together[1])
    assert separation < gap <= 2 * separation and np.allclose(together[0], spread[0])


# ----------------------------------------------------------------------------- the asynchronous schedule
class Scripted(Planner):
    """Each agent flies to its own list of places in turn (aimed at the box): the one after where it is; then it
    has none."""

    name = "scripted"

    def __init__(self, places):
        self.places = [np.asarray(p, np.float64) for p in places]

    def candidates(self, state):
        return np.stack([look_at(p, np.array([0.0, 0, 0.5])) for p in self.places[state.agent]])

    def select(self, state):
        at = np.flatnonzero(np.all(self.places[state.agent] == state.position, axis=1))
        k = int(at[0]) + 1 if len(at) else 0
        if k >= len(self.places[state.agent]):
            return decision_to(state, self.candidates(state), 0)._replace(index=None, reason="script done")
        return decision_to(state, self.candidates(state), k)

    def stop_reason(self, state, before, ratio):
        return ""


def _scripted(scene, starts, places, schedule="events", **changes) -> TeamRunner:
    poses = np.stack([look_at(np.asarray(p, np.float64), np.array([0.0, 0, 0.5])) for p in starts])
    config = replace(CONFIG, agents=len(starts), start_poses=poses, schedule=schedule, max_steps=10, **changes)
    runner = TeamRunner(scene, Scripted(places), CAMERA, config)
    runner.reset()
    while not runner.done:
        runner.event() if schedule == "events" else runner.round()
    return runner


# agent 0 flies 3 m then 4 m, agent 1 5 m then 4 m (straight legs in free space beside the 2 x 1 x 1 m box)
STARTS = [(3.0, 0, 0.5), (-3.0, -2, 0.5)]
PLACES = [[(3.0, 3, 0.5), (3.0, -1, 0.5)], [(-3.0, 3, 0.5), (-3.0, -1, 0.5)]]


def test_events_land_in_the_order_their_legs_end(scene):
    runner = _scripted(scene, STARTS, PLACES)
    record = runner.record()
    np.testing.assert_array_equal([position_at(t, np.zeros(1))[0] for t in runner.airspace.tracks()], STARTS)
    assert [(s.agent, s.time) for s in record.steps] == [(0, 0), (1, 0), (0, 3), (1, 5), (0, 7), (1, 9)]
    assert [s.path_length for s in record.steps[2:]] == pytest.approx([3, 5, 4, 4])
    assert record.agent_distances == pytest.approx([7, 9]) and record.makespan == pytest.approx(9)
    assert record.stop_reason == "script done" and record.waits == 0 and record.separation_violations == 0
    rounds = _scripted(scene, STARTS, PLACES, schedule="rounds").record()  # a round waits for its longest leg
    assert [(s.agent, s.time) for s in rounds.steps] == [(0, 0), (1, 0), (0, 5), (1, 5), (0, 9), (1, 9)]


def test_an_agent_waits_for_a_teammate_to_pass(scene):
    # agent 0 flies 8 m along y = -2 from x = 4 to x = -4; agent 1 lands after 1 m at (0, -3.5) and wants (0, -1)
    # next, 2.5 m across agent 0's line: flown from t = 1 it would hold (0, -1) from t = 3.5, and agent 0 would
    # pass 1 m from it at t = 4, under the 1.2 m kept; so agent 1 waits until agent 0 lands at t = 8, then flies
    # (t = 8 .. 10.5); the nearest the two ever come is 1.5 m (agent 0 passing agent 1's start)
    starts, places = [(4.0, -2, 0.5), (1.0, -3.5, 0.5)], [[(-4.0, -2, 0.5)], [(0.0, -3.5, 0.5), (0.0, -1, 0.5)]]
    runner = _scripted(scene, starts, places, separation=1.2)
    record = runner.record()
    assert [(s.agent, s.time) for s in record.steps] == [(0, 0), (1, 0), (1, 1), (0, 8), (1, 10.5)]
    assert record.waits == 1 and record.separation_violations == 0
    tracks = runner.airspace.tracks()
    assert track_gap(*tracks) == pytest.approx(1.5) and count_track_breaches(tracks, 1.6) == 1
    flown_at_once = track([starts[0], places[0][0]]), track(places[1], start=1.0)  # had agent 1 not waited
    assert track_gap(*flown_at_once) == pytest.approx(1.0)


def test_an_event_scheduled_team_is_deterministic_and_keeps_apart(scene):
    a, b = (_team(scene, schedule="events", max_steps=2) for _ in range(2))
    assert [(s.agent, s.index, s.time) for s in a.steps] == [(s.agent, s.index, s.time) for s in b.steps]
    assert a.collisions == 0 and a.separation_violations == 0 and len(a.steps) > 2
    flown = np.zeros(2)
    for s in a.steps:  # an agent's capture lands no sooner than the metres it has flown
        flown[s.agent] += s.path_length
        assert s.time >= flown[s.agent] - 1e-9
    assert a.to_json()["config"]["schedule"] == "events"


def test_run_episode_is_one_agent(scene):
    with pytest.raises(ConfigError, match="run_team_episode"):
        run_episode(scene, make_planner("random"), CAMERA, replace(CONFIG, agents=2))


@pytest.mark.parametrize("name", ["oracle", "prednbv-paper"])
def test_rate_ranks_a_teammate_by_gain_per_metre(scene, name):
    """With ``selection='rate'`` a decision with claims ranks by the gain left over (straight distance + revisit
    radius), keeping τ of the best rate; with nothing claimed, and with 'joint', it ranks as the planner alone."""
    from prednbv.planning.prednbv.oracle import FixedCompleter
    from prednbv.planning.team.assign import team_state

    planner = make_planner(name, scene=scene) if name == "oracle" else make_planner(
        name, completer=FixedCompleter(scene.surface_samples(4000, seed=1)))
    state = EpisodeRunner(scene, planner, CAMERA, CONFIG).reset()
    alone = team_state(state, state.pose, 0, [], "rate", 1.0)
    assert alone.rate and not team_state(state, state.pose, 0, [], "joint", 1.0).rate
    np.testing.assert_array_equal(planner.rank(alone).gains, planner.rank(state).gains)
    first = planner.select(state)
    rate, joint = (team_state(state, state.pose, 1, [first.pose], s, 1.0) for s in ("rate", "joint"))
    poses = planner.candidates(rate)
    metres = np.linalg.norm(poses[:, :3, 3] - state.position, axis=1) + planner.revisit_radius(rate)
    np.testing.assert_allclose(planner.rank(rate).gains, planner.rank(joint).gains / metres)
    assert planner.rank(rate).fraction == planner.rank(joint).fraction == planner.options.fraction


def test_a_team_picks_by_rate_by_default_and_an_old_record_keeps_its_selection():
    import argparse

    from prednbv.experiments.arguments import add_episode_arguments

    parser = argparse.ArgumentParser()
    add_episode_arguments(parser)
    assert EpisodeConfig(agents=2).selection == "rate" == parser.parse_args([]).team_selection
    old = {**EpisodeConfig(agents=2).to_json(), "selection": "joint"}  # a team saved before 'rate' existed
    assert EpisodeConfig.from_json(old).selection == "joint"
    assert "selection" not in EpisodeConfig().to_json()  # a single agent's record has no team fields


def test_a_team_stepped_by_index_flies_an_event_or_a_round(scene):
    runner = TeamRunner(scene, make_planner("random"), CAMERA, replace(CONFIG, agents=2, schedule="events"))
    runner.reset()
    assert runner.deciding().tolist() == [True, True]
    landed = runner.step_to([0, 18])  # both fly, the shorter leg lands
    assert len(landed) == 1 and runner.deciding().tolist() == [a == landed[0].agent for a in range(2)]
    rounds = TeamRunner(scene, make_planner("random"), CAMERA, replace(CONFIG, agents=2, schedule="rounds"))
    rounds.reset()
    assert len(rounds.step_to([0, 18])) == 2 and rounds.deciding().all()
    with pytest.raises(ConfigError, match="schedule"):
        EpisodeConfig(agents=2, schedule="auction")


# ----------------------------------------------------------------------------- MAP-NBV's greedy, the stop per capture
def test_greedy_ranks_by_gain_share_less_effort(scene):
    """With ``effort`` a view is worth its gain over the best gain with nothing claimed, less effort × its
    distance over the farthest candidate's, and the best such view wins (not the nearest keeping τ)."""
    from prednbv.planning.prednbv.options import PredNBVOptions

    planner = make_planner("oracle", scene=scene, options=PredNBVOptions.paper())
    state = EpisodeRunner(scene, planner, CAMERA, CONFIG).reset()
    first = planner.select(state)
    claimed = replace(state, claimed=first.pose[None], agent=1, effort=0.5)
    poses, best = planner.candidates(state), planner.scores(state).gains.max()
    distance = np.linalg.norm(poses[:, :3, 3] - state.position, axis=1)
    net = planner.scores(claimed).gains / best - 0.5 * distance / distance.max()
    np.testing.assert_allclose(planner.rank(claimed).gains, net)
    assert planner.rank(claimed).gains[first.index] == pytest.approx(-0.5 * distance[first.index] / distance.max())
    decision = planner.select(claimed)
    assert decision.index == np.flatnonzero(decision.reachable)[np.argmax(net[decision.reachable])]
    alone = planner.select(replace(state, effort=0.0))  # no effort, nothing claimed: the best gain wins
    assert alone.gains[alone.index] == pytest.approx(1.0) and planner.bid(replace(state, effort=0.0)) == 1.0


def test_greedy_lets_the_agent_with_the_best_pair_go_first(scene):
    """The agent already at the best view bids its whole gain share (1, no effort) and decides first; 'joint'
    keeps the agents' order."""
    from prednbv.planning.team.assign import next_agent, team_state

    planner = make_planner("oracle", scene=scene)
    state = EpisodeRunner(scene, planner, CAMERA, CONFIG).reset()
    best = planner.candidates(state)[int(np.argmax(planner.rank(state).gains))]
    states = {a: team_state(state, pose, a, [], "greedy", 1.0) for a, pose in enumerate([state.pose, best])}
    assert planner.bid(states[1]) == pytest.approx(1.0) and planner.bid(states[0]) < 1.0
    assert next_agent(planner, states, "greedy") == 1 and next_agent(planner, states, "joint") == 0
    assert team_state(state, best, 1, [best], "independent", 1.0).claimed.shape == (0, 4, 4)
    assert team_state(state, best, 1, [best], "joint", 1.0).effort is None


@pytest.mark.parametrize("schedule", ["rounds", "events"])
def test_a_greedy_team_is_deterministic_and_keeps_apart(scene, schedule):
    a, b = (_team(scene, selection="greedy", schedule=schedule, max_steps=2) for _ in range(2))
    assert [(s.agent, s.index, s.time) for s in a.steps] == [(s.agent, s.index, s.time) for s in b.steps]
    assert a.collisions == 0 and a.separation_violations == 0 and len(a.steps) > 2
    assert a.to_json()["config"]["selection"] == "greedy" and a.to_json()["config"]["effort"] == 1.0


def test_a_stop_judged_per_capture_waits_for_every_agents_latest(scene):
    """With ``team_judge='capture'`` the paper's ratio rule judges every capture as it lands; the episode stops
    at the first capture after which every agent's latest one kept the points seen before / after >= the ratio."""
    from prednbv.planning.prednbv.options import PredNBVOptions

    planner = make_planner("oracle", scene=scene, options=PredNBVOptions.paper())
    config = replace(CONFIG, agents=2, schedule="events", team_judge="capture", max_steps=10, stop_ratio=0.9)
    record = run_team_episode(scene, planner, CAMERA, config)
    seen = np.array([s.points_seen for s in record.steps])
    quiet = seen[1:-1] / seen[2:] >= 0.9  # each capture after the two start views, against the one before it
    latest = {}
    for step, still in zip(record.steps[2:], quiet, strict=True):
        assert not (len(latest) == 2 and all(latest.values()))  # it would have stopped before this capture
        latest[step.agent] = still
    assert len(latest) == 2 and all(latest.values()) and record.stop_reason.endswith("every agent's latest capture")
    with pytest.raises(ConfigError, match="events"):
        EpisodeConfig(agents=2, schedule="rounds", team_judge="capture")
    with pytest.raises(ConfigError, match="effort"):
        EpisodeConfig(agents=2, effort=-1.0)


def test_the_session_gives_one_agents_event_driven_view(scene):
    """``next_view_of``: with nothing claimed the single agent's view; with a teammate's target in flight claimed,
    a view that leaves what the teammate will see (its gain there is 0); independent: as if nothing were claimed."""
    from prednbv.planning.episode import episode_seeds
    from prednbv.planning.session import PlanningSession

    runner = EpisodeRunner(scene, make_planner("frontier"), CAMERA, CONFIG)
    start = runner.reset().pose
    sessions = []
    for _ in range(3):
        sensor_seed, planner_seed, _ = episode_seeds(CONFIG.seed)
        session = PlanningSession(make_planner("frontier"), CAMERA, runner.settings(), planner_seed)
        session.add(CAMERA.capture(scene, start, np.random.default_rng(sensor_seed)), start)
        sessions.append(session)
    alone = sessions[0].next_view()
    np.testing.assert_array_equal(sessions[1].next_view_of(0, start).pose, alone.pose)
    teammate = sessions[1].next_view_of(1, start, [alone.pose])
    assert teammate.decision.gains[alone.decision.index] == 0 and not np.array_equal(teammate.pose, alone.pose)
    np.testing.assert_array_equal(sessions[2].next_view_of(1, start, [alone.pose], "independent").pose, alone.pose)
    with pytest.raises(ConfigError, match="selection"):
        sessions[2].next_view_of(1, start, [], "auction")
    for agent, effort, what in ((-1, 1.0, "agent"), (1.5, 1.0, "agent"), (1, -0.5, "effort")):
        with pytest.raises(ConfigError, match=what):
            sessions[2].next_view_of(agent, start, [], "greedy", effort)


def test_a_team_flies_events_by_default_and_an_old_record_rounds():
    assert EpisodeConfig(agents=2).schedule == "events"
    old = EpisodeConfig(agents=2).to_json()
    del old["schedule"]  # written before the schedule existed
    assert EpisodeConfig.from_json(old).schedule == "rounds"


# ----------------------------------------------------------------------------- the hold, the stop counted in captures
def test_share_left_is_the_best_gain_left_over_the_best_unclaimed(scene):
    """``share_left``: 1 with nothing claimed (the best open view is the best), 0 from the agent's own best view
    claimed by a teammate at the same place (it leaves it nothing); planners that do not score views say 1."""
    from prednbv.planning.prednbv.options import PredNBVOptions
    from prednbv.planning.team.assign import holds, team_state

    planner = make_planner("oracle", scene=scene, options=PredNBVOptions.paper())
    state = EpisodeRunner(scene, planner, CAMERA, CONFIG).reset()
    open_ = planner.not_revisited(state, planner.candidates(state))
    gains = planner.scores(state).gains
    assert planner.share_left(state) == pytest.approx(gains[open_].max() / gains.max())
    every = team_state(state, state.pose, 1, list(planner.candidates(state)), "rate", 1.0)  # all claimed
    assert planner.share_left(every) == 0.0 and holds(planner, every, 0.1) and not holds(planner, every, 0.0)
    assert not holds(planner, team_state(state, state.pose, 0, [], "rate", 1.0), 1.0)  # nothing claimed: flies
    assert make_planner("frontier").share_left(every) == 1.0
    with pytest.raises(ConfigError, match="hold"):
        EpisodeConfig(agents=2, hold=1.5)


@pytest.mark.parametrize("schedule", ["rounds", "events"])
def test_a_team_that_holds_flies_fewer_legs_and_keeps_apart(scene, schedule):
    free, held = (_team(scene, schedule=schedule, max_steps=3, hold=h) for h in (0.0, 1.0))
    assert held.collisions == 0 and held.separation_violations == 0 and held.to_json()["config"]["hold"] == 1.0
    assert free.agent_distances[1] > 0 and held.agent_distances[1] == 0  # hold 1: agent 1 always has a claim


def test_a_quiet_judgement_counts_its_captures():
    """With ``captures`` the quiet run grows by that many: two quiet captures in a row on one judgement."""
    from prednbv.observation import ObservedCloud
    from prednbv.planning.prednbv.layers.quiet import QuietRun
    from prednbv.planning.prednbv.options import QuietOptions

    observed = ObservedCloud(0.1)
    observed.add(np.random.default_rng(0).uniform(0, 1, (500, 3)))
    run = QuietRun(QuietOptions(captures=2))
    assert run.verdict(observed, len(observed), "quiet", 0.1).enough is False  # one capture: not yet
    run.reset()
    assert run.verdict(observed, len(observed), "quiet", 0.1, captures=2).enough
    assert run.verdict(observed, len(observed), "", 0.1, captures=3).run == 5  # no new surface: quiet too


def test_a_team_that_lands_its_legs_takes_their_captures(scene):
    """With ``land_legs`` the legs in the air when the stop rule fires land: the same episode until the stop,
    then one capture per leg in the air, each counted in its agent's distance, the clock at the last landing."""
    from prednbv.planning.prednbv.options import PredNBVOptions

    config = replace(CONFIG, agents=2, schedule="events", max_steps=10, stop_ratio=0.9)
    free, land = (run_team_episode(scene, make_planner("oracle", scene=scene, options=PredNBVOptions.paper()),
                                   CAMERA, replace(config, land_legs=flag)) for flag in (False, True))
    assert free.stop_reason.startswith("converged") and land.stop_reason == free.stop_reason
    n = len(free.steps)
    assert [(s.agent, s.index) for s in land.steps[:n]] == [(s.agent, s.index) for s in free.steps]
    assert len(land.steps) == n + 1 and land.steps[-1].agent != free.steps[-1].agent  # the teammate in the air
    assert land.steps[-1].time >= free.steps[-1].time and land.separation_violations == 0
    assert sum(land.agent_distances) == pytest.approx(land.distance) == pytest.approx(
        free.distance + land.steps[-1].path_length)
