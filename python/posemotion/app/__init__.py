"""The applications built on the library: the ``posemotion`` command line, the demo on the
bundled bearing frame, its recipe, the estimator ``evaluate`` runs, and the figures."""

from __future__ import annotations

from . import bearing, cli, dataset_estimator, demo, plots

__all__ = ["bearing", "cli", "dataset_estimator", "demo", "plots"]
