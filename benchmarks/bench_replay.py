"""Replay of simulated episodes' bags: the same chosen views, and what a session's decision costs beside the loop's.

For each scene and sensor: fly the default Pred-NBV with an episode bag (``prednbv run --bag``), replay the bag
(``prednbv replay``) and compare, capture by capture, the replay's next view with the view the episode flew next;
time the decisions of both (the planner's own timings: prediction, scoring, path planning).

Run: OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_replay.py --out runs/replay [--max-steps 6]
"""

import argparse
import tempfile
from pathlib import Path

import numpy as np

from prednbv.experiments import Experiment, PlannerConfig, SceneConfig, SensorConfig
from prednbv.experiments.runner import build, fly
from prednbv.planning.episode import EpisodeConfig
from prednbv.ros.bag import EpisodeBag, session_meta
from prednbv.ros.replay import replay, settings_from_meta
from prednbv.scene import real_dev

STAGES = ("prediction", "scoring", "path_planning")


def scenes():
    paths = real_dev.fetch()
    by = {m.name: m for m in real_dev.REAL_DEV}
    yield SceneConfig(object_class="airplane", obstacles="airport", seed=0, family="classic", name="demo-airplane")
    for name in ("can", "bottle"):
        yield SceneConfig(mesh=str(paths[name]), size=by[name].size, up=by[name].up, name=name)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(tempfile.mkdtemp()))
    parser.add_argument("--max-steps", type=int, default=6)
    args = parser.parse_args()
    print("| scene | sensor | captures | same next view | episode decision (s, median) | replay decision (s) |")
    print("|---|---|---:|---:|---:|---:|")
    for scene in scenes():
        for sensor in (SensorConfig(), SensorConfig(kind="lidar")):
            experiment = Experiment(scene, PlannerConfig("prednbv"), sensor,
                                    EpisodeConfig(max_steps=args.max_steps, seed=0))
            setup = build(experiment)
            path = args.out / f"{scene.label}-{sensor.kind}"
            bag = EpisodeBag(path)
            record = fly(experiment, setup, (bag,))
            bag.close()
            meta = session_meta(path)
            answers = list(replay(path, setup.planner, setup.sensor, settings_from_meta(meta), meta["seed"]))
            same = sum(np.array_equal(a.view.pose, s.pose) for a, s in zip(answers, record.steps[1:], strict=False))
            flown = [sum(s.timings[k] for k in STAGES) for s in record.steps[1:]]
            replayed = [sum(a.view.decision.timings.get(k, 0.0) for k in STAGES) for a in answers
                        if a.view.decision is not None]
            print(f"| {scene.label} | {sensor.kind} | {len(answers)} | {same}/{len(record.steps) - 1} | "
                  f"{np.median(flown):.3f} | {np.median(replayed):.3f} |", flush=True)


if __name__ == "__main__":
    main()
