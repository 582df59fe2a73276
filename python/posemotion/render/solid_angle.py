"""The report's solid-angle model of template orientation accuracy (section 3.4.2-3.4.3).

N template sets spread uniformly over a hemisphere (solid angle 2 pi) each own a
spherical cap of solid angle 2 pi / N (eq. 3.19). A cap of full apex angle theta has
solid angle 2 pi (1 - cos(theta / 2)) (eq. 3.18, r = 1), so
N = ceil(1 / (1 - cos(theta / 2))) (eq. 3.21) and theta = 2 arccos(1 - 1/N) (eq. 3.22).
An observed view matched to the nearest template is off by at most half the apex
angle, theta_error = theta / 2 = arccos(1 - 1/N) (eq. 3.23, 3.25): about 0.0447 rad
(2.56 degrees) at N = 1000.

Here everything is written in terms of the error e = theta / 2 (the cap's half apex
angle): N = ceil(1 / (1 - cos e)). The report's eq. 3.21 takes the full apex angle;
passing the error itself into it would double-count the half. A general solid angle
(a band of the hemisphere, the whole sphere) replaces 2 pi by Omega: N = Omega / (2 pi
(1 - cos e)).

Caveat: the model assumes caps that tile the sphere perfectly. On a Fibonacci spiral the
largest angle from a random direction to its nearest sample exceeds arccos(1 - 1/N) (the
tests bound the factor); the mean error is well below it.
"""

from __future__ import annotations

import math
import numbers

__all__ = ["HEMISPHERE", "SPHERE", "accuracy_for_templates", "templates_for_accuracy"]

HEMISPHERE = 2.0 * math.pi  # steradians (eq. 3.13)
SPHERE = 4.0 * math.pi

# Relative slack of the ceiling in eq. 3.21, so that an N computed from an exact
# accuracy round-trips despite rounding (1 / (1 - cos(arccos(1 - 1/N))) = N (1 +- 1e-13)).
_CEIL_SLACK = 1e-9


def _solid_angle(solid_angle: float) -> float:
    if isinstance(solid_angle, bool) or not isinstance(solid_angle, numbers.Real):
        raise ValueError(f"solid_angle: expected a number of steradians, got {solid_angle!r}")
    if not (0.0 < solid_angle <= SPHERE):
        raise ValueError(f"solid_angle: must lie in (0, 4 pi] steradians, got {solid_angle!r}")
    return float(solid_angle)


def templates_for_accuracy(theta_error: float, solid_angle: float = HEMISPHERE) -> int:
    """Number of template sets N whose caps have half apex angle ``theta_error`` (radians):
    N = ceil(Omega / (2 pi (1 - cos theta_error))), eq. 3.21 with theta = 2 theta_error.
    Over the hemisphere (the default) N = ceil(1 / (1 - cos theta_error))."""
    if isinstance(theta_error, bool) or not isinstance(theta_error, numbers.Real):
        raise ValueError(f"theta_error: expected an angle in radians, got {theta_error!r}")
    theta_error = float(theta_error)
    if not (0.0 < theta_error <= math.pi):
        raise ValueError(f"theta_error: must lie in (0, pi] radians, got {theta_error!r}")
    omega = _solid_angle(solid_angle)
    # 1 - cos e = 2 sin^2(e / 2), accurate for small angles.
    cap = 2.0 * math.pi * 2.0 * math.sin(0.5 * theta_error) ** 2
    return max(1, math.ceil(omega / cap * (1.0 - _CEIL_SLACK)))


def accuracy_for_templates(n: int, solid_angle: float = HEMISPHERE) -> float:
    """Largest orientation error theta_error (radians) with ``n`` template sets over
    ``solid_angle``: arccos(1 - Omega / (2 pi n)), eq. 3.25 (arccos(1 - 1/n) for the
    hemisphere: 0.0447 rad = 2.56 degrees at n = 1000)."""
    if isinstance(n, bool) or not isinstance(n, numbers.Real) or not math.isfinite(n) or int(n) != n or n < 1:
        raise ValueError(f"n: expected a positive integer number of template sets, got {n!r}")
    omega = _solid_angle(solid_angle)
    x = omega / (2.0 * math.pi * int(n))  # = 1 - cos e = 2 sin^2(e / 2)
    if x > 2.0:
        raise ValueError(f"n: {n} caps cannot cover {omega} sr (need n >= {omega / (4 * math.pi)})")
    return 2.0 * math.asin(math.sqrt(0.5 * x))
