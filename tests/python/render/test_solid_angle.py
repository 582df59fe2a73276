"""The report's solid-angle accuracy model (eq. 3.19-3.25) and its use for view counts."""

import math

import numpy as np
import pytest

import posemotion as pm
from posemotion.render.solid_angle import SPHERE, accuracy_for_templates, templates_for_accuracy


def test_report_figure_at_1000_template_sets():
    e = accuracy_for_templates(1000)
    assert e == pytest.approx(math.acos(1 - 1 / 1000), rel=1e-12)
    assert round(e, 3) == 0.045  # eq. 3.25: "approximately 0.045 rad"
    assert round(math.degrees(e), 1) == 2.6
    assert templates_for_accuracy(e) == 1000
    assert templates_for_accuracy(np.float32(0.0447)) == templates_for_accuracy(float(np.float32(0.0447)))
    assert accuracy_for_templates(np.int64(1000)) == e


def test_round_trip_and_minimality():
    for n in list(range(1, 200)) + [999, 1000, 1001, 5000, 123457]:
        e = accuracy_for_templates(n)
        assert templates_for_accuracy(e) == n
        assert accuracy_for_templates(n + 1) < e
    for e in np.linspace(0.005, 1.5, 97):
        n = templates_for_accuracy(float(e))
        assert accuracy_for_templates(n) <= e * (1 + 1e-9)
        assert n == 1 or accuracy_for_templates(n - 1) > e


def test_eq_3_21_uses_the_full_apex_angle():
    # eq. 3.21 with theta = 2 theta_error: N = ceil(1 / (1 - cos(theta / 2))).
    theta = 0.09
    assert templates_for_accuracy(theta / 2) == math.ceil(1 / (1 - math.cos(theta / 2)))


def test_solid_angle_generalisation():
    assert templates_for_accuracy(0.05, solid_angle=SPHERE) in (
        2 * templates_for_accuracy(0.05),
        2 * templates_for_accuracy(0.05) - 1,
    )
    assert accuracy_for_templates(1, solid_angle=SPHERE) == pytest.approx(math.pi)
    assert accuracy_for_templates(1) == pytest.approx(math.pi / 2)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: templates_for_accuracy(0.0), "theta_error"),
        (lambda: templates_for_accuracy(float("nan")), "theta_error"),
        (lambda: templates_for_accuracy(-1.0), "theta_error"),
        (lambda: templates_for_accuracy("0.1"), "theta_error"),
        (lambda: accuracy_for_templates(0), "n:"),
        (lambda: accuracy_for_templates(2.5), "n:"),
        (lambda: accuracy_for_templates(float("inf")), "n:"),
        (lambda: accuracy_for_templates("10"), "n:"),
        (lambda: accuracy_for_templates(10, solid_angle=-1.0), "solid_angle"),
    ],
)
def test_bad_arguments(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_views_for_accuracy_counts_and_measured_coverage():
    e = accuracy_for_templates(1000)
    poses, info = pm.views_for_accuracy(e, radius=0.5, return_info=True)
    assert poses.shape == (1000, 4, 4)
    assert len(info.directions) == 1000
    # a band half as large (in solid angle) needs half as many views
    band_hi = math.degrees(math.asin(0.5))
    assert len(pm.views_for_accuracy(e, elevation=(0.0, band_hi))) == 500
    # Measured: the nearest-template angle over random hemisphere directions.
    rng = np.random.default_rng(0)
    q = rng.normal(size=(3000, 3))
    q[:, 2] = np.abs(q[:, 2])
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    nearest = np.arccos(np.clip((q @ info.directions.T).max(axis=1), -1, 1))
    assert nearest.mean() < e  # typical error is within the model's bound
    assert 1.0 * e < nearest.max() < 1.8 * e  # the worst gap exceeds it (caps don't tile)
