"""Similarity curves: mean and spread of LINEMOD's similarity with each registered template
set over a swept quantity (turntable angle, distance, roll, gain), and their plot (the
report's figures 3.14-3.16)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Tuple

import numpy as np

from .detector_settings import DEFAULT_MODALITIES

__all__ = ["SimilarityCurve", "plot_similarity_curve"]


@dataclass
class SimilarityCurve:
    """Similarity (percent) of observed views with each registered template set.

    ``x``: the swept quantity (``x_label`` names it with its unit), ``registered``: its
    value for each registered set k. ``mean[k, i]``, ``std[k, i]``: mean and standard
    deviation over the noisy observations at ``x[i]``; ``samples[k, i, j]`` every value.
    ``recognised[i]``: index of the registered set with the highest mean similarity (the
    one LINEMOD would report); ``switch_x``: where it changes (midpoints between samples).
    For the turntable experiments ``angles_deg`` and ``switch_angles_deg`` name the same.
    """

    x: np.ndarray
    registered: np.ndarray
    mean: np.ndarray
    std: np.ndarray
    samples: np.ndarray
    x_label: str = "turntable angle [deg]"
    modalities: Tuple[str, ...] = DEFAULT_MODALITIES
    object_name: str = ""
    recognised: np.ndarray = field(init=False)
    switch_x: np.ndarray = field(init=False)

    def __post_init__(self):
        self.recognised = np.argmax(self.mean, axis=0)
        changes = np.nonzero(np.diff(self.recognised))[0]
        self.switch_x = 0.5 * (self.x[changes] + self.x[changes + 1])

    @property
    def angles_deg(self) -> np.ndarray:
        return self.x

    @property
    def switch_angles_deg(self) -> np.ndarray:
        return self.switch_x

    def at(self, x: float, k: int = 0) -> Tuple[float, float]:
        """(mean, std) of set ``k`` at the sample nearest ``x``."""
        i = int(np.argmin(np.abs(self.x - x)))
        return float(self.mean[k, i]), float(self.std[k, i])


def plot_similarity_curve(
    curve: SimilarityCurve, ax=None, *, sigmas: float = 2.0, labels=None, mark_switches: bool = True
):
    """Mean similarity of every registered set with ``sigmas`` standard deviations as error
    bars (the report's figures 3.14-3.16 show 2 sigma), the registered positions as dotted
    lines and the switches of the recognised set as shaded bands. Returns the axes."""
    import matplotlib.pyplot as plt

    if ax is None:
        ax = plt.gca()
    unit = curve.x_label[curve.x_label.find("[") :] if "[" in curve.x_label else ""
    for k in range(curve.mean.shape[0]):
        label = labels[k] if labels is not None else f"registered at {curve.registered[k]:g} {unit.strip('[]')}"
        line = ax.errorbar(
            curve.x, curve.mean[k], yerr=sigmas * curve.std[k], fmt="o-", ms=3, lw=1, capsize=2, label=label
        )
        ax.axvline(curve.registered[k], color=line[0].get_color(), ls=":", lw=1)
    if mark_switches:
        for s in curve.switch_x:
            ax.axvline(s, color="k", ls="--", lw=0.8)
        if len(curve.switch_x):
            ax.plot([], [], "k--", lw=0.8, label="recognised set switches")
    ax.set_xlabel(curve.x_label)
    ax.set_ylabel(f"similarity [%] (mean, ±{sigmas:g}σ)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return ax
