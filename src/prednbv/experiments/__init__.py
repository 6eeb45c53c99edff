"""Experiments as typed configs: presets and suites in one registry, a runner and executors.

>>> from prednbv.experiments import SUITES, run_suite
>>> outcome = run_suite("tiny", out="runs/tiny")          # every planner of the suite; tables in runs/tiny
>>> print(outcome.markdown)

One episode: ``run_experiment(Experiment(SceneConfig(object_class="rocket"), PlannerConfig("frontier")))``.
"""

from __future__ import annotations

from typing import NamedTuple

from prednbv.experiments.config import DEFAULT_CAMERA, Experiment, PlannerConfig, SceneConfig, SensorConfig
from prednbv.experiments.presets import SUITES, Suite, mesh_folder_suite, suite
from prednbv.experiments.runner import run_experiment

__all__ = ["DEFAULT_CAMERA", "Experiment", "PlannerConfig", "SUITES", "SceneConfig", "SensorConfig", "Suite",
           "SuiteOutcome", "mesh_folder_suite", "run_experiment", "run_experiments", "run_suite", "suite"]


class SuiteOutcome(NamedTuple):
    """A finished benchmark: its records (EpisodeRecords), failed episodes, and the Markdown summary."""

    records: list
    errors: list[str]
    total: int
    markdown: str


def run_suite(name_or_suite, out, planners=None, seeds: int = 1, executor: str = "processes", jobs: int = 1,
              address: str | None = None, title: str | None = None, **overrides) -> SuiteOutcome:
    """Run a suite (a name in :data:`SUITES` or a :class:`Suite`) into ``out``, resuming what is saved there, and
    write its tables; ``overrides`` go to :meth:`Suite.experiments` (options, checkpoint, camera, max_steps...)."""
    chosen = suite(name_or_suite) if isinstance(name_or_suite, str) else name_or_suite
    title = title or f"prednbv benchmark: {name_or_suite if isinstance(name_or_suite, str) else chosen.description}"
    return run_experiments(chosen.experiments(planners, seeds, **overrides), out, executor, jobs, address,
                           f"{title}, {seeds} seed(s)")


def run_experiments(experiments, out, executor: str = "processes", jobs: int = 1, address: str | None = None,
                    title: str = "prednbv benchmark") -> SuiteOutcome:
    """Run ``experiments`` into ``out`` as a benchmark (resumable) and write its tables and curves."""
    from prednbv.analysis.benchmark_report import write_benchmark_outputs
    from prednbv.experiments.benchmark import run_benchmark
    from prednbv.outputs import output_folder

    settings = {"objects": sorted({e.scene.label for e in experiments})}
    with output_folder(out, "benchmark", settings, mode="resume", keep="episodes/*/*.json"):
        outcome = run_benchmark(experiments, out, executor, jobs, address)
        text = write_benchmark_outputs(out, outcome.records, outcome.errors, title)
    return SuiteOutcome(outcome.records, outcome.errors, outcome.total, text)
