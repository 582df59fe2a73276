"""posemotion.render.sensor_noise: the holes on dark and near-saturated pixels (the axial
noise and the edge dropout are checked in tests/python/experiments)."""

from __future__ import annotations

import numpy as np
import pytest

import posemotion as pm
from posemotion.render import NoiseModel, sensor_noise


def test_the_experiments_use_the_same_class():
    assert pm.experiments.NoiseModel is NoiseModel
    assert sensor_noise.NoiseModel is NoiseModel


def test_dark_and_specular_pixels_lose_depth_at_the_documented_rates():
    noise = NoiseModel(edge_dropout=0.0, dark_dropout=0.3, specular_dropout=0.7)
    color = np.full((40, 60, 3), 128, np.uint8)
    color[:, :20] = 10  # dark: mean intensity below dark_threshold (25)
    color[:, 40:, 1] = 255  # specular: one channel saturated
    out = noise.depth(np.full((40, 60), 1.0, np.float32), 100, np.random.default_rng(4), color=color)
    holes = (out == 0).mean(axis=0)
    assert holes[:, :20].mean() == pytest.approx(0.3, abs=0.02)
    assert holes[:, 20:40].max() == 0.0
    assert holes[:, 40:].mean() == pytest.approx(0.7, abs=0.02)


def test_without_colour_the_depth_noise_draws_the_same_numbers():
    noise = NoiseModel()
    d = np.full((30, 30), 0.8, np.float32)
    d[10:20, 10:20] = 0.6
    a = noise.depth(d, 3, np.random.default_rng(5))
    b = noise.depth(d, 3, np.random.default_rng(5), color=np.full((30, 30, 3), 128, np.uint8))
    assert np.array_equal(a, b)  # mid-grey colour: no hole, and no random draws for them


def test_bad_hole_parameters_and_colour_shapes_raise():
    with pytest.raises(ValueError, match="dark_dropout"):
        NoiseModel(dark_dropout=1.5)
    with pytest.raises(ValueError, match="specular_threshold"):
        NoiseModel(specular_threshold=-1.0)
    with pytest.raises(ValueError, match="color"):
        NoiseModel().depth(np.ones((4, 4), np.float32), 1, np.random.default_rng(), color=np.zeros((4, 5, 3), np.uint8))
