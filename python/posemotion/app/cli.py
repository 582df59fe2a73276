"""The ``posemotion`` command line: one subcommand per job.

``train`` (LINEMOD templates from a mesh), ``detect`` (templates in an image), ``plan``
(set-points through poses), ``evaluate`` (score the estimator on a data set),
``synthesize`` (BOP scenes of one's own models for ``evaluate``), ``register`` (templates
from RGB-D frames of an object on a calibration board), ``demo`` (everything on
the bundled frame). Options are named alike everywhere: ``--output`` (a
file or folder written), ``--json`` / ``--csv`` (machine-readable results), ``--camera``
(a camera JSON: ``fx fy cx cy`` as in BOP's ``camera.json``, optionally ``width height``),
``--threshold`` (percent similarity). Errors in the user's input end with a one-line
message on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path
from typing import Callable, Optional, Sequence

import numpy as np

from .. import _core
from .._distributed import require_distributed
from .._util import as_count
from ..calibration import FrameFolder, load_board, register_frames
from ..evaluation import OracleEstimator, evaluate, evaluate_results, read_bop_results
from ..evaluation.datasets import open_dataset, read_backgrounds, synthesize_scenes
from ..io import Mesh, load_json, read_color, read_depth, write_atomically
from ..linemod import Detector
from ..motion import setpoints
from ..motion.tasks import TaskSequence, Workspace
from ..pose import PoseEstimator
from ..render import sample_views
from ..training import train_objects
from . import demo
from .cli_parser import build_parser as _build_parser
from .dataset_estimator import dataset_estimator
from .logs import cli_logging, verbosity_level

log = logging.getLogger(__name__)


class CliError(Exception):
    """A problem with the user's input, reported as one line."""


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
    if ("width" in cam) != ("height" in cam):
        raise CliError(f"{path}: give both width and height, or neither")
    if "width" in cam:
        try:
            size = (as_count(cam["width"], "width"), as_count(cam["height"], "height"))
        except ValueError as exc:
            raise CliError(f"{path}: {exc}") from None
        if size[0] * size[1] > _core.MAX_IMAGE_PIXELS:
            raise CliError(f"{path}: a {size[0]} x {size[1]} image is larger than {_core.MAX_IMAGE_PIXELS} pixels")
    return np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]]), size


def _write_json(path: str, data) -> None:
    write_atomically(path, json.dumps(data, indent=2))
    print(f"wrote {path}")


# ----------------------------------------------------------------------------- subcommands


def _cmd_demo(args: argparse.Namespace) -> int:
    demo.run_demo(output_dir=args.output, cache_dir=args.cache_dir, rate=args.rate, figures=not args.no_figures)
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
    if len(args.class_id) != len(args.mesh):
        raise CliError(f"--class-id: expected one id per mesh ({len(args.mesh)}), got {len(args.class_id)}")
    _check_engine(args)
    objects = {}
    for cid, path in zip(args.class_id, args.mesh):
        if cid in objects:
            raise CliError(f"--class-id: {cid!r} given twice")
        objects[cid] = Mesh.load(path, scale=args.scale)
    views = sample_views(args.views, radius=args.radius, elevation=tuple(args.elevation))
    det = Detector(modalities=tuple(args.modalities))
    log.info("training %s: %d views at %g m", ", ".join(map(repr, objects)), len(views), args.radius)
    progress = False if args.quiet else None
    train_objects(det, objects, K, size, views, progress=progress, workers=args.workers, scheduler=args.scheduler)
    empty = [cid for cid in objects if det.num_templates(cid) == 0]
    if empty:
        raise CliError(
            f"no view of {', '.join(map(repr, empty))} gave a template (the object is outside the "
            f"{size[0]} x {size[1]} image or too small at {args.radius:g} m?); nothing written"
        )
    Path(args.output).parent.mkdir(parents=True, exist_ok=True)
    det.save(args.output)
    if len(objects) > 1:
        print(", ".join(f"{cid}: {det.num_templates(cid)}" for cid in objects))
    print(f"{det.num_templates()} templates; wrote {args.output}")
    return 0


