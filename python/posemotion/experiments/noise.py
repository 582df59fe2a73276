"""The experiments' Kinect-like noise model: :class:`posemotion.render.sensor_noise.NoiseModel`
(the same class, which the scene generator of :mod:`posemotion.evaluation` uses too)."""

from __future__ import annotations

from ..render.sensor_noise import NoiseModel

__all__ = ["NoiseModel"]
