"""Data sets with ground truth: BOP scenes and the bundled bearing-housing frame.

Everything is converted to the library's conventions on loading: poses ``T_cam_obj`` are
4x4 in metres (BOP stores millimetres), colour is ``HxWx3 uint8`` RGB, depth ``HxW
uint16`` millimetres or ``None`` when the data set has none (LINEMOD-Occluded's sample),
``K`` is 3x3 float64. Problems with the files raise ``ValueError`` naming the file.

* :class:`BopScene` reads one scene in the BOP format
  (https://github.com/thodan/bop_toolkit/blob/master/docs/bop_datasets_format.md):
  ``scene_gt.json``, ``scene_gt_info.json`` (optional), ``scene_camera.json`` or a
  ``camera.json`` next to the scene or in a parent folder, ``rgb/``, ``depth/`` (optional),
  ``models/`` with ``models_info.json`` (read on first use).
* :class:`BearingFrame` is the one real Kinect v2 frame in
  ``posemotion/data/bearing_rgbd``. Its ground truth came from an ArUco board: the
  model reprojects onto the part in the colour image but its visible surface lies about
  37 mm in front of the measured depth (median over the visible points; see
  ``/work/shared/README.md``), so treat the ground-truth depth as approximate.

PCD point clouds are read by ``posemotion.read_point_cloud`` (PCL), not here.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Iterator, List, Optional, Tuple, Union

import numpy as np

from . import imageio
from . import _core
from ._core import validate_pose

__all__ = ["GtPose", "Frame", "ModelInfo", "BopScene", "BearingFrame", "open_dataset", "read_ply_vertices"]

PathLike = Union[str, "os.PathLike[str]"]
MM = 1e-3  # metres per millimetre


@dataclass(frozen=True, eq=False)
class GtPose:
    """One annotated object instance in a frame."""

    obj_id: int
    T_cam_obj: np.ndarray  # 4x4, metres
    bbox_visib: Optional[Tuple[int, int, int, int]] = None  # x, y, width, height (pixels) of the visible part
    visib_fract: Optional[float] = None  # visible fraction of the projected silhouette
    bbox_obj: Optional[Tuple[int, int, int, int]] = None  # box of the whole projected silhouette


@dataclass(frozen=True, eq=False)
class Frame:
    """One image with its intrinsics and ground truth."""

    image_id: int
    color: np.ndarray  # HxWx3 uint8 RGB
    depth: Optional[np.ndarray]  # HxW uint16 millimetres, or None
    K: np.ndarray  # 3x3
    gt: List[GtPose]


@dataclass(frozen=True, eq=False)
class ModelInfo:
    """Size and symmetries of an object model (metres)."""

    obj_id: int
    diameter: float  # largest distance between two model points
    min_corner: Optional[np.ndarray] = None  # (3,) corner of the axis-aligned box
    size: Optional[np.ndarray] = None  # (3,) extent of the box
    symmetries_discrete: List[np.ndarray] = field(default_factory=list)  # 4x4 transforms S with S(X) = X
    symmetries_continuous: List[Tuple[np.ndarray, np.ndarray]] = field(default_factory=list)  # (unit axis, offset)

    @property
    def is_symmetric(self) -> bool:
        return bool(self.symmetries_discrete or self.symmetries_continuous)

    def symmetry_transforms(self, max_step_fraction: float = 0.01) -> np.ndarray:
        """All symmetry transforms as an (M, 4, 4) array, the identity first.

        A continuous symmetry (rotation about ``axis`` through ``offset``) is sampled
        finely enough that no model point moves more than ``max_step_fraction`` of the
        diameter between samples: a point is at most diameter/2 from the axis, so a step of
        2 * max_step_fraction radians suffices. Discrete and continuous symmetries combine
        as all products (as BOP does for objects with both).
        """
        if not (0 < max_step_fraction <= 1):
            raise ValueError(f"max_step_fraction: expected a fraction in (0, 1], got {max_step_fraction}")
        discrete = [np.eye(4)] + list(self.symmetries_discrete)
        continuous = [np.eye(4)]
        for axis, offset in self.symmetries_continuous:
            n = int(math.ceil(2 * math.pi / (2 * max_step_fraction)))
            for k in range(1, n):
                angle = 2 * math.pi * k / n
                R = _axis_angle(axis, angle)
                T = np.eye(4)
                T[:3, :3] = R
                T[:3, 3] = offset - R @ offset  # rotation about the line through `offset`
                continuous.append(T)
        return np.stack([C @ D for C in continuous for D in discrete])


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' formula."""
    a = axis / np.linalg.norm(axis)
    S = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * S + (1 - math.cos(angle)) * (S @ S)


