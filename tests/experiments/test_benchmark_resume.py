"""A benchmark resumes episodes saved under older options: ``PredNBVOptions.team_effort`` (the team's gain per metre
before it was the selection 'rate') dropped where it never acted, refused in one line on a team; options added since
completed by the value the episode ran with."""

import json
from dataclasses import replace

import pytest

from prednbv.errors import ConfigError
from prednbv.experiments import suite
from prednbv.experiments.benchmark import _save, episode_path, is_done, run_one


def _saved(tmp_path, team=None):
    """The tiny suite's first oracle episode (the start view only) saved under ``tmp_path``: (experiment, path)."""
    experiment = suite("tiny").experiments(["oracle"], 1, camera=(32, 24), max_steps=0, team=team)[0]
    assert _save(tmp_path, experiment, run_one(experiment)) == ""
    return experiment, episode_path(tmp_path, experiment)


def _edit(path, resolved=None, episode=None):
    data = json.loads(path.read_text())
    data["experiment"]["planner"]["resolved"].update(resolved or {})
    data["experiment"]["episode"].update(episode or {})
    path.write_text(json.dumps(data))


def test_an_episode_saved_with_team_effort_resumes_alone_and_is_refused_on_a_team(tmp_path):
    experiment, path = _saved(tmp_path)
    assert "team_effort" not in experiment.to_json()["planner"]["resolved"] and is_done(tmp_path, experiment)
    _edit(path, resolved={"team_effort": False})  # as every episode saved while the option existed
    assert is_done(tmp_path, experiment)
    _edit(path, resolved={"team_effort": True})  # the old tour's: no teammate, no claimed view, it never acted
    assert is_done(tmp_path, experiment)
    team, path = _saved(tmp_path / "team", team={"agents": 2})
    _edit(path, resolved={"team_effort": True})
    with pytest.raises(ConfigError, match=r"option team_effort, now the team selection 'rate' \(--team-selection"):
        is_done(tmp_path / "team", team)


def test_an_episode_saved_before_an_option_existed_resumes_as_run_with_its_old_value(tmp_path):
    experiment, path = _saved(tmp_path)
    data = json.loads(path.read_text())
    resolved = data["experiment"]["planner"]["resolved"]
    assert resolved["consensus"]["learnt"] is False and resolved["map_gain"]["stale_crossed"] is False
    del resolved["consensus"]["learnt"], resolved["map_gain"]["stale_crossed"]  # as saved before they existed
    path.write_text(json.dumps(data))
    assert is_done(tmp_path, experiment)
    with pytest.raises(ConfigError, match=r"other settings \(planner\.options\.consensus\.learnt"):
        is_done(tmp_path, replace(experiment, planner=replace(experiment.planner, options=(("consensus.learnt", True),),
                                                              label="oracle")))


def test_a_team_saved_with_the_joint_selection_is_refused_by_the_rate_default(tmp_path):
    experiment, path = _saved(tmp_path, team={"agents": 2})
    assert experiment.episode.selection == "rate" and is_done(tmp_path, experiment)
    _edit(path, resolved={"team_effort": False}, episode={"selection": "joint"})
    with pytest.raises(ConfigError, match="episode.selection: 'joint' saved, 'rate' asked for"):
        is_done(tmp_path, experiment)
    assert is_done(tmp_path, experiment.with_episode(selection="joint"))
