"""Writing a data set in the BOP format (Hodan et al., "BOP: Benchmark for 6D object pose
estimation", ECCV 2018; Hodan et al., "BOP Challenge 2020 on 6D object localization",
ECCV Workshops 2020; https://github.com/thodan/bop_toolkit/blob/master/docs/bop_datasets_format.md).

Units as BOP has them: millimetres for translations, models and depth (``depth_scale``
1.0), rotations row-major, boxes ``[x, y, width, height]`` in pixels with BOP's
``calc_2d_bbox`` convention (``width = x_max - x_min``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Dict, List, Mapping, Sequence

import numpy as np

from ...io import write_atomically, write_png
from ...io.mesh import Mesh

__all__ = ["bop_box", "gt_entry", "write_camera", "write_image", "write_masks", "write_models", "write_scene_files"]

MM = 1000.0  # millimetres per metre


def bop_box(xs: np.ndarray, ys: np.ndarray) -> List[int]:
    """BOP's box of pixel coordinates: ``[x_min, y_min, x_max - x_min, y_max - y_min]``,
    ``[-1, -1, -1, -1]`` when there is none."""
    if len(xs) == 0:
        return [-1, -1, -1, -1]
    x0, y0 = int(xs.min()), int(ys.min())
    return [x0, y0, int(xs.max()) - x0, int(ys.max()) - y0]


def _dump(path: Path, data) -> None:
    write_atomically(path, json.dumps(data, indent=1, sort_keys=False) + "\n")


def write_models(folder: Path, meshes: Mapping[int, Mesh], symmetries: Mapping[int, Mapping]) -> None:
    """``models/obj_XXXXXX.ply`` (millimetres, with the meshes' normals and colours) and
    ``models_info.json`` (diameter, the box's ``min_*`` and ``size_*``, symmetries)."""
    folder.mkdir(parents=True, exist_ok=True)
    info: Dict[str, dict] = {}
    for obj_id in sorted(meshes):
        mesh = meshes[obj_id]
        mesh.save_ply(folder / f"obj_{obj_id:06d}.ply", binary=True, scale=1.0 / MM)
        lo, hi = mesh.bounds
        entry = {"diameter": mesh.diameter * MM}
        for k, axis in enumerate("xyz"):
            entry[f"min_{axis}"] = float(lo[k]) * MM
        for k, axis in enumerate("xyz"):
            entry[f"size_{axis}"] = float(hi[k] - lo[k]) * MM
        entry.update(symmetries.get(obj_id, {}))
        info[str(obj_id)] = entry
    _dump(folder / "models_info.json", info)


def write_camera(path: Path, K: np.ndarray, size: Sequence[int]) -> None:
    """BOP's ``camera.json`` (``fx fy cx cy width height depth_scale``)."""
    _dump(
        path,
        {
            "cx": float(K[0, 2]),
            "cy": float(K[1, 2]),
            "depth_scale": 1.0,
            "fx": float(K[0, 0]),
            "fy": float(K[1, 1]),
            "height": int(size[1]),
            "width": int(size[0]),
        },
    )


def write_image(scene_dir: Path, image_id: int, color: np.ndarray, depth_mm: np.ndarray) -> None:
    """``rgb/<id>.png`` and ``depth/<id>.png`` (uint16 millimetres)."""
    write_png(scene_dir / "rgb" / f"{image_id:06d}.png", color)
    write_png(scene_dir / "depth" / f"{image_id:06d}.png", depth_mm)


def write_masks(scene_dir: Path, image_id: int, masks: Sequence[np.ndarray], visible: Sequence[np.ndarray]) -> None:
    """``mask/<image>_<instance>.png`` (the silhouette) and ``mask_visib/`` (its visible part), 0 or 255."""
    for gt_id, (m, v) in enumerate(zip(masks, visible)):
        name = f"{image_id:06d}_{gt_id:06d}.png"
        write_png(scene_dir / "mask" / name, np.where(m, 255, 0).astype(np.uint8))
        write_png(scene_dir / "mask_visib" / name, np.where(v, 255, 0).astype(np.uint8))


def gt_entry(obj_id: int, T_cam_obj: np.ndarray) -> dict:
    """One ``scene_gt.json`` instance: ``cam_R_m2c`` row-major, ``cam_t_m2c`` millimetres."""
    return {
        "cam_R_m2c": [float(v) for v in T_cam_obj[:3, :3].ravel()],
        "cam_t_m2c": [float(v) * MM for v in T_cam_obj[:3, 3]],
        "obj_id": int(obj_id),
    }


def write_scene_files(
    scene_dir: Path,
    cameras: Mapping[int, np.ndarray],
    gts: Mapping[int, List[dict]],
    infos: Mapping[int, List[dict]],
) -> None:
    """``scene_camera.json`` (``cam_K``, ``depth_scale``), ``scene_gt.json`` and ``scene_gt_info.json``."""
    camera = {}
    for image_id, K in sorted(cameras.items()):
        camera[str(image_id)] = {"cam_K": [float(v) for v in np.asarray(K).ravel()], "depth_scale": 1.0}
    _dump(scene_dir / "scene_camera.json", camera)
    _dump(scene_dir / "scene_gt.json", {str(k): v for k, v in sorted(gts.items())})
    _dump(scene_dir / "scene_gt_info.json", {str(k): v for k, v in sorted(infos.items())})
