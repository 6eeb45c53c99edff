"""Running experiments: build the scene, sensor and planner of an :class:`~prednbv.experiments.config.Experiment`,
fly the episode, and return its typed :class:`~prednbv.planning.episode.EpisodeRecord`."""

from __future__ import annotations

from typing import NamedTuple

from prednbv.errors import ConfigError
from prednbv.experiments.config import Experiment
from prednbv.planning.episode import EpisodeRecord, run_episode
from prednbv.planning.team import run_team_episode


class EpisodeSetup(NamedTuple):
    """What one episode runs with: a Scene, a Planner, a Sensor, the EpisodeConfig, the completer's name and the
    sensor's PoseError (None: none)."""

    scene: object
    planner: object
    sensor: object
    config: object
    completer: str
    pose_error: object = None


def build(experiment: Experiment, warn=None) -> EpisodeSetup:
    """The scene, planner, sensor and episode config of ``experiment``; ``warn`` gets one-line warnings."""
    from prednbv.limits import MAX_POINTS, check_count
    from prednbv.planning import make_planner, planner_spec

    if not isinstance(experiment, Experiment):
        raise ConfigError(f"need an Experiment, got {type(experiment).__name__}; build one with "
                          "Experiment(SceneConfig(...), PlannerConfig(...))")
    check_count("surface_samples", experiment.episode.surface_samples, MAX_POINTS)
    scene = experiment.scene.build()
    spec = planner_spec(experiment.planner.name)
    completer, description = None, spec.predicts_with
    if spec.needs == "completer":
        from prednbv.completion.shipped import default_completer

        completer, description = default_completer(experiment.planner.checkpoint, warn=warn)
    planner = make_planner(experiment.planner.name, completer=completer, scene=scene,
                           options=experiment.planner.built_options(),
                           surface_samples=experiment.episode.surface_samples)
    return EpisodeSetup(scene, planner, experiment.sensor.build(), experiment.episode, description,
                        experiment.sensor.pose_error_model())


def fly(experiment: Experiment, setup: EpisodeSetup, observers=()) -> EpisodeRecord:
    """Run the episode of ``setup`` (built from ``experiment``; ``observers`` as :func:`run_episode`'s); the record
    carries the object's name and class, the completer and the experiment. A team (``agents`` > 1) flies
    :func:`~prednbv.planning.team.run_team_episode`, one agent :func:`run_episode`."""
    run = run_team_episode if setup.config.agents > 1 else run_episode
    record = run(setup.scene, setup.planner, setup.sensor, setup.config, setup.pose_error, observers)
    record.planner, record.object_name, record.object_class = (experiment.planner.label, experiment.scene.label,
                                                               experiment.scene.group)
    record.completer, record.experiment = setup.completer, experiment.to_json()
    return record


def run_experiment(experiment: Experiment, warn=None) -> EpisodeRecord:
    """Build and fly ``experiment``'s episode (:func:`build`, :func:`fly`)."""
    return fly(experiment, build(experiment, warn))
