"""One scene of a BOP data set (https://bop.felk.cvut.cz/datasets/ format)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Dict, Iterator, List, Optional, Tuple, Union

import numpy as np

from ... import _core
from ...geometry import validate_pose
from ...io import read_color, read_depth
from ...io.files import load_json
from .parsing import annotation_rotation, camera_matrix, finite_numbers, pixel_box, required
from .records import Frame, GtPose, ModelInfo

__all__ = ["BopScene", "read_ply_vertices"]

PathLike = Union[str, "os.PathLike[str]"]
MM = 1e-3  # metres per millimetre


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
        self._scene_gt = load_json(d / "scene_gt.json")
        if not isinstance(self._scene_gt, dict):
            raise ValueError(f"{d / 'scene_gt.json'}: expected an object keyed by image id")
        info_path = d / "scene_gt_info.json"
        self._scene_gt_info = load_json(info_path) if info_path.is_file() else {}
        cam_path = d / "scene_camera.json"
        self._scene_camera = load_json(cam_path) if cam_path.is_file() else {}
        camera_json = _find_upwards(d, "camera.json")
        self._camera = load_json(camera_json) if camera_json else None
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
            K = finite_numbers(required(entry, "cam_K", where), 9, where + " cam_K").reshape(3, 3)
            scale = float(entry.get("depth_scale", self._camera.get("depth_scale", 1.0) if self._camera else 1.0))
        elif self._camera is not None:
            K = camera_matrix(self._camera, "camera.json")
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
            R = finite_numbers(required(g, "cam_R_m2c", where), 9, where + " cam_R_m2c").reshape(3, 3)  # row-major
            T[:3, :3] = annotation_rotation(R, where + " cam_R_m2c")
            T[:3, 3] = finite_numbers(required(g, "cam_t_m2c", where), 3, where + " cam_t_m2c") * MM
            T = validate_pose(T, where)
            info = infos[i] if i < len(infos) else {}
            out.append(
                GtPose(
                    obj_id=int(required(g, "obj_id", where)),
                    T_cam_obj=T,
                    bbox_visib=pixel_box(info.get("bbox_visib"), where + " bbox_visib"),
                    visib_fract=float(info["visib_fract"]) if "visib_fract" in info else None,
                    bbox_obj=pixel_box(info.get("bbox_obj"), where + " bbox_obj"),
                )
            )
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
        color = read_color(self._image_file(self.rgb_dir, image_id))
        depth = None
        if self.depth_dir is not None:
            raw = read_depth(self._image_file(self.depth_dir, image_id))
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
            raw = load_json(path)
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
    diameter = float(required(entry, "diameter", where)) * MM
    if not (np.isfinite(diameter) and diameter > 0):
        raise ValueError(f"{where}: diameter must be positive")
    corner = size = None
    if all(k in entry for k in ("min_x", "min_y", "min_z", "size_x", "size_y", "size_z")):
        corner = np.array([entry[k] for k in ("min_x", "min_y", "min_z")], float) * MM
        size = np.array([entry[k] for k in ("size_x", "size_y", "size_z")], float) * MM
    discrete = []
    for i, s in enumerate(entry.get("symmetries_discrete", [])):
        S = finite_numbers(s, 16, f"{where} symmetries_discrete[{i}]").reshape(4, 4).copy()  # row-major, mm
        S[:3, 3] *= MM
        discrete.append(validate_pose(S, f"{where} symmetries_discrete[{i}]"))
    continuous = []
    for i, s in enumerate(entry.get("symmetries_continuous", [])):
        w = f"{where} symmetries_continuous[{i}]"
        axis = finite_numbers(required(s, "axis", w), 3, w + " axis")
        if np.linalg.norm(axis) == 0:
            raise ValueError(f"{w}: zero axis")
        continuous.append(
            (axis / np.linalg.norm(axis), finite_numbers(required(s, "offset", w), 3, w + " offset") * MM)
        )
    return ModelInfo(obj_id, diameter, corner, size, discrete, continuous)