# ----------------------------------------------------------------------------- file helpers


def _load_json(path: Path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except FileNotFoundError:
        raise ValueError(f"{path}: no such file") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: malformed JSON ({exc})") from None


def _get(entry: dict, key: str, where: str):
    if not isinstance(entry, dict) or key not in entry:
        raise ValueError(f"{where}: missing '{key}'")
    return entry[key]


def _numbers(value, count: int, where: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ValueError(f"{where}: expected {count} numbers") from None
    if arr.size != count or not np.all(np.isfinite(arr)):
        raise ValueError(f"{where}: expected {count} finite numbers, got {np.asarray(value).size}")
    return arr


def _K_from_camera_json(cam: dict, where: str) -> np.ndarray:
    fx, fy, cx, cy = (float(_get(cam, k, where)) for k in ("fx", "fy", "cx", "cy"))
    return np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])


# LINEMOD-Occluded's annotations are orthonormal only to about 9.4e-3 (object 5 in the
# sample; the median is 2.4e-4), beyond validate_pose's 1e-3 for hand-typed poses. Ground
# truth this close is projected onto SO(3) here; anything further off is an error.
ANNOTATION_ORTHONORMAL_TOLERANCE = 0.02


def _nearest_rotation(R: np.ndarray, where: str) -> np.ndarray:
    deviation = float(np.abs(R.T @ R - np.eye(3)).max())
    if deviation > ANNOTATION_ORTHONORMAL_TOLERANCE:
        raise ValueError(f"{where}: not a rotation (max |R^T R - I| = {deviation:.3g})")
    if np.linalg.det(R) < 0:
        raise ValueError(f"{where}: a reflection, not a rotation")
    return _core.project_to_so3(R)  # nearest rotation in the Frobenius norm


def _box(value, where: str) -> Optional[Tuple[int, int, int, int]]:
    if value is None:
        return None
    b = _numbers(value, 4, where)
    return (int(b[0]), int(b[1]), int(b[2]), int(b[3]))


def read_ply_vertices(path: PathLike) -> np.ndarray:
    """The vertex positions ``(N, 3)`` of a PLY or OBJ file, in the file's units (the io component's reader)."""
    return _core.Mesh.load(str(path), 1.0).vertices


def _find_upwards(start: Path, relative: str, levels: int = 2) -> Optional[Path]:
    for folder in [start, *list(start.parents)[:levels]]:
        if (folder / relative).exists():
            return folder / relative
    return None


