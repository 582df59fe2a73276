"""Registration: template sets from real RGB-D frames of an object standing on a board.

Each frame goes through the same steps (report section 3.4.1):

1. :func:`~posemotion.calibration.detect_board` gives ``T_cam_board`` (with depth, the board
   plane and the metric scale; ``scale_from_depth`` uses the scaled pose).
2. The placement ``T_board_obj`` gives ``T_cam_obj = T_cam_board T_board_obj``. By default
   the object frame is a virtual origin at the platform centre (the board origin) with z up,
   out of the board (report 3.4.4); the object is then known only by the frames.
3. The mask: the depth points above the board plane inside the platform region
   (:func:`~posemotion.calibration.object_mask`, no mesh), or the mesh's rendered silhouette.
4. Online learning (section 3.4.3): ``Detector.learn(t_low, t_high)`` adds a set only when the
   class is empty or the best similarity of its sets at the mask lies in [t_low, t_high):
   below t_low the frame is taken as unreliable, at t_high or above as already known.
5. The view of every added set goes into a :class:`~posemotion.calibration.ViewCoverage`.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from typing import Iterable, List, Optional, Sized, Tuple

import numpy as np

from .._util import progress_bar
from ..geometry import validate_intrinsics, validate_pose
from ..io.mesh import Mesh
from ..linemod import Detector
from ..render import render
from .board import Board
from .coverage import ViewCoverage
from .detect import BoardNotFoundError, detect_board
from .mask import object_mask
from .placement import align_mesh, virtual_origin

__all__ = ["RegisteredFrame", "Registration", "register_frames"]

log = logging.getLogger(__name__)

#: Fewest mask pixels a frame must have to be learnt from.
MIN_MASK_PIXELS = 200


@dataclass
class RegisteredFrame:
    """What registration did with one frame."""

    index: int
    name: str
    T_cam_obj: Optional[np.ndarray]
    added: bool
    similarity: float  # best similarity of the sets before this frame (percent; NaN if skipped)
    reason: str
    template_id: int = -1
    depth_scale: Optional[float] = None
    reprojection_error_px: float = float("nan")
    mask_pixels: int = 0


@dataclass
class Registration:
    """The result of :func:`register_frames`: the detector with the added sets, what happened
    to each frame and the covered view hemisphere."""

    detector: Detector
    class_id: str
    T_board_obj: Optional[np.ndarray]
    t_low: float
    t_high: float
    frames: List[RegisteredFrame] = field(default_factory=list)
    coverage: ViewCoverage = field(default_factory=ViewCoverage)

    @property
    def sets_added(self) -> int:
        return sum(f.added for f in self.frames)

    def summary(self) -> dict:
        """Counts (``skipped``: board found, but no usable mask or too few features), the covered
        solid angle (sr) and the predicted orientation error (degrees)."""
        no_board = sum(f.T_cam_obj is None for f in self.frames)
        skipped = sum(f.T_cam_obj is not None and not f.added and math.isnan(f.similarity) for f in self.frames)
        return {
            "frames": len(self.frames),
            "sets_added": self.sets_added,
            "without_board": no_board,
            "skipped": skipped,
            "covered_solid_angle_sr": self.coverage.solid_angle,
            "predicted_error_deg": self.coverage.predicted_error_deg(),
        }


def _frame(item) -> Tuple[str, np.ndarray, Optional[np.ndarray]]:
    if isinstance(item, tuple) and len(item) == 3:
        return str(item[0]), item[1], item[2]
    if isinstance(item, tuple) and len(item) == 2:
        return "", item[0], item[1]
    raise ValueError(f"frames: expected (color, depth) or (name, color, depth) items, got {type(item).__name__}")


def _thresholds(t_low: float, t_high: float) -> None:
    for name, v in (("t_low", t_low), ("t_high", t_high)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not (0.0 <= v <= 100.0):
            raise ValueError(f"{name}: expected a percentage in [0, 100], got {v!r}")
    if t_low > t_high:
        raise ValueError(f"t_low: must not exceed t_high ({t_high}), got {t_low}")


def register_frames(
    frames: Iterable,
    board: Board,
    K,
    *,
    detector: Optional[Detector] = None,
    class_id: str = "object",
    t_low: float = 80.0,
    t_high: float = 90.0,
    T_board_obj=None,
    mesh: Optional[Mesh] = None,
    dist=None,
    scale_from_depth: bool = True,
    min_height: float = 0.008,
    progress: Optional[bool] = None,
) -> Registration:
    """Register template sets from ``frames`` (module doc).

    ``frames``: an iterable of ``(color, depth)`` or ``(name, color, depth)``: RGB uint8 and
    uint16 mm (``depth`` may be None when ``mesh`` gives the mask and the detector uses no
    depth modality). ``detector``: where the sets go (default: a new colour-gradient +
    depth-normal detector). ``T_board_obj``: the placement (default :func:`virtual_origin`);
    with ``mesh`` (metres, in the object frame) the mask is its rendered silhouette.
    Frames where the board is not found are recorded and skipped; a frame without depth
    when the mask needs it raises ValueError."""
    if not isinstance(board, Board):
        raise TypeError(f"board: expected a posemotion.calibration.Board, got {type(board).__name__}")
    K = validate_intrinsics(K)
    _thresholds(t_low, t_high)
    if not isinstance(class_id, str) or not class_id:
        raise ValueError(f"class_id: expected a non-empty string, got {class_id!r}")
    T_bo = None if T_board_obj is None else validate_pose(T_board_obj, "T_board_obj")
    if T_bo is None and mesh is None:
        T_bo = virtual_origin()
    if mesh is not None and not isinstance(mesh, Mesh):
        raise TypeError(f"mesh: expected a posemotion.Mesh, got {type(mesh).__name__}")
    det = detector if detector is not None else Detector(modalities=("color_gradient", "depth_normal"))
    uses_depth = "depth_normal" in det.modalities
    reg = Registration(det, class_id, T_bo, float(t_low), float(t_high))
    bar = progress_bar(len(frames) if isinstance(frames, Sized) else 0, "register", enabled=progress)
    for i, item in enumerate(frames):
        bar.update(1)
        name, color, depth = _frame(item)
        name = name or f"frame {i}"
        if depth is None and (mesh is None or uses_depth):
            need = "the object mask" if mesh is None else "the detector's depth_normal modality"
            raise ValueError(f"{name}: no depth image, which {need} needs")
        try:
            bd = detect_board(color, board, K, dist=dist, depth=depth)
        except BoardNotFoundError as exc:
            reg.frames.append(RegisteredFrame(i, name, None, False, float("nan"), f"board not found: {exc}"))
            log.info("%s: board not found (%s)", name, exc)
            continue
        T_cb = bd.T_cam_board_metric if scale_from_depth else bd.T_cam_board
        if T_bo is None and mesh is not None:  # no placement: the mesh aligned once, to this first frame
            if depth is None:
                raise ValueError(f"{name}: no depth image, which aligning the mesh needs (or give T_board_obj)")
            T_bo = reg.T_board_obj = align_mesh(mesh, T_cb, depth, object_mask(depth, K, bd, board), K)
            log.info("%s: mesh aligned to the depth above the platform", name)
        assert T_bo is not None
        T_co = T_cb @ T_bo
        if mesh is not None:
            r = render(mesh, T_co, K, (color.shape[1], color.shape[0]))
            mask = np.where(r.mask > 0, 255, 0).astype(np.uint8)
        else:
            assert depth is not None  # checked above: the mask needs depth
            mask = object_mask(depth, K, bd, board, min_height=min_height)
        n_mask = int(np.count_nonzero(mask))
        rec = RegisteredFrame(
            i, name, T_co, False, float("nan"), "", depth_scale=bd.depth_scale,
            reprojection_error_px=bd.reprojection_error_px, mask_pixels=n_mask,
        )  # fmt: skip
        if n_mask < MIN_MASK_PIXELS:
            rec.reason = f"mask of {n_mask} pixels (fewer than {MIN_MASK_PIXELS}): skipped"
            reg.frames.append(rec)
            continue
        try:
            res = det.learn(class_id, color, mask, depth=depth, K=K, t_low=t_low, t_high=t_high, T_cam_obj=T_co)
        except ValueError as exc:  # too few features in the mask
            rec.reason = f"not learnt: {exc}"
            reg.frames.append(rec)
            continue
        rec.added, rec.reason, rec.template_id = bool(res.added), res.reason, int(res.template_id)
        first = res.added and det.num_templates(class_id) == 1
        rec.similarity = float("nan") if first else float(res.best_similarity)
        if res.added:
            reg.coverage.add(T_co)
        reg.frames.append(rec)
    bar.close()
    s = reg.summary()
    log.info(
        "registered %d sets from %d frames (%d without the board, %d skipped); %.2f sr covered, "
        "predicted error %.2f deg",
        s["sets_added"], s["frames"], s["without_board"], s["skipped"], s["covered_solid_angle_sr"],
        s["predicted_error_deg"],
    )  # fmt: skip
    return reg
