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


def _cmd_evaluate(args: argparse.Namespace) -> int:
    from .datasets import open_dataset
    from .evaluation import OracleEstimator, evaluate

    dataset = open_dataset(args.dataset, args.scene)
    if args.estimator == "oracle":
        estimator = OracleEstimator(dataset)
    elif args.estimator == "linemod":
        from .pipelines import dataset_estimator

        estimator = dataset_estimator(dataset, templates=args.templates, radius=args.radius, objects=args.objects,
                                      cache_dir=args.cache, progress=False if args.quiet else None)
    else:
        raise CliError(f"--estimator: expected 'linemod' or 'oracle', got {args.estimator!r}")
    result = evaluate(dataset, estimator, objects=args.objects, progress=False if args.quiet else None)
    print(result.table())
    if args.csv:
        result.to_csv(args.csv)
        print(f"wrote {args.csv}")
    return 0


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

    ev = sub.add_parser("evaluate", help="score the pose estimator on a data set (recall, errors, timing)")
    ev.add_argument("dataset", help="a BOP scene or split folder, or 'bearing' for the bundled frame")
    ev.add_argument("--objects", type=int, nargs="+", metavar="ID", help="object ids to evaluate (default: all)")
    ev.add_argument("--scene", type=int, default=None, help="scene id inside a BOP split folder")
    ev.add_argument("--csv", default=None, metavar="PATH", help="write the per-object table as CSV")
    ev.add_argument("--quiet", action="store_true", help="no progress bar")
    ev.add_argument("--templates", type=int, default=1000, metavar="N",
                    help="template sets per object (views over the sphere; default: %(default)s)")
    ev.add_argument("--radius", type=float, nargs="+", default=[0.9], metavar="M",
                    help="training distance(s) in metres; --templates are split over them (default: 0.9)")
    ev.add_argument("--cache", default=None, metavar="DIR",
                    help="folder for trained detectors (default: $POSEMOTION_CACHE or ~/.cache/posemotion)")
    ev.add_argument("--estimator", default="linemod", help=argparse.SUPPRESS)  # 'oracle': debug, scores the ground truth
    ev.set_defaults(func=_cmd_evaluate)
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
