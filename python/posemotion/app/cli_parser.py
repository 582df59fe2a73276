"""The argument parser of the ``posemotion`` command line (the commands are in ``cli``)."""

from __future__ import annotations

import argparse
from typing import Callable, Mapping

import numpy as np

from .. import _core
from .dataset_estimator import DEFAULT_ELEVATION, DEFAULT_INPLANE, DEFAULT_RADII

__all__ = ["build_parser"]


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (``posemotion train: error: ...``), exit code 2."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def _checked(convert, ok, unreadable: str, out_of_range: str, result=None):
    """An argparse type: ``convert(text)``, then ``ok(value)`` on a finite value; the errors say
    what was expected ("expected <unreadable>" or "expected <out_of_range>")."""

    def parse(text: str):
        try:
            v = convert(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {unreadable}, got {text!r}") from None
        if not (np.isfinite(v) and ok(v)):
            raise argparse.ArgumentTypeError(f"expected {out_of_range}, got {text!r}")
        return v if result is None else result(v)

    return parse


def _positive(kind):
    return _checked(kind, lambda v: v > 0, "a number", "a positive number")


def _count(minimum: int = 1):
    """An integer >= minimum; an integral number written as a float ("1e6") is accepted."""
    return _checked(float, lambda v: v == int(v) and v >= minimum, "an integer", f"an integer >= {minimum}", int)


_finite = _checked(float, lambda v: True, "a number", "a finite number")
_fraction = _checked(float, lambda v: 0.0 <= v <= 1.0, "a number in [0, 1]", "a number in [0, 1]")
_percent = _checked(float, lambda v: 0 < v <= 100, "a percentage", "a percentage in (0, 100]")


def _engine_options(parser: argparse.ArgumentParser, what: str) -> None:
    """``--workers`` and ``--scheduler``: where the tasks run (default: in this process)."""
    engine = parser.add_mutually_exclusive_group()
    engine.add_argument(
        "--workers",
        type=_positive(int),
        default=None,
        metavar="N",
        help=f"run on a local Dask cluster of N worker processes ({what}; needs posemotion[distributed])",
    )
    engine.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run on an existing Dask cluster, e.g. tcp://host:8786 (its workers need posemotion and the files)",
    )


