"""What pose estimation needs from a trained template set: its level-0 features, the
training pose ``T_cam_obj`` and camera, kept per template id."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict

import numpy as np

from .. import _core

__all__ = ["TemplateGeometry", "TemplateLibrary", "rotate_about", "template_geometry"]


@dataclass
class TemplateGeometry:
    """One template set's level-0 features, all in box coordinates."""

    view: _core.TemplateView
    T_cam_obj: np.ndarray
    grad_xy: np.ndarray  # (n, 2) colour-gradient features
    grad_angle: np.ndarray  # (n,) unquantised orientations, radians
    depth_xy: np.ndarray  # (m, 2) features (all modalities) with a training depth
    depth_mm: np.ndarray  # (m,) their training depth
    pivot: np.ndarray  # (2,) roll pivot: centroid of the features


def template_geometry(detector, template_id: int) -> TemplateGeometry:
    """Level-0 features, pose, K and box offset of a trained template set.

    ``offset`` in ``template_info`` is the top-left of the features' box in the training
    image, exactly what ``TemplateView.box_origin_px`` expects (a match at ``(x, y)`` means
    that corner was found at ``(x, y)``, and features sit at ``(x + f.x, y + f.y)``)."""
    info = detector.template_info(int(template_id))
    if info["T_cam_obj"] is None or info["K"] is None:
        raise ValueError(
            f"detector: template set {template_id} was trained without T_cam_obj or K "
            "(train it with posemotion.train_object or pass both to add_template)"
        )
    T = np.asarray(info["T_cam_obj"], dtype=np.float64)
    K = np.asarray(info["K"], dtype=np.float64)
    level0 = [t for t in info["templates"] if t["level"] == 0]
    grad = [t for t in level0 if t["modality"] == "color_gradient"]
    gx = np.concatenate([t["x"] for t in grad]) if grad else np.zeros(0, np.int32)
    gy = np.concatenate([t["y"] for t in grad]) if grad else np.zeros(0, np.int32)
    ga = np.concatenate([t["angle"] for t in grad]).astype(np.float64) if grad else np.zeros(0)
    ax = np.concatenate([t["x"] for t in level0])
    ay = np.concatenate([t["y"] for t in level0])
    ad = np.concatenate([t["depth_mm"] for t in level0]).astype(np.float64)
    keep = ad > 0
    pivot = np.array([ax.mean(), ay.mean()], dtype=np.float64)
    view = _core.TemplateView(T, K, np.asarray(info["offset"], dtype=np.float64))
    return TemplateGeometry(
        view,
        T,
        np.stack([gx, gy], 1).astype(np.float64),
        ga,
        np.stack([ax[keep], ay[keep]], 1).astype(np.float64),
        ad[keep],
        pivot,
    )


class TemplateLibrary:
    """:func:`template_geometry` of a detector's sets, read once per template id."""

    def __init__(self, detector):
        self.detector = detector
        self._cache: Dict[int, TemplateGeometry] = {}

    def __getitem__(self, template_id: int) -> TemplateGeometry:
        g = self._cache.get(template_id)
        if g is None:
            g = self._cache[template_id] = template_geometry(self.detector, template_id)
        return g


def rotate_about(xy: np.ndarray, pivot: np.ndarray, roll: float) -> np.ndarray:
    """Image points (N, 2) turned by ``roll`` radians about ``pivot`` (the in-plane roll of
    eq. 3.6-3.9 applied to feature positions)."""
    c, s = math.cos(roll), math.sin(roll)
    d = xy - pivot
    return pivot + np.stack([c * d[:, 0] - s * d[:, 1], s * d[:, 0] + c * d[:, 1]], 1)
