"""The ``prednbv`` command line. Each subcommand lives in ``prednbv.commands.<name>`` (``-`` read as ``_``).

A subcommand module exposes ``HELP`` (one line), ``add_arguments(parser)`` and ``run(args) -> int``.
Errors a user can cause (:class:`~prednbv.errors.PredNBVError`) print as one line and exit with status 2.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import signal
import sys
import threading

from prednbv.errors import PredNBVError
from prednbv.io import display

COMMANDS = ("scan", "complete", "make-data", "train", "evaluate", "run", "benchmark", "demo", "next-view", "replay")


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


OS_ADVICE = {errno.ENOSPC: "the disk is full; free some space or write elsewhere",
             errno.EDQUOT: "the disk quota is used up; free some space or write elsewhere",
             errno.EFBIG: "the file is too large for this file system; write elsewhere",
             errno.ENAMETOOLONG: "a name in the path is too long; pass a shorter path",
             errno.EISDIR: "a folder is where a file belongs; pass a file path or move the folder",
             errno.ENOTDIR: "a file is where a folder belongs; pass a path under a folder",
             errno.EROFS: "the file system is read-only; write elsewhere",
             errno.EACCES: "permission denied; write somewhere you may",
             errno.EPERM: "operation not permitted; write somewhere you may"}
"""Operating-system errors a user causes (where they write), printed as one line with what to do."""


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread so that every ``finally`` (worker pools, staging folders) runs."""


def _on_sigterm(signum, frame):
    raise Terminated()


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    previous = signal.signal(signal.SIGTERM, _on_sigterm) if threading.current_thread() is threading.main_thread() \
        else None
    try:
        return int(args.run(args) or 0)
    except PredNBVError as exc:
        message = " ".join(str(exc).splitlines())  # one line, whatever a library put in the message
        print(display(f"prednbv {args.command}: error: {message}"), file=sys.stderr)
        return 2
    except OSError as exc:
        if exc.errno not in OS_ADVICE:
            raise
        where = f"{exc.filename}: " if exc.filename else ""
        print(display(f"prednbv {args.command}: error: {where}{exc.strerror} ({OS_ADVICE[exc.errno]})"),
              file=sys.stderr)
        return 2
    except Terminated:
        print(f"prednbv {args.command}: terminated", file=sys.stderr)
        return 143
    except KeyboardInterrupt:
        print(f"prednbv {args.command}: interrupted", file=sys.stderr)
        return 130
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    sys.exit(main())