def build_parser(commands: Mapping[str, Callable[[argparse.Namespace], int]]) -> argparse.ArgumentParser:
    """The ``posemotion`` parser; ``commands`` maps each subcommand to the function that runs it."""
    parser = _Parser(
        prog="posemotion",
        description="Pose estimation (LINEMOD + ICP) and jerk-limited motion set-points for robot arms.",
    )
    parser.add_argument("--version", action="version", version=f"posemotion {_core.__version__}")
    parser.add_argument(
        "-v", "--verbose", action="count", default=0, help="also show debug records (stage timings, cache decisions)"
    )
    parser.add_argument("-q", "--quiet", action="store_true", help="show only warnings and errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    tr = sub.add_parser(
        "train",
        help="render LINEMOD templates of meshes over a view hemisphere",
        description="Render templates of each MESH from views on a hemisphere and save one detector. "
        "With --workers or --scheduler each mesh is a Dask task; the detector is the same.",
    )
    tr.add_argument("mesh", metavar="MESH", nargs="+", help="PLY or OBJ model(s)")
    tr.add_argument(
        "--class-id", required=True, nargs="+", metavar="ID", help="name of each mesh's object class, in order"
    )
    tr.add_argument("--output", required=True, metavar="DETECTOR.pmd", help="detector file to write")
    tr.add_argument("--views", type=_count(1), default=300, metavar="N", help="view directions (default: %(default)s)")
    tr.add_argument(
        "--radius",
        type=_positive(float),
        default=0.6,
        metavar="M",
        help="camera distance, metres (default: %(default)s)",
    )
    tr.add_argument(
        "--elevation",
        type=float,
        nargs=2,
        default=(0.0, 90.0),
        metavar=("MIN", "MAX"),
        help="elevation band, degrees (default: 0 90)",
    )
    tr.add_argument(
        "--scale",
        type=_positive(float),
        default=0.001,
        help="model units to metres (default: %(default)s, a model in millimetres)",
    )
    tr.add_argument(
        "--modalities",
        nargs="+",
        default=["color_gradient", "depth_normal"],
        choices=["color_gradient", "depth_normal", "color_names"],
        help="LINEMOD modalities",
    )
    tr.add_argument("--camera", metavar="CAMERA.json", help="intrinsics (fx fy cx cy [width height])")
    for k in ("fx", "fy", "cx", "cy"):
        tr.add_argument(f"--{k}", type=float, help=f"intrinsics {k} (pixels), instead of --camera")
    tr.add_argument(
        "--size", type=_count(1), nargs=2, metavar=("W", "H"), help="image size (default: camera's or 640 480)"
    )
    _engine_options(tr, "one task per mesh")
    tr.set_defaults(func=commands["train"])

    de = sub.add_parser(
        "detect",
        help="find trained objects in a colour (and depth) image",
        description="Match a saved LINEMOD detector against COLOR (and DEPTH).",
    )
    de.add_argument("detector", metavar="DETECTOR", help="detector file written by `posemotion train`")
    de.add_argument("color", metavar="COLOR.png", help="colour image")
    de.add_argument("--depth", metavar="DEPTH.png", help="16-bit depth image, millimetres")
    de.add_argument("--camera", metavar="CAMERA.json", help="intrinsics (needed with --depth)")
    de.add_argument(
        "--threshold", type=_percent, default=80.0, help="similarity threshold, percent (default: %(default)s)"
    )
    de.add_argument("--max", type=_count(1), default=10, help="report at most this many matches (default: %(default)s)")
    de.add_argument(
        "--model",
        action="append",
        metavar="ID=MESH",
        help="estimate poses of class ID with this mesh (repeatable; needs --camera)",
    )
    de.add_argument(
        "--scale", type=_positive(float), default=0.001, help="mesh units to metres (default: %(default)s, millimetres)"
    )
    de.add_argument("--json", metavar="OUT.json", help="write the matches (and poses) as JSON")
    de.set_defaults(func=commands["detect"])

    pl = sub.add_parser(
        "plan",
        help="jerk-limited set-points through a list of poses",
        description="Plan screw motions through the poses of POSES.json and sample the set-points. "
        "POSES.json: a list of 4x4 matrices or an object {name: 4x4} (metres, in order). "
        "LIMITS.json: one object with linear_/angular_ velocity, acceleration, jerk "
        "(a number bounds the norm, 3 numbers each axis), or a list of one per motion.",
    )
    pl.add_argument("poses", metavar="POSES.json")
    pl.add_argument("--limits", metavar="LIMITS.json", help="motion limits (default: posemotion's gentle defaults)")
    pl.add_argument("--rest", type=float, default=2.0, help="seconds held between motions (default: %(default)s)")
    pl.add_argument(
        "--rate", type=_positive(float), default=1000.0, help="set-points per second (default: %(default)s)"
    )
    pl.add_argument(
        "--reach",
        type=_positive(float),
        metavar="M",
        help="reject paths leaving a ball of this radius about the base (e.g. 0.65)",
    )
    pl.add_argument(
        "--arm",
        choices=["panda", "kinova", "ur5"],
        help="track the set-points with this arm (base at the poses' origin; needs posemotion[arm]); "
        "a motion it cannot follow ends the command with exit code 2, naming the motion and the reason",
    )
    pl.add_argument("--joints", metavar="JOINTS.csv", help="with --arm: write t, q, qd, qdd of every joint (1 kHz)")
    pl.add_argument("--csv", metavar="SETPOINTS.csv", help="write t, H00..H33, wx wy wz vx vy vz")
    pl.add_argument("--json", metavar="OUT.json", help="write the motions' kinds, times and peaks")
    pl.set_defaults(func=commands["plan"])

    ev = sub.add_parser(
        "evaluate",
        help="score the pose estimator on a data set (recall, errors, timing)",
        description="Score the pose estimator (or a BOP results CSV) on DATASET: ADD(-S) and 2D-projection "
        "recall, median errors, BOP's AR_VSD (needs depth), AR_MSSD, AR_MSPD and their mean AR, per object "
        "and over all instances.",
    )
    ev.add_argument("dataset", help="a BOP scene or split folder, or 'bearing' for the bundled frame")
    ev.add_argument("--objects", type=_count(1), nargs="+", metavar="ID", help="object ids to evaluate (default: all)")
    ev.add_argument("--scene", type=_count(0), default=None, help="scene id inside a BOP split folder")
    ev.add_argument("--csv", default=None, metavar="PATH", help="write the per-object table as CSV")
    ev.add_argument(
        "--bop-csv",
        default=None,
        metavar="PATH",
        help="write the estimates as a BOP results CSV (scene_id,im_id,obj_id,score,R,t,time)",
    )
    ev.add_argument(
        "--results",
        default=None,
        metavar="RESULTS.csv",
        help="score this BOP results CSV (another method's estimates) instead of running the estimator",
    )
    ev.add_argument(
        "--known-instances",
        action="store_true",
        help="tell the estimator which objects each frame shows and how often (BOP's task since 2019)",
    )
    ev.add_argument(
        "--frames",
        default=None,
        metavar="FRAMES.jsonl",
        help="frame log: each frame's score is written when it completes; a re-run with the same file "
        "evaluates only the frames missing from it",
    )
    _engine_options(ev, "one task per frame, the estimator shipped to each worker once")
    ev.add_argument("--quiet", dest="quiet_command", action="store_true", help="no progress bar")
    ev.add_argument(
        "--templates",
        type=_count(1),
        default=4200,
        metavar="N",
        help="template sets per object, split over the distances and in-plane angles (default: %(default)s)",
    )
    ev.add_argument(
        "--radius",
        type=_positive(float),
        nargs="+",
        default=list(DEFAULT_RADII),
        metavar="M",
        help=f"training distance(s) in metres (default: {' '.join(f'{r:g}' for r in DEFAULT_RADII)})",
    )
    ev.add_argument(
        "--inplane",
        type=_finite,
        nargs="+",
        default=list(DEFAULT_INPLANE),
        metavar="DEG",
        help=f"in-plane angles of the templates, degrees (default: {' '.join(f'{a:g}' for a in DEFAULT_INPLANE)})",
    )
    ev.add_argument(
        "--elevation",
        type=_finite,
        nargs=2,
        default=list(DEFAULT_ELEVATION),
        metavar=("MIN", "MAX"),
        help="elevation band of the template views, degrees (default: %(default)s; -90 90 for every side)",
    )
    ev.add_argument(
        "--cache",
        default=None,
        metavar="DIR",
        help="folder for trained detectors (default: $POSEMOTION_CACHE or ~/.cache/posemotion)",
    )
    ev.add_argument(
        "--threshold",
        type=_percent,
        default=80.0,
        metavar="PCT",
        help="LINEMOD similarity threshold in percent (default: %(default)s)",
    )
    ev.add_argument(
        "--edge-refine",
        type=_count(0),
        default=0,
        metavar="K",
        help="dense edge search on the best K hypotheses per frame (0: off; default: %(default)s)",
    )
    ev.add_argument(
        "--estimator", default="linemod", help=argparse.SUPPRESS
    )  # 'oracle': debug, scores the ground truth
    ev.set_defaults(func=commands["evaluate"])

    sy = sub.add_parser(
        "synthesize",
        help="write BOP scenes of your models over real RGB-D backgrounds (for `evaluate`)",
        description="Render the models of MODELS_DIR (obj_<id>.ply, BOP layout; symmetries from its "
        "models_info.json) at rest on the support plane of real RGB-D frames, with occlusion and Kinect-like "
        "noise, and write a BOP data set with ground truth. Evaluate on settings other than the ones you "
        "trained with: other distances, lighting and backgrounds.",
    )
    sy.add_argument("models", metavar="MODELS_DIR", help="folder of obj_<id>.ply models")
    sy.add_argument(
        "--scenes", type=_count(1), required=True, metavar="N", help="number of scenes (one background each)"
    )
    sy.add_argument("--output", required=True, metavar="DIR", help="data-set folder to write")
    sy.add_argument("--images", type=_count(1), default=5, metavar="N", help="images per scene (default: %(default)s)")
    sy.add_argument(
        "--per-image",
        type=_count(1),
        nargs=2,
        default=[1, 4],
        metavar=("MIN", "MAX"),
        help="objects per image (default: 1 4)",
    )
    sy.add_argument(
        "--distance",
        type=_positive(float),
        nargs=2,
        default=[0.8, 1.8],
        metavar=("MIN", "MAX"),
        help="camera distance to the objects, metres (default: 0.8 1.8)",
    )
    sy.add_argument(
        "--min-visib-fract", type=_fraction, default=0.1, help="leave out less visible instances (default: %(default)s)"
    )
    sy.add_argument("--objects", type=_count(1), nargs="+", metavar="ID", help="object ids to use (default: all)")
    sy.add_argument(
        "--backgrounds",
        nargs="+",
        metavar="DIR",
        help="background folders (color/, depth/, camera.json; default: the bundled frames)",
    )
    sy.add_argument("--seed", type=_count(0), default=0, help="random seed (default: %(default)s)")
    sy.add_argument(
        "--scale",
        type=_positive(float),
        default=0.001,
        help="model units to metres (default: %(default)s, millimetres)",
    )
    sy.add_argument("--overwrite", action="store_true", help="write into a non-empty DIR")
    sy.add_argument("--quiet", dest="quiet_command", action="store_true", help="no progress bar")
    sy.set_defaults(func=commands["synthesize"])

    rg = sub.add_parser(
        "register",
        help="learn templates from RGB-D frames of an object standing on a calibration board",
        description="Register LINEMOD template sets from the frames in FRAMES_DIR (rgb/ and depth/, as a BOP "
        "scene) of an object standing on the board: the board gives each frame's pose, the depth above the "
        "board (or the rendered --model) the mask, online learning (--t-low, --t-high) which frames add a set.",
    )
    rg.add_argument("frames", metavar="FRAMES_DIR", help="folder with rgb/ (or color/) and depth/ images")
    rg.add_argument("--board", required=True, metavar="BOARD.json", help="board description (type, dictionary, ...)")
    rg.add_argument("--camera", required=True, metavar="CAMERA.json", help="intrinsics (fx fy cx cy)")
    rg.add_argument("--output", required=True, metavar="DET.pmd", help="detector file to write")
    rg.add_argument("--t-low", type=_percent, default=80.0, help="lowest similarity that adds a set (default: 80)")
    rg.add_argument("--t-high", type=_percent, default=90.0, help="similarity from which a view is known (default: 90)")
    rg.add_argument("--model", metavar="MESH", help="a mesh of the object: its silhouette is the mask")
    rg.add_argument(
        "--scale", type=_positive(float), default=0.001, help="--model units to metres (default: %(default)s)"
    )
    rg.add_argument(
        "--placement",
        metavar="T_BOARD_OBJ.json",
        help="4x4 pose of the object frame on the board, metres (default: the platform centre, z up; with "
        "--model the mesh aligned to the first frame)",
    )
    rg.add_argument("--class-id", default="object", metavar="ID", help="name of the class (default: %(default)s)")
    rg.add_argument("--json", metavar="OUT.json", help="write what happened to every frame")
    rg.add_argument("--quiet", dest="quiet_command", action="store_true", help="no progress bar")
    rg.set_defaults(func=commands["register"])

    demo = sub.add_parser(
        "demo",
        help="run the main job on the bundled bearing frame",
        description="Estimate the bearing housing's pose in the bundled RGB-D frame, plan a "
        "grasp, write setpoints.csv, pose.json and figures.",
    )
    demo.add_argument("--output", default="posemotion-demo", metavar="DIR", help="output folder (default: %(default)s)")
    demo.add_argument("--cache-dir", metavar="DIR", help="where trained templates are kept (default: the pipeline's)")
    demo.add_argument(
        "--rate", type=_positive(float), default=1000.0, help="set-points per second (default: %(default)s)"
    )
    demo.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    demo.add_argument("--quiet", dest="quiet_command", action="store_true", help="no progress output")
    demo.set_defaults(func=commands["demo"])
    return parser
