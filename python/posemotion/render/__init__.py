"""Rendering meshes and choosing the views to learn them from (C++: ``cpp/render``).

* :func:`render`, :func:`render_many`: depth, normals, colour and mask of a mesh at poses
  ``T_cam_obj`` (the template source of :mod:`posemotion.training`);
* :func:`sample_views`, :func:`views_for_accuracy`: camera poses over a view hemisphere;
* :class:`NoiseModel` (:mod:`~posemotion.render.sensor_noise`): Kinect-like depth and
  colour noise for rendered frames;
* :mod:`~posemotion.render.solid_angle`: the report's model linking the number of views
  to the orientation accuracy (eq. 3.10-3.25).
"""

from __future__ import annotations

from . import sensor_noise, solid_angle
from .renderer import RenderResult, render, render_many
from .sensor_noise import NoiseModel
from .views import ViewsInfo, look_at_origin, sample_views, view_directions, views_for_accuracy

__all__ = [
    "NoiseModel",
    "RenderResult",
    "ViewsInfo",
    "look_at_origin",
    "render",
    "render_many",
    "sample_views",
    "sensor_noise",
    "solid_angle",
    "view_directions",
    "views_for_accuracy",
]
