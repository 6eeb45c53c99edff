"""Table I evaluation: conditions, frames, aggregation, reports, CLI."""

import csv

import numpy as np
import pytest
import torch

from prednbv.cli import main
from prednbv.training.config import preset
from prednbv.training.evaluate import aggregate, evaluate, load_model, prepare, run_model
from prednbv.training.train import train


@pytest.fixture(scope="module")
def checkpoints(tiny_pcn, tmp_path_factory):
    out = tmp_path_factory.mktemp("eval_runs")
    base = train(preset("tiny", data_root=str(tiny_pcn), out_dir=str(out / "base"), steps=1))
    tuned = train(preset("tiny", data_root=str(tiny_pcn), out_dir=str(out / "c"), steps=1, curriculum=True,
                         input_frame="partial", sampling="upsample",
                         init_checkpoint=str(base.out_dir / "ckpt-last.pth")))
    return base.out_dir / "ckpt-last.pth", tuned.out_dir / "ckpt-last.pth"


def test_labels_and_frames_come_from_the_training_config(checkpoints):
    a, b = (load_model(p) for p in checkpoints)
    assert (a.label, a.frame, a.sampling) == ("PoinTr", "canonical", "zero_pad")
    assert (b.label, b.frame, b.sampling) == ("PoinTr-C", "partial", "upsample")


def test_partial_frame_ignores_translation_canonical_does_not(checkpoints):
    a, b = (load_model(p) for p in checkpoints)
    rng = np.random.default_rng(0)
    gt = torch.from_numpy(rng.uniform(-0.5, 0.5, (4096, 3)).astype(np.float32))
    partial = gt[:512].clone()
    for model, invariant in ((a, False), (b, True)):
        still = run_model(model, [prepare(model, partial, gt, False, 0, 0, (0.0, 0.0))])[0][0]
        moved = run_model(model, [prepare(model, partial, gt, True, 0, 0, (0.0, 0.5))])[0][0]
        same = all(abs(still[k] - moved[k]) < 1e-3 * max(1.0, abs(still[k])) for k in still)
        assert same == invariant


def test_evaluate_rows_and_aggregation(checkpoints, tiny_pcn):
    models = [load_model(p) for p in checkpoints]
    rows, examples, names = evaluate(models, tiny_pcn, "test", ("camera", "lidar"), keep_predictions=1,
                                     progress=False)
    assert len(rows) == 2 * 2 * 2 * 2  # models x sensors x perturbation x test objects (one per class)
    summary = aggregate(rows)
    table = summary[("PoinTr-C", "lidar", True)]
    classes = [k for k in table if k != "mean"]
    assert len(classes) == 2 and table["mean"]["n"] == 2
    assert table["mean"]["CDL1"] == pytest.approx(np.mean([table[c]["CDL1"] for c in classes]))
    assert set(names.values()) == {"airplane", "rocket"}
    assert {k[0] for k in examples} == {"camera", "lidar"}


def test_cli_writes_markdown_csv_and_figure(checkpoints, tiny_pcn, tmp_path, capsys):
    out = tmp_path / "eval"
    args = ["evaluate", "--checkpoint", str(checkpoints[0]), "--checkpoint", str(checkpoints[1]), "--data",
            str(tiny_pcn), "--max-per-class", "1", "-o", str(out)]
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "| ✓ | PoinTr-C |" in text and "F-score ratio PoinTr-C / PoinTr" in text
    with open(out / "table_i.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert {r["class"] for r in rows} == {"airplane", "rocket", "mean"}
    assert (out / "predictions.png").stat().st_size > 10_000
    assert main(["evaluate", "--checkpoint", str(checkpoints[0]), "--checkpoint", str(checkpoints[0]), "--data",
                 str(tiny_pcn), "-o", str(out)]) == 2  # two models with one label


def test_a_named_completer_is_scored_on_the_points_it_returns():
    from prednbv.training.evaluate import named_completer

    identity = named_completer("identity")  # returns its input: scored as the partial itself
    rng = np.random.default_rng(0)
    gt = torch.from_numpy(rng.uniform(-0.5, 0.5, (2048, 3)).astype(np.float32))
    (whole, pred), = run_model(identity, [prepare(identity, gt, gt, False, 0, 0, (0.0, 0.0))])
    assert whole["F-Score"] == pytest.approx(1.0) and whole["CDL1"] == pytest.approx(0.0, abs=1e-6)
    assert len(pred) == 2048
    half = gt[gt[:, 0] < 0]  # the x < 0 half: every predicted point on the truth, half the truth missed
    (part, _), = run_model(identity, [prepare(identity, half, gt, False, 0, 0, (0.0, 0.0))])
    assert 0.3 < part["F-Score"] < 0.8 and part["CDL1"] > 1.0


def test_cli_tabulates_named_completers_before_the_checkpoints(checkpoints, tiny_pcn, tmp_path, capsys):
    out = tmp_path / "eval"
    assert main(["evaluate", "--completer", "identity", "--completer", "symmetry", "--checkpoint",
                 str(checkpoints[1]), "--data", str(tiny_pcn), "--max-per-class", "1", "--sensors", "camera",
                 "-o", str(out)]) == 0
    text = capsys.readouterr().out
    lines = [line for line in text.splitlines() if line.startswith("| ✓ |")]
    assert [line.split(" | ")[1] for line in lines[:3]] == ["identity", "symmetry", "PoinTr-C"]
    assert main(["evaluate", "--data", str(tiny_pcn), "-o", str(tmp_path / "none")]) == 2
    assert "give at least one --checkpoint or --completer" in capsys.readouterr().err
