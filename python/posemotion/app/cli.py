"""The ``posemotion`` command line: one subcommand per job.

``train`` (LINEMOD templates from a mesh), ``detect`` (templates in an image), ``plan``
(set-points through poses), ``evaluate`` (score the estimator on a data set), ``demo``
(everything on the bundled frame). Options are named alike everywhere: ``--output`` (a
file or folder written), ``--json`` / ``--csv`` (machine-readable results), ``--camera``
(a camera JSON: ``fx fy cx cy`` as in BOP's ``camera.json``, optionally ``width height``),
``--threshold`` (percent similarity). Errors in the user's input end with a one-line
message on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Callable, Optional, Sequence

import numpy as np

from .. import _core
from ..evaluation import OracleEstimator, evaluate
from ..evaluation.datasets import open_dataset
from ..io import Mesh, load_json, read_color, read_depth
from ..linemod import Detector
from ..motion import setpoints
from ..motion.tasks import TaskSequence, Workspace
from ..pose import PoseEstimator
from ..render import sample_views
from ..training import train_object
from . import demo
from .dataset_estimator import dataset_estimator


class CliError(Exception):
    """A problem with the user's input, reported as one line."""


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (``posemotion train: error: ...``), exit code 2."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


# ----------------------------------------------------------------------------- helpers


def _read_camera(path: str) -> tuple[np.ndarray, Optional[tuple[int, int]]]:
    """K and the image size (or None) from a camera JSON."""
    cam = load_json(path)
    if not isinstance(cam, dict):
        raise CliError(f"{path}: expected an object with fx, fy, cx, cy")
    try:
        fx, fy, cx, cy = (float(cam[k]) for k in ("fx", "fy", "cx", "cy"))
    except KeyError as exc:
        raise CliError(f"{path}: missing {exc.args[0]}") from None
    except (TypeError, ValueError):
        raise CliError(f"{path}: fx, fy, cx, cy must be numbers") from None
    if not all(np.isfinite([fx, fy, cx, cy])) or fx <= 0 or fy <= 0:
        raise CliError(f"{path}: fx and fy must be positive and all values finite")
    size = None
    if "width" in cam and "height" in cam:
        size = (int(cam["width"]), int(cam["height"]))
    return np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]]), size


def _write_json(path: str, data) -> None:
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(json.dumps(data, indent=2))
    print(f"wrote {path}")


def _positive(kind):
    def parse(text: str):
        try:
            v = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        if not (np.isfinite(v) and v > 0):
            raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
        return v

    return parse


# ----------------------------------------------------------------------------- subcommands


def _cmd_demo(args: argparse.Namespace) -> int:
    demo.run_demo(
        output_dir=args.output, cache_dir=args.cache_dir, rate=args.rate, figures=not args.no_figures, quiet=args.quiet
    )
    return 0


def _cmd_train(args: argparse.Namespace) -> int:
    if args.camera:
        K, size = _read_camera(args.camera)
    else:
        if None in (args.fx, args.fy, args.cx, args.cy):
            raise CliError("intrinsics: give --camera camera.json or all of --fx --fy --cx --cy")
        K, size = np.array([[args.fx, 0.0, args.cx], [0.0, args.fy, args.cy], [0.0, 0.0, 1.0]]), None
    if args.size:
        size = tuple(args.size)
    size = size or (640, 480)
    mesh = Mesh.load(args.mesh, scale=args.scale)
    views = sample_views(args.views, radius=args.radius, elevation=tuple(args.elevation))
    det = Detector(modalities=tuple(args.modalities))
    print(f"training {args.class_id!r}: {len(views)} views of {args.mesh} at {args.radius:g} m", flush=True)
    train_object(det, mesh, args.class_id, K, size, views)
    Path(args.output).parent.mkdir(parents=True, exist_ok=True)
    det.save(args.output)
    print(f"{det.num_templates(args.class_id)} templates; wrote {args.output}")
    return 0