class BopScene:
    """One scene of a BOP data set; iterating yields :class:`Frame` objects.

    ``path`` is the scene folder (holding ``scene_gt.json``) or a split folder holding
    scene folders ``000002/``...; then ``scene_id`` picks one (needed when there are several).
    Images are read when a frame is requested; ``models_info`` on first use.
    """

    def __init__(self, path: PathLike, scene_id: Optional[int] = None):
        root = Path(path)
        if not root.is_dir():
            raise ValueError(f"path: {root} is not a folder")
        self.scene_dir = self._scene_folder(root, scene_id)
        d = self.scene_dir
        self._scene_gt = _load_json(d / "scene_gt.json")
        if not isinstance(self._scene_gt, dict):
            raise ValueError(f"{d / 'scene_gt.json'}: expected an object keyed by image id")
        info_path = d / "scene_gt_info.json"
        self._scene_gt_info = _load_json(info_path) if info_path.is_file() else {}
        cam_path = d / "scene_camera.json"
        self._scene_camera = _load_json(cam_path) if cam_path.is_file() else {}
        camera_json = _find_upwards(d, "camera.json")
        self._camera = _load_json(camera_json) if camera_json else None
        if not self._scene_camera and self._camera is None:
            raise ValueError(f"{d}: no scene_camera.json and no camera.json (intrinsics unknown)")
        try:
            self.image_ids: List[int] = sorted(int(k) for k in self._scene_gt)
        except ValueError:
            raise ValueError(f"{d / 'scene_gt.json'}: image ids must be integers") from None
        self.rgb_dir = d / "rgb"
        if not self.rgb_dir.is_dir():
            raise ValueError(f"{d}: no rgb/ folder")
        self.depth_dir: Optional[Path] = d / "depth" if (d / "depth").is_dir() else None
        models = _find_upwards(d, "models")
        self.models_dir: Optional[Path] = models if models and models.is_dir() else None
        self._models_info: Optional[Dict[int, ModelInfo]] = None
        self._model_points: Dict[int, np.ndarray] = {}

    @staticmethod
    def _scene_folder(root: Path, scene_id: Optional[int]) -> Path:
        if scene_id is not None:
            name = f"{int(scene_id):06d}"
            if (root / name / "scene_gt.json").is_file():
                return root / name
            if root.name == name and (root / "scene_gt.json").is_file():
                return root
            raise ValueError(f"scene_id: no scene {name} in {root}")
        if (root / "scene_gt.json").is_file():
            return root
        scenes = sorted(p for p in root.iterdir() if (p / "scene_gt.json").is_file())
        if len(scenes) == 1:
            return scenes[0]
        if not scenes:
            raise ValueError(f"path: {root} holds no scene_gt.json (not a BOP scene)")
        raise ValueError(f"scene_id: {root} holds {len(scenes)} scenes ({', '.join(p.name for p in scenes)}); pick one")

    # -- sequence protocol
    def __len__(self) -> int:
        return len(self.image_ids)

    def __iter__(self) -> Iterator[Frame]:
        for image_id in self.image_ids:
            yield self.frame(image_id)

    def __getitem__(self, index: int) -> Frame:
        """The ``index``-th frame in image-id order (see :meth:`frame` for lookup by id)."""
        if not isinstance(index, (int, np.integer)):
            raise TypeError(f"index: expected an integer, got {type(index).__name__}")
        if not -len(self) <= index < len(self):
            raise IndexError(f"index {index} out of range for {len(self)} frames")
        return self.frame(self.image_ids[index])

    def __repr__(self) -> str:
        return f"BopScene({str(self.scene_dir)!r}, {len(self)} frames, depth={'yes' if self.depth_dir else 'no'})"

    @property
    def objects(self) -> List[int]:
        """Object ids annotated in the scene."""
        return sorted({int(g["obj_id"]) for gts in self._scene_gt.values() for g in gts if "obj_id" in g})

    # -- frames
    def intrinsics(self, image_id: int) -> Tuple[np.ndarray, float]:
        """``(K, depth_scale)`` of an image: scene_camera.json first, else camera.json."""
        entry = self._scene_camera.get(str(image_id))
        if entry is not None:
            where = f"{self.scene_dir / 'scene_camera.json'}: image {image_id}"
            K = _numbers(_get(entry, "cam_K", where), 9, where + " cam_K").reshape(3, 3)
            scale = float(entry.get("depth_scale", self._camera.get("depth_scale", 1.0) if self._camera else 1.0))
        elif self._camera is not None:
            K = _K_from_camera_json(self._camera, "camera.json")
            scale = float(self._camera.get("depth_scale", 1.0))
        else:
            raise ValueError(f"{self.scene_dir / 'scene_camera.json'}: no entry for image {image_id}")
        if not (np.isfinite(scale) and scale > 0):
            raise ValueError(f"image {image_id}: depth_scale must be positive, got {scale}")
        return K, scale

    def ground_truth(self, image_id: int) -> List[GtPose]:
        """Annotated poses of an image, metres."""
        key = str(image_id)
        if key not in self._scene_gt:
            raise ValueError(f"image_id: {image_id} is not in {self.scene_dir / 'scene_gt.json'}")
        infos = self._scene_gt_info.get(key, [])
        out = []
        for i, g in enumerate(self._scene_gt[key]):
            where = f"{self.scene_dir / 'scene_gt.json'}: image {image_id}, instance {i}"
            T = np.eye(4)
            R = _numbers(_get(g, "cam_R_m2c", where), 9, where + " cam_R_m2c").reshape(3, 3)  # row-major
            T[:3, :3] = _nearest_rotation(R, where + " cam_R_m2c")
            T[:3, 3] = _numbers(_get(g, "cam_t_m2c", where), 3, where + " cam_t_m2c") * MM
            T = validate_pose(T, where)
            info = infos[i] if i < len(infos) else {}
            out.append(GtPose(
                obj_id=int(_get(g, "obj_id", where)),
                T_cam_obj=T,
                bbox_visib=_box(info.get("bbox_visib"), where + " bbox_visib"),
                visib_fract=float(info["visib_fract"]) if "visib_fract" in info else None,
                bbox_obj=_box(info.get("bbox_obj"), where + " bbox_obj"),
            ))
        return out

    def _image_file(self, folder: Path, image_id: int) -> Path:
        for ext in (".png", ".jpg", ".jpeg", ".tif"):
            p = folder / f"{image_id:06d}{ext}"
            if p.is_file():
                return p
        raise ValueError(f"{folder}: no image file for image {image_id} ({image_id:06d}.png/.jpg)")

    def frame(self, image_id: int) -> Frame:
        """The frame with BOP image id ``image_id`` (images read now)."""
        gt = self.ground_truth(image_id)
        K, depth_scale = self.intrinsics(image_id)
        color = imageio.read_color(self._image_file(self.rgb_dir, image_id))
        depth = None
        if self.depth_dir is not None:
            raw = imageio.read_depth(self._image_file(self.depth_dir, image_id))
            if raw.shape != color.shape[:2]:
                raise ValueError(f"image {image_id}: depth {raw.shape} and colour {color.shape[:2]} sizes differ")
            # BOP: depth * depth_scale = millimetres; kept as uint16 mm (rounded).
            depth = raw if depth_scale == 1.0 else np.clip(np.rint(raw * depth_scale), 0, 65535).astype(np.uint16)
        return Frame(image_id=image_id, color=color, depth=depth, K=K, gt=gt)

    # -- models
    @property
    def models_info(self) -> Dict[int, ModelInfo]:
        """``models_info.json`` in metres (read on first use)."""
        if self._models_info is None:
            if self.models_dir is None:
                raise ValueError(f"{self.scene_dir}: no models/ folder next to the scene or above it")
            path = self.models_dir / "models_info.json"
            raw = _load_json(path)
            self._models_info = {int(k): _model_info(int(k), v, f"{path}: object {k}") for k, v in raw.items()}
        return self._models_info

    def model_path(self, obj_id: int) -> Path:
        """The PLY mesh of an object (millimetres, as BOP ships it)."""
        if self.models_dir is None:
            raise ValueError(f"{self.scene_dir}: no models/ folder next to the scene or above it")
        p = self.models_dir / f"obj_{int(obj_id):06d}.ply"
        if not p.is_file():
            raise ValueError(f"obj_id: no model {p}")
        return p

    def model_points(self, obj_id: int) -> np.ndarray:
        """The model's vertices in metres, ``(N, 3)`` (cached)."""
        if obj_id not in self._model_points:
            self._model_points[obj_id] = read_ply_vertices(self.model_path(obj_id)) * MM
        return self._model_points[obj_id]


