"""``prednbv complete``: complete a partial point cloud with a registered completer (default: the shipped PoinTr-C)."""

from __future__ import annotations

from pathlib import Path

HELP = ("complete a partial point cloud (.ply/.pcd/.npy/.xyz) with a completer by name (default: the shipped "
        "PoinTr-C; symmetry needs no training); write it")

OUTPUT_SUFFIXES = (".ply", ".pcd", ".npy")


def add_arguments(parser) -> None:
    from prednbv.completion.registry import COMPLETERS

    parser.add_argument("--completer", default="pointr_c", choices=sorted(COMPLETERS),
                        help="pointr_c: PoinTr (--checkpoint, default the shipped PoinTr-C); symmetry: the observed "
                             "cloud's vertical mirror planes or axis (no training); identity: the input itself")
    parser.add_argument("--checkpoint", type=Path,
                        help="PoinTr checkpoint: official format (base_model/model) or one prednbv wrote "
                             "(default: the shipped PoinTr-C, pointr_c_small.pth)")
    parser.add_argument("--config", metavar="FILE|NAME",
                        help="model config: an official YAML file or a variant (pointr_pcn, pointr_shapenet55, "
                             "pointr_small); default: the config stored in the checkpoint")
    parser.add_argument("input", type=Path, help="observed points, world frame (.ply, .pcd, .npy, .xyz, .txt)")
    parser.add_argument("-o", "--output", required=True, type=Path, help="predicted points (.ply, .pcd or .npy)")
    parser.add_argument("--html", type=Path, help="also write a self-contained HTML view of input and prediction")
    parser.add_argument("--num-input", type=int, default=2048, help="points fed to the model (default 2048)")
    parser.add_argument("--device", default="cpu", help="torch device, e.g. cpu or cuda (default cpu)")


def run(args) -> int:
    from prednbv.io import check_output_file, display, read_points, write_points

    check_output_file(args.output, OUTPUT_SUFFIXES, what="-o")
    if args.html:
        check_output_file(args.html, (".html",), what="--html")
    completer, name = _pointr(args) if args.completer == "pointr_c" else _named(args)
    points = read_points(args.input)
    prediction = completer.complete(points)
    write_points(args.output, prediction)
    if args.html:
        _write_view(args.html, points, prediction, title=f"{args.input.name} completed by {name}")
    print(display(f"completed {len(points)} points -> {len(prediction)} points: {args.output}"
                  + (f", {args.html}" if args.html else "")))
    return 0


def _pointr(args):
    """(PoinTrCompleter, checkpoint file name) from --checkpoint (default the shipped PoinTr-C), --config, ..."""
    from prednbv.completion.checkpoint import check_device, load_pointr
    from prednbv.completion.completer import PoinTrCompleter
    from prednbv.completion.shipped import DEFAULT_CHECKPOINT
    from prednbv.errors import InputFileError
    from prednbv.limits import MAX_NUM_INPUT, check_count

    check_device(args.device)
    check_count("--num-input", args.num_input, MAX_NUM_INPUT, low=512, why="PoinTr's first FPS stage takes 512")
    checkpoint = args.checkpoint or DEFAULT_CHECKPOINT
    if not checkpoint.is_file():
        raise InputFileError(f"{checkpoint}: no such checkpoint file; pass a PoinTr .pth file with --checkpoint"
                             + ("" if args.checkpoint else " (the shipped PoinTr-C is missing from this install)"))
    model = load_pointr(checkpoint, args.config, map_location=args.device)
    return PoinTrCompleter(model, num_input=args.num_input, device=args.device), checkpoint.name


def _named(args):
    """(completer, description) of a registered completer that is not PoinTr."""
    from prednbv.completion.registry import make_completer

    return make_completer(args.completer, args.checkpoint, args.device)


def _write_view(path: Path, observed, predicted, title: str) -> Path:
    """Input in grey-blue, prediction in orange, one self-contained plotly HTML file."""
    from prednbv.analysis.viz import points_layer, write_html

    layers = [points_layer("prediction", predicted, color="#ff7f0e", size=1.5),
              points_layer("input", observed, color="#1f77b4", size=2.5)]
    return write_html(path, layers, title=title)
