"""The ``prednbv`` command line. Each subcommand lives in ``prednbv.commands.<name>`` (``-`` read as ``_``).

A subcommand module exposes ``HELP`` (one line), ``add_arguments(parser)`` and ``run(args) -> int``.
Errors a user can cause (:class:`~prednbv.errors.PredNBVError`) print as one line and exit with status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from prednbv.errors import PredNBVError
from prednbv.io import display

COMMANDS = ("scan", "complete", "make-data", "train", "evaluate", "run", "benchmark", "demo")


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser (and, through ``add_subparsers``, every subcommand's) that reports a bad option on one
    stderr line and exits 2, like every other prednbv error."""

    def error(self, message: str):
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        sys.exit(2)


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(prog="prednbv", description="Prediction-guided next-best-view planning.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        module = importlib.import_module(f"prednbv.commands.{name.replace('-', '_')}")
        command = sub.add_parser(name, help=module.HELP, description=module.HELP)
        module.add_arguments(command)
        command.set_defaults(run=module.run)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.run(args) or 0)
    except PredNBVError as exc:
        message = " ".join(str(exc).splitlines())  # one line, whatever a library put in the message
        print(display(f"prednbv {args.command}: error: {message}"), file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"prednbv {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