def _check_engine(args: argparse.Namespace) -> None:
    """Dask must be importable before any work when --workers or --scheduler is given."""
    if args.workers is not None or args.scheduler is not None:
        require_distributed()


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
    if args.joints and not args.arm:
        raise CliError("--joints needs --arm")
    robot = None
    if args.arm:
        from .. import arm  # the optional extra: ImportError says what to install

        robot = arm.load(args.arm)
    task = TaskSequence(poses[0], limits[0], workspace=workspace, rest=args.rest, arm=robot)
    for name, H, lim in zip(names[1:], poses[1:], limits):
        task.move_to(name, H, limits=lim)
    seq = task.build()  # with --arm, raises TaskInfeasibleError (a ValueError) naming the motion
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
    if task.arm_result is not None:
        print(f"{args.arm}: joint trajectory against its limits")
        print(task.arm_result.feasibility.table())
        if args.joints:
            print(f"wrote {task.arm_result.trajectory.write_csv(args.joints)}")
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
    _check_engine(args)
    dataset = open_dataset(args.dataset, args.scene)
    progress = False if args.quiet or args.quiet_command else None
    engine = {"frames": args.frames, "workers": args.workers, "scheduler": args.scheduler}
    if args.results:
        estimates = read_bop_results(args.results)
        result = evaluate_results(dataset, estimates, objects=args.objects, progress=progress, **engine)
    else:
        if args.estimator == "oracle":
            estimator = OracleEstimator(dataset)
        elif args.estimator == "linemod":
            estimator = dataset_estimator(
                dataset,
                templates=args.templates,
                radius=args.radius,
                inplane=args.inplane,
                elevation=args.elevation,
                objects=args.objects,
                cache_dir=args.cache,
                progress=progress,
                edge_refine=args.edge_refine,
                threshold=args.threshold,
            )
        else:
            raise CliError(f"--estimator: expected 'linemod' or 'oracle', got {args.estimator!r}")
        result = evaluate(
            dataset,
            estimator,
            objects=args.objects,
            progress=progress,
            known_instances=args.known_instances,
            **engine,
        )
    print(result.table())
    if args.csv:
        result.to_csv(args.csv)
        print(f"wrote {args.csv}")
    if args.bop_csv:
        Path(args.bop_csv).parent.mkdir(parents=True, exist_ok=True)
        n = result.to_bop_csv(args.bop_csv)
        print(f"wrote {n} estimates to {args.bop_csv} (BOP results format)")
    return 0


def _cmd_synthesize(args: argparse.Namespace) -> int:
    for option, value in (("--scenes", args.scenes), ("--images", args.images)):
        if value < 1:
            raise CliError(f"{option}: expected a positive count, got {value}")
    folder = Path(args.models)
    if not folder.is_dir():
        raise CliError(f"{folder}: not a folder of models (obj_XXXXXX.ply)")
    meshes = {}
    for path in sorted(folder.glob("obj_*.ply")):
        try:
            obj_id = int(path.stem[4:])
        except ValueError:
            raise CliError(f"{path}: expected a name obj_<id>.ply") from None
        meshes[obj_id] = Mesh.load(path, scale=args.scale)
    if not meshes:
        raise CliError(f"{folder}: no obj_<id>.ply model")
    if args.objects:
        missing = sorted(set(args.objects) - set(meshes))
        if missing:
            raise CliError(f"--objects: no model for {missing} in {folder}")
        meshes = {k: meshes[k] for k in args.objects}
    symmetries = {}
    if (folder / "models_info.json").is_file():
        for key, entry in load_json(folder / "models_info.json").items():
            sym = {k: v for k, v in entry.items() if k.startswith("symmetries_")}
            if sym and int(key) in meshes:
                symmetries[int(key)] = sym
    backgrounds = [b for d in args.backgrounds for b in read_backgrounds(d)] if args.backgrounds else None
    scenes = synthesize_scenes(
        meshes,
        args.scenes,
        output=args.output,
        backgrounds=backgrounds,
        images_per_scene=args.images,
        objects_per_image=tuple(args.per_image),
        distance=tuple(args.distance),
        min_visib_fract=args.min_visib_fract,
        symmetries=symmetries,
        seed=args.seed,
        overwrite=args.overwrite,
        progress=False if args.quiet or args.quiet_command else None,
    )
    print(f"{len(scenes)} scenes of {args.images} images; wrote {args.output}")
    return 0