def _model_info(obj_id: int, entry: dict, where: str) -> ModelInfo:
    diameter = float(_get(entry, "diameter", where)) * MM
    if not (np.isfinite(diameter) and diameter > 0):
        raise ValueError(f"{where}: diameter must be positive")
    corner = size = None
    if all(k in entry for k in ("min_x", "min_y", "min_z", "size_x", "size_y", "size_z")):
        corner = np.array([entry[k] for k in ("min_x", "min_y", "min_z")], float) * MM
        size = np.array([entry[k] for k in ("size_x", "size_y", "size_z")], float) * MM
    discrete = []
    for i, s in enumerate(entry.get("symmetries_discrete", [])):
        S = _numbers(s, 16, f"{where} symmetries_discrete[{i}]").reshape(4, 4).copy()  # row-major, mm
        S[:3, 3] *= MM
        discrete.append(validate_pose(S, f"{where} symmetries_discrete[{i}]"))
    continuous = []
    for i, s in enumerate(entry.get("symmetries_continuous", [])):
        w = f"{where} symmetries_continuous[{i}]"
        axis = _numbers(_get(s, "axis", w), 3, w + " axis")
        if np.linalg.norm(axis) == 0:
            raise ValueError(f"{w}: zero axis")
        continuous.append((axis / np.linalg.norm(axis), _numbers(_get(s, "offset", w), 3, w + " offset") * MM))
    return ModelInfo(obj_id, diameter, corner, size, discrete, continuous)


