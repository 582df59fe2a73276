"""A Kinect-like noise model for rendered RGB-D frames (depth: Nguyen et al. 2012).

Used by the experiments (:mod:`posemotion.experiments`, re-exported there) and by the
scene generator (:func:`posemotion.evaluation.datasets.synthesize_scenes`)."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

__all__ = ["NoiseModel"]


@dataclass(frozen=True)
class NoiseModel:
    """Kinect-like noise for rendered RGB-D frames.

    Depth (metres in, uint16 millimetres out): axial Gaussian noise of standard deviation
    ``sigma_z(z) = depth_sigma_base + depth_sigma_quad * (z - depth_sigma_ref)^2`` (Nguyen,
    Izadi and Lovell, "Modeling Kinect sensor noise for improved 3D reconstruction and
    tracking", 3DIMPVT 2012: 0.0012 + 0.0019 (z - 0.4)^2 m for surfaces at 10-60 degrees to
    the ray; lateral noise is left out), then rounded to whole millimetres (the Kinect's
    output unit). Pixels next to a depth edge (a 4-neighbour more than ``edge_jump`` metres
    nearer or farther, or without depth) read 0 with probability ``edge_dropout``: the
    structured-light sensor loses depth at occluding contours.

    Given the frame's colour (``depth(..., color=...)``), pixels also lose their depth with
    probability ``dark_dropout`` where the colour's mean intensity is below
    ``dark_threshold`` and with probability ``specular_dropout`` where its brightest channel
    is at least ``specular_threshold`` (digital numbers 0-255): the projected infrared
    pattern is absorbed by dark surfaces and reflected away by shiny ones. The visible
    colour is a proxy for the surface's infrared reflectance, a documented simplification;
    without a colour image these holes are not made.

    Colour (uint8 RGB): the whole frame is scaled by a gain drawn from N(``gain``, ``gain_sigma``)
    (the illumination changes of the report's section 3.5.2, one draw per frame), then every
    channel of every pixel gets Gaussian sensor noise of ``color_sigma`` digital numbers, and
    the result is rounded and clipped to [0, 255].
    """

    depth_sigma_base: float = 0.0012
    depth_sigma_quad: float = 0.0019
    depth_sigma_ref: float = 0.4
    edge_jump: float = 0.02
    edge_dropout: float = 0.5
    color_sigma: float = 2.5
    gain_sigma: float = 0.05
    gain: float = 1.0
    dark_threshold: float = 25.0
    dark_dropout: float = 0.5
    specular_threshold: float = 250.0
    specular_dropout: float = 0.5

    def __post_init__(self):
        for name in (
            "depth_sigma_base",
            "depth_sigma_quad",
            "depth_sigma_ref",
            "edge_jump",
            "edge_dropout",
            "color_sigma",
            "gain_sigma",
            "gain",
            "dark_threshold",
            "dark_dropout",
            "specular_threshold",
            "specular_dropout",
        ):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v) or v < 0:
                raise ValueError(f"{name}: expected a finite non-negative number, got {v!r}")
        for name in ("edge_dropout", "dark_dropout", "specular_dropout"):
            if getattr(self, name) > 1:
                raise ValueError(f"{name}: is a probability, got {getattr(self, name)!r}")

    def sigma_z(self, z) -> np.ndarray:
        """Axial depth noise (metres) at depth ``z`` (metres)."""
        z = np.asarray(z, dtype=np.float64)
        return self.depth_sigma_base + self.depth_sigma_quad * (z - self.depth_sigma_ref) ** 2

    def edge_pixels(self, depth: np.ndarray) -> np.ndarray:
        """Boolean mask of pixels with depth that touch a depth edge (see the class doc)."""
        d = np.asarray(depth, dtype=np.float32)
        valid = d > 0
        edge = np.zeros(d.shape, dtype=bool)
        for axis in (0, 1):
            a = np.take(d, range(0, d.shape[axis] - 1), axis=axis)
            b = np.take(d, range(1, d.shape[axis]), axis=axis)
            jump = (np.abs(a - b) > self.edge_jump) | (a <= 0) | (b <= 0)
            lo = [slice(None)] * 2
            hi = [slice(None)] * 2
            lo[axis] = slice(0, d.shape[axis] - 1)
            hi[axis] = slice(1, d.shape[axis])
            edge[tuple(lo)] |= jump
            edge[tuple(hi)] |= jump
        return edge & valid

    def reflectance_holes(self, color: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """(dark, specular): boolean masks of the pixels of an HxWx3 uint8 image that may
        lose their depth to a dark or a near-saturated colour (see the class doc)."""
        c = np.asarray(color)
        if c.ndim != 3 or c.shape[2] != 3 or c.dtype != np.uint8:
            raise ValueError(f"color: expected an HxWx3 uint8 array, got {c.dtype} {c.shape}")
        dark = c.astype(np.float32).mean(axis=2) < self.dark_threshold
        specular = c.max(axis=2) >= self.specular_threshold
        return dark, specular

    def depth(
        self, depth_m: np.ndarray, n: int, rng: np.random.Generator, color: Optional[np.ndarray] = None
    ) -> np.ndarray:
        """``n`` noisy copies (n, H, W) uint16 mm of a clean depth image in metres (0 = none);
        with ``color`` (HxWx3 uint8, the frame's colour) also the dark and specular holes."""
        d = np.asarray(depth_m, dtype=np.float32)
        if d.ndim != 2:
            raise ValueError(f"depth_m: expected an HxW array, got shape {d.shape}")
        if color is not None and np.shape(color)[:2] != d.shape:
            raise ValueError(f"color: expected the depth's size {d.shape}, got shape {np.shape(color)}")
        valid = d > 0
        sigma = self.sigma_z(d).astype(np.float32)
        noisy = d[None] + rng.standard_normal((n,) + d.shape, dtype=np.float32) * sigma[None]
        mm = np.rint(noisy * 1000.0)
        mm = np.where(valid[None] & (mm > 0), np.minimum(mm, 65535), 0).astype(np.uint16)
        if self.edge_dropout > 0:
            edge = self.edge_pixels(d)
            drop = edge[None] & (rng.random((n,) + d.shape, dtype=np.float32) < self.edge_dropout)
            mm[drop] = 0
        if color is not None:
            dark, specular = self.reflectance_holes(color)
            for where, p in ((dark, self.dark_dropout), (specular, self.specular_dropout)):
                if p > 0 and where.any():
                    mm[where[None] & (rng.random((n,) + d.shape, dtype=np.float32) < p)] = 0
        return mm

    def color(self, color: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
        """``n`` noisy copies (n, H, W, 3) uint8 of an RGB image."""
        c = np.asarray(color)
        if c.ndim != 3 or c.shape[2] != 3 or c.dtype != np.uint8:
            raise ValueError(f"color: expected an HxWx3 uint8 array, got {c.dtype} {c.shape}")
        gain = np.maximum(0.0, self.gain + self.gain_sigma * rng.standard_normal(n)).astype(np.float32)
        out = c.astype(np.float32)[None] * gain[:, None, None, None]
        out += self.color_sigma * rng.standard_normal(out.shape, dtype=np.float32)
        return np.clip(np.rint(out), 0, 255).astype(np.uint8)