def _cmd_register(args: argparse.Namespace) -> int:
    if args.t_low > args.t_high:
        raise CliError(f"--t-low {args.t_low:g} must not exceed --t-high {args.t_high:g}")
    board = load_board(args.board)
    K, _ = _read_camera(args.camera)
    frames = FrameFolder(args.frames)
    mesh = Mesh.load(args.model, scale=args.scale) if args.model else None
    if mesh is None and not frames.has_depth:
        missing = sum(d is None for d in frames.depths)
        raise CliError(f"{args.frames}: {missing} frames without depth/ images; the mask needs depth (or give --model)")
    placement = None
    if args.placement:
        placement = np.asarray(load_json(args.placement), dtype=np.float64)
        if placement.shape != (4, 4):
            raise CliError(f"{args.placement}: expected a 4x4 matrix (T_board_obj, metres)")
    reg = register_frames(
        frames,
        board,
        K,
        class_id=args.class_id,
        t_low=args.t_low,
        t_high=args.t_high,
        T_board_obj=placement,
        mesh=mesh,
        progress=False if args.quiet or args.quiet_command else None,
    )
    found = [f for f in reg.frames if f.T_cam_obj is not None]
    if not found:
        raise CliError(f"{args.frames}: the board was not found in any of the {len(reg.frames)} frames")
    if reg.sets_added == 0:
        raise CliError(f"{args.frames}: no frame gave a template set ({reg.frames[-1].reason})")
    Path(args.output).parent.mkdir(parents=True, exist_ok=True)
    reg.detector.save(args.output)
    s = reg.summary()
    print(
        f"{s['sets_added']} sets from {s['frames']} frames ({s['without_board']} without the board, "
        f"{s['skipped']} skipped); {s['covered_solid_angle_sr']:.2f} sr of the view hemisphere covered, "
        f"predicted orientation error {s['predicted_error_deg']:.1f} deg; wrote {args.output}"
    )
    if args.json:
        rows = [
            {
                "name": f.name,
                "added": f.added,
                "similarity": None if np.isnan(f.similarity) else f.similarity,
                "reason": f.reason,
                "template_id": f.template_id,
                "depth_scale": f.depth_scale,
                "T_cam_obj": None if f.T_cam_obj is None else f.T_cam_obj.tolist(),
            }
            for f in reg.frames
        ]
        _write_json(args.json, {"summary": s, "T_board_obj": np.asarray(reg.T_board_obj).tolist(), "frames": rows})
    return 0


# ----------------------------------------------------------------------------- parser


def build_parser():
    """The ``posemotion`` argument parser with its subcommands."""
    return _build_parser(
        {
            "train": _cmd_train,
            "detect": _cmd_detect,
            "plan": _cmd_plan,
            "evaluate": _cmd_evaluate,
            "synthesize": _cmd_synthesize,
            "register": _cmd_register,
            "demo": _cmd_demo,
        }
    )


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
    level = verbosity_level(args.verbose, args.quiet or getattr(args, "quiet_command", False))
    with cli_logging(level):
        try:
            return func(args)
        except (CliError, ValueError, TypeError, OSError, ImportError, MemoryError) as exc:
            # the user's input or environment: a missing file, a bad value, an optional part
            # not installed, a request larger than the memory
            print(f"posemotion {args.command}: error: {_first_line(exc)}", file=sys.stderr)
            return 2
        except KeyboardInterrupt:
            print(f"posemotion {args.command}: interrupted", file=sys.stderr)
            return 130
        except Exception as exc:  # a bug of posemotion: one line and a hint, never a traceback
            print(
                f"posemotion {args.command}: internal error: {type(exc).__name__}: {_first_line(exc)} "
                "(please report it with the command line; run with -v for details)",
                file=sys.stderr,
            )
            logging.getLogger(__name__).debug("internal error", exc_info=True)
            return 1


def _first_line(exc: BaseException) -> str:
    text = str(exc)
    return text.splitlines()[0] if text.strip() else type(exc).__name__


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
