"""The ``posemotion`` command line: one subcommand per job.

Errors in the user's input end with a one-line message on stderr and exit code 2.
"""
from __future__ import annotations

import argparse
import sys
from typing import Callable, Sequence

from . import __version__


class CliError(Exception):
    """A problem with the user's input, reported as one line."""


def _cmd_demo(args: argparse.Namespace) -> int:
    from .demo import run_demo

    return run_demo(output_dir=args.output)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="posemotion",
        description="Pose estimation (LINEMOD + ICP) and jerk-limited motion set-points for robot arms.",
    )
    parser.add_argument("--version", action="version", version=f"posemotion {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    demo = sub.add_parser("demo", help="run the main job on the bundled sample data")
    demo.add_argument("--output", default="posemotion-demo", help="output folder (default: %(default)s)")
    demo.set_defaults(func=_cmd_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    func: Callable[[argparse.Namespace], int] | None = getattr(args, "func", None)
    if func is None:
        parser.print_help()
        return 0
    try:
        return func(args)
    except (CliError, ValueError, FileNotFoundError) as exc:
        print(f"posemotion {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
