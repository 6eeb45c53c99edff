"""``prednbv make-data ROOT``: render a completion dataset (PCN layout) from procedural objects or mesh folders."""

from __future__ import annotations

import argparse

from prednbv.training.generation import add_generation_arguments, generate

HELP = "generate a completion dataset in the PCN layout from procedural objects or a ShapeNetCore folder"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("root", help="output folder")
    add_generation_arguments(parser)


def run(args: argparse.Namespace) -> int:
    return generate(args.root, args)