def _cmd_detect(args: argparse.Namespace) -> int:
    det = Detector.load(args.detector)
    color = read_color(args.color)
    depth = read_depth(args.depth) if args.depth else None
    K, _ = _read_camera(args.camera) if args.camera else (None, None)
    if depth is not None and K is None:
        raise CliError("--depth needs --camera (the depth modality uses the intrinsics)")
    matches = det.match(color, depth=depth, K=K, threshold=args.threshold)[: args.max]
    rows = []
    for m in matches:
        info = det.template_info(m.template_id)
        T = info.get("T_cam_obj")
        rows.append(
            {
                "class_id": m.class_id,
                "template_id": m.template_id,
                "similarity": m.similarity,
                "x": m.x,
                "y": m.y,
                "width": m.width,
                "height": m.height,
                "template_T_cam_obj": None if T is None else np.asarray(T).tolist(),
            }
        )
    print(f"{len(rows)} matches at >= {args.threshold:g} %")
    for r in rows:
        print(
            f"  {r['class_id']:>12s} template {r['template_id']:5d}  {r['similarity']:6.2f} %  "
            f"box ({r['x']}, {r['y']}, {r['width']}, {r['height']})"
        )
    result = {"image": args.color, "threshold": args.threshold, "matches": rows}
    if args.model:
        result["poses"] = _estimate_poses(det, args, color, depth, K)
    if args.json:
        _write_json(args.json, result)
    return 0


def _estimate_poses(det, args, color, depth, K) -> list:
    """Poses from the matches with the pose estimator (LINEMOD pose, checks, ICP)."""
    if K is None:
        raise CliError("--model needs --camera (poses are in the camera frame)")
    meshes = {}
    for spec in args.model:
        cid, sep, path = spec.partition("=")
        if not sep or not cid or not path:
            raise CliError(f"--model: expected CLASS_ID=MESH, got {spec!r}")
        meshes[cid] = Mesh.load(path, scale=args.scale)
    estimator = PoseEstimator(det, meshes, threshold=args.threshold)
    poses = []
    for h in estimator.estimate(color, depth, K):
        poses.append(
            {
                "class_id": h.class_id,
                "template_id": int(h.template_id),
                "score": float(h.score),
                "refined": bool(getattr(h, "refined", False)),
                "T_cam_obj": np.asarray(h.T_cam_obj).tolist(),
            }
        )
        t = np.asarray(h.T_cam_obj)[:3, 3]
        print(f"  pose {h.class_id:>12s} score {h.score:.3f}  t = [{t[0]:.4f}, {t[1]:.4f}, {t[2]:.4f}] m")
    return poses


def _cmd_plan(args: argparse.Namespace) -> int:
    names, poses = setpoints.load_poses(args.poses)
    n = len(poses) - 1
    if args.limits:
        limits = setpoints.load_limits(args.limits, n)
    else:
        limits = [default_limits()] * n
    workspace = Workspace(radius=args.reach) if args.reach else None
    task = TaskSequence(poses[0], limits[0], workspace=workspace, rest=args.rest)
    for name, H, lim in zip(names[1:], poses[1:], limits):
        task.move_to(name, H, limits=lim)
    seq = task.build()
    pts = setpoints.sample(seq, args.rate)
    times = task.step_times(seq)
    summary = []
    print(f"{'motion':>14s} {'kind':>8s} {'start':>8s} {'end':>8s} {'duration':>9s} {'peak v':>8s} {'peak w':>8s}")
    for prev, step, motion in zip(names[:-1], task.steps, seq.motions):
        t0, t1 = times[step.name]
        sel = (pts.t >= t0) & (pts.t <= t1)
        v = float(np.linalg.norm(pts.twist[sel, 3:], axis=1).max(initial=0.0))
        w = float(np.linalg.norm(pts.twist[sel, :3], axis=1).max(initial=0.0))
        label = f"{prev}->{step.name}"
        print(f"{label:>14s} {motion.kind:>8s} {t0:8.3f} {t1:8.3f} {motion.duration:9.3f} {v:8.4f} {w:8.4f}")
        summary.append(
            {
                "from": prev,
                "to": step.name,
                "kind": motion.kind,
                "start": t0,
                "end": t1,
                "duration": motion.duration,
                "peak_linear_velocity": v,
                "peak_angular_velocity": w,
            }
        )
    print(f"total {seq.duration:.3f} s, {len(pts)} set-points at {args.rate:g} Hz")
    if args.csv:
        setpoints.write_csv(args.csv, pts)
        print(f"wrote {args.csv}")
    if args.json:
        _write_json(args.json, {"duration": seq.duration, "rate_hz": args.rate, "motions": summary})
    return 0