# ----------------------------------------------------------------------------- bearing frame

BEARING_DIR = Path(__file__).resolve().parent / "data" / "bearing_rgbd"


class BearingFrame:
    """The bundled bearing-housing RGB-D frame (a one-frame data set, object id 1).

    Attributes: ``color`` (RGB), ``depth`` (uint16 mm), ``K`` (from linemod_settings.yml:
    fx 1044.87, fy 1045.69141, cx 320, cy 240), ``dist_coeffs`` (k1 k2 p1 p2 k3),
    ``T_cam_obj`` (pose0.yml, metres), ``model_path`` (lagergehaeuse.ply, millimetres).
    The ground truth's depth is about 37 mm off the sensor's (ArUco board; see module doc).
    """

    obj_id = 1
    image_id = 0

    def __init__(self, path: Optional[PathLike] = None):
        d = Path(path) if path is not None else BEARING_DIR
        if not d.is_dir():
            raise ValueError(f"path: {d} is not a folder")
        self.path = d
        settings = d / "linemod_settings.yml"
        read = imageio.read_opencv_yaml_matrix
        fx, fy, cx, cy = (float(read(settings, f"camera {k}")[0, 0]) for k in ("fx", "fy", "cx", "cy"))
        self.K = np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])
        self.dist_coeffs = read(settings, "distortion parameters").ravel()
        self.color = imageio.read_color(d / "img0.png")
        self.depth = imageio.read_depth(d / "depth0.png")
        if self.depth.shape != self.color.shape[:2]:
            raise ValueError(f"{d}: depth {self.depth.shape} and colour {self.color.shape[:2]} sizes differ")
        R = read(d / "pose0.yml", "rotMat")
        p = read(d / "pose0.yml", "position")
        if R.shape != (3, 3) or p.size != 3:
            raise ValueError(f"{d / 'pose0.yml'}: expected a 3x3 rotMat and a 3-element position")
        T = np.eye(4)
        T[:3, :3] = R
        T[:3, 3] = p.ravel() * MM
        self.T_cam_obj = validate_pose(T, f"{d / 'pose0.yml'}")
        self.model_path = d / "lagergehaeuse.ply"
        if not self.model_path.is_file():
            raise ValueError(f"{self.model_path}: no such file")
        self._points: Optional[np.ndarray] = None

    @property
    def frame(self) -> Frame:
        return Frame(self.image_id, self.color, self.depth, self.K, [GtPose(self.obj_id, self.T_cam_obj)])

    def __len__(self) -> int:
        return 1

    def __iter__(self) -> Iterator[Frame]:
        yield self.frame

    def __getitem__(self, index: int) -> Frame:
        if index not in (0, -1):
            raise IndexError(f"index {index} out of range for 1 frame")
        return self.frame

    @property
    def objects(self) -> List[int]:
        return [self.obj_id]

    def model_points(self, obj_id: int = 1) -> np.ndarray:
        """The model's vertices in metres."""
        if obj_id != self.obj_id:
            raise ValueError(f"obj_id: the bearing frame has only object {self.obj_id}")
        if self._points is None:
            self._points = read_ply_vertices(self.model_path) * MM
        return self._points

    @property
    def models_info(self) -> Dict[int, ModelInfo]:
        """Diameter (the mesh's exact vertex diameter) and symmetry of the housing.

        `lagergehaeuse.yml` declares the part rotationally symmetric; the CAD model is a body
        of revolution about its y axis through the origin (x and z both span +-27 mm), so
        the continuous symmetry is that axis (BOP's ``symmetries_continuous`` form): ADD-S,
        MSSD and MSPD then ignore a spin about it, as they must.
        """
        from .mesh import Mesh

        X = self.model_points()
        lo = X.min(axis=0)
        diameter = Mesh.load(self.model_path, scale=MM).diameter
        axis = (np.array([0.0, 1.0, 0.0]), np.zeros(3))
        return {self.obj_id: ModelInfo(self.obj_id, diameter, lo, X.max(axis=0) - lo,
                                       symmetries_continuous=[axis])}


def open_dataset(spec: PathLike, scene_id: Optional[int] = None) -> Union[BopScene, BearingFrame]:
    """``"bearing"`` (the bundled frame) or the path of a BOP scene or split folder."""
    if os.fspath(spec) == "bearing":
        return BearingFrame()
    return BopScene(spec, scene_id)
