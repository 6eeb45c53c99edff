"""A benchmark resumes episodes saved while the team's gain per metre was ``PredNBVOptions.team_effort``: off (every
single agent's) as today's planner; on, or a team of another selection, refused in one line."""

import json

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


def test_an_episode_saved_with_team_effort_off_resumes_and_on_is_refused(tmp_path):
    experiment, path = _saved(tmp_path)
    assert "team_effort" not in experiment.to_json()["planner"]["resolved"] and is_done(tmp_path, experiment)
    _edit(path, resolved={"team_effort": False})  # as every episode saved while the option existed
    assert is_done(tmp_path, experiment)
    _edit(path, resolved={"team_effort": True})
    with pytest.raises(ConfigError, match=r"option team_effort, now the team selection 'rate' \(--team-selection"):
        is_done(tmp_path, experiment)


def test_a_team_saved_with_the_joint_selection_is_refused_by_the_rate_default(tmp_path):
    experiment, path = _saved(tmp_path, team={"agents": 2})
    assert experiment.episode.selection == "rate" and is_done(tmp_path, experiment)
    _edit(path, resolved={"team_effort": False}, episode={"selection": "joint"})
    with pytest.raises(ConfigError, match="episode.selection: 'joint' saved, 'rate' asked for"):
        is_done(tmp_path, experiment)
    assert is_done(tmp_path, experiment.with_episode(selection="joint"))