def default_limits():
    """Limits of ``posemotion plan`` without ``--limits`` (gentle, for a care robot)."""
    return demo.DEMO_LIMITS


def _cmd_evaluate(args: argparse.Namespace) -> int:
    dataset = open_dataset(args.dataset, args.scene)
    if args.estimator == "oracle":
        estimator = OracleEstimator(dataset)
    elif args.estimator == "linemod":
        estimator = dataset_estimator(
            dataset,
            templates=args.templates,
            radius=args.radius,
            objects=args.objects,
            cache_dir=args.cache,
            progress=False if args.quiet else None,
        )
    else:
        raise CliError(f"--estimator: expected 'linemod' or 'oracle', got {args.estimator!r}")
    result = evaluate(dataset, estimator, objects=args.objects, progress=False if args.quiet else None)
    print(result.table())
    if args.csv:
        result.to_csv(args.csv)
        print(f"wrote {args.csv}")
    return 0


# ----------------------------------------------------------------------------- parser


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="posemotion",
        description="Pose estimation (LINEMOD + ICP) and jerk-limited motion set-points for robot arms.",
    )
    parser.add_argument("--version", action="version", version=f"posemotion {_core.__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    tr = sub.add_parser(
        "train",
        help="render LINEMOD templates of a mesh over a view hemisphere",
        description="Render templates of MESH from views on a hemisphere and save the detector.",
    )
    tr.add_argument("mesh", metavar="MESH", help="PLY or OBJ model")
    tr.add_argument("--class-id", required=True, metavar="ID", help="name of the object class")
    tr.add_argument("--output", required=True, metavar="DETECTOR.pmd", help="detector file to write")
    tr.add_argument("--views", type=int, default=300, metavar="N", help="view directions (default: %(default)s)")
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
    tr.add_argument("--size", type=int, nargs=2, metavar=("W", "H"), help="image size (default: camera's or 640 480)")
    tr.set_defaults(func=_cmd_train)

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
        "--threshold", type=float, default=80.0, help="similarity threshold, percent (default: %(default)s)"
    )
    de.add_argument("--max", type=int, default=10, help="report at most this many matches (default: %(default)s)")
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
    de.set_defaults(func=_cmd_detect)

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
    pl.add_argument("--csv", metavar="SETPOINTS.csv", help="write t, H00..H33, wx wy wz vx vy vz")
    pl.add_argument("--json", metavar="OUT.json", help="write the motions' kinds, times and peaks")
    pl.set_defaults(func=_cmd_plan)

    ev = sub.add_parser("evaluate", help="score the pose estimator on a data set (recall, errors, timing)")
    ev.add_argument("dataset", help="a BOP scene or split folder, or 'bearing' for the bundled frame")
    ev.add_argument("--objects", type=int, nargs="+", metavar="ID", help="object ids to evaluate (default: all)")
    ev.add_argument("--scene", type=int, default=None, help="scene id inside a BOP split folder")
    ev.add_argument("--csv", default=None, metavar="PATH", help="write the per-object table as CSV")
    ev.add_argument("--quiet", action="store_true", help="no progress bar")
    ev.add_argument(
        "--templates",
        type=int,
        default=1000,
        metavar="N",
        help="template sets per object (views over the sphere; default: %(default)s)",
    )
    ev.add_argument(
        "--radius",
        type=float,
        nargs="+",
        default=[0.9],
        metavar="M",
        help="training distance(s) in metres; --templates are split over them (default: 0.9)",
    )
    ev.add_argument(
        "--cache",
        default=None,
        metavar="DIR",
        help="folder for trained detectors (default: $POSEMOTION_CACHE or ~/.cache/posemotion)",
    )
    ev.add_argument(
        "--estimator", default="linemod", help=argparse.SUPPRESS
    )  # 'oracle': debug, scores the ground truth
    ev.set_defaults(func=_cmd_evaluate)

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
    demo.add_argument("--quiet", action="store_true", help="no progress output")
    demo.set_defaults(func=_cmd_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version (0) and usage errors (2)
        return int(exc.code or 0)
    func: Callable[[argparse.Namespace], int] | None = getattr(args, "func", None)
    if func is None:
        parser.print_help()
        return 0
    try:
        return func(args)
    except (CliError, ValueError, OSError, ImportError) as exc:  # ImportError: an optional part (matplotlib) is missing
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"posemotion {args.command}: error: {msg}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
