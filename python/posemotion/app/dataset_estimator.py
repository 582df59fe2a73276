"""The estimator ``posemotion evaluate`` runs: templates trained (and cached) for a data set."""

from __future__ import annotations

import math
import os
from typing import Optional

from ..evaluation.datasets import BearingFrame
from ..io.mesh import Mesh
from ..linemod import Detector
from ..pose import PoseEstimator
from ..render import sample_views
from ..training import train_object
from . import bearing
from .detector_cache import cached_detector

__all__ = ["dataset_estimator", "DEFAULT_RADII", "DEFAULT_INPLANE", "DEFAULT_ELEVATION"]

#: Training distances (metres) of a BOP scene's templates: LINEMOD matches at one scale,
#: within about +-12 % of it, so three distances cover a camera 0.6-1.3 m away (LM-O's test
#: views lie at 0.35-1.5 m, most of them at 0.65-1.3 m).
DEFAULT_RADII = (0.7, 0.9, 1.15)
#: In-plane angles (degrees about the optical axis): a hand-held or arm-mounted camera is
#: rolled by up to about 50 degrees against the template's upright (95 % of LM-O's test
#: views); the roll estimate covers the residual between neighbouring angles.
DEFAULT_INPLANE = (-45.0, -30.0, -15.0, 0.0, 15.0, 30.0, 45.0)
#: View elevations (degrees): a camera above the table, down to slightly below the object's
#: base plane (LM-O: -14 to 89 degrees).
DEFAULT_ELEVATION = (-15.0, 90.0)


def dataset_estimator(
    dataset,
    templates: int = 4200,
    radius=DEFAULT_RADII,
    objects=None,
    cache_dir: Optional[os.PathLike] = None,
    progress: Optional[bool] = None,
    edge_refine: int = 0,
    threshold: float = 80.0,
    inplane=DEFAULT_INPLANE,
    elevation=DEFAULT_ELEVATION,
    **overrides,
):
    """``estimate(color, depth, K, targets=None)`` returning ``{"obj_id", "T_cam_obj", "score"}``
    dicts; ``targets={obj_id: count}`` runs the estimator's known-instances mode.

    The bundled bearing frame uses the bearing recipe. A BOP scene gets ``templates``
    template sets per object: Fibonacci views over the ``elevation`` band (degrees,
    ``(min, max)``; ``(-90, 90)`` for objects seen from every side), split evenly over the
    distances ``radius`` (metres, one or several: LINEMOD matches at one scale) and the
    in-plane angles ``inplane`` (degrees about the optical axis, ``sample_views``'
    convention; the roll estimate covers the residual between neighbouring angles),
    trained with the scene's camera and cached. The defaults (``DEFAULT_RADII``,
    ``DEFAULT_INPLANE``, ``DEFAULT_ELEVATION``: 200 views x 3 distances x 7 rolls) are for
    a camera looking down at a table from 0.6-1.3 m; colour gradients, and depth normals as well
    when the data set has depth images. ``edge_refine``: the estimator's dense edge
    search on the best k hypotheses; ``threshold``: its LINEMOD similarity threshold
    (percent); further keywords override other fields of its ``EstimatorSettings``. The
    estimator pickles (with its detector), so ``evaluate(..., workers=N)`` ships it to each
    Dask worker once."""
    if isinstance(dataset, BearingFrame):
        return _BearingEstimator(bearing.bearing_estimator(cache_dir=cache_dir), dataset.obj_id)
    if isinstance(templates, bool) or int(templates) != templates or templates < 1:
        raise ValueError(f"templates: expected a positive number of template sets per object, got {templates!r}")
    if isinstance(edge_refine, bool) or int(edge_refine) != edge_refine or edge_refine < 0:
        raise ValueError(f"edge_refine: expected a number of hypotheses >= 0, got {edge_refine!r}")
    first = next(iter(dataset), None)
    if first is None:
        raise ValueError("dataset: no frame")
    K = first.K
    H, W = first.color.shape[:2]
    ids = list(objects) if objects else list(dataset.objects)
    radii = [float(r) for r in (radius if isinstance(radius, (list, tuple)) else [radius])]
    angles = [float(a) for a in (inplane if isinstance(inplane, (list, tuple)) else [inplane])]
    if not angles or not all(math.isfinite(a) for a in angles):
        raise ValueError(f"inplane: expected in-plane angles in degrees, got {inplane!r}")
    if not radii or not all(r > 0 and math.isfinite(r) for r in radii):
        raise ValueError(f"radius: expected positive distances in metres, got {radius!r}")
    try:
        lo, hi = (float(e) for e in elevation)
    except (TypeError, ValueError):
        raise ValueError(f"elevation: expected (min_deg, max_deg), got {elevation!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and -90.0 <= lo < hi <= 90.0):
        raise ValueError(f"elevation: expected -90 <= min < max <= 90 degrees, got {elevation!r}")
    modalities = ("color_gradient",) if first.depth is None else ("color_gradient", "depth_normal")
    settings = {
        "version": 1,
        "modalities": list(modalities),
        "templates": int(templates),
        "radius": radii,
        "inplane": angles,
        "size": [W, H],
        "elevation": [lo, hi],
        "objects": [int(o) for o in ids],
    }
    meshes = {f"obj_{int(o):06d}": Mesh.load(dataset.model_path(o), scale=0.001) for o in ids}

    def train() -> Detector:
        n = max(1, int(templates) // (len(radii) * len(angles)))
        views = sample_views(n=n, radius=radii, elevation=(lo, hi), inplane=angles)
        det = Detector(modalities=modalities, num_threads=2)
        for name, mesh in meshes.items():
            train_object(det, mesh, name, K, (W, H), views, progress=progress)
        return det

    det = cached_detector("bop", settings, K, [dataset.model_path(o) for o in ids], train, cache_dir)
    det.num_threads = 2
    est = PoseEstimator(
        det, meshes, threshold=float(threshold), max_matches=100, edge_refine=int(edge_refine), **overrides
    )
    return _BopEstimator(est)


class _BearingEstimator:
    """The bearing recipe's estimator as ``estimate(color, depth, K, targets=None)`` dicts."""

    def __init__(self, estimator: PoseEstimator, obj_id: int):
        self.estimator = estimator
        self.obj_id = obj_id

    def __call__(self, color, depth, K, targets=None):
        known = None if targets is None else {"bearing": int(targets[self.obj_id])}
        return [
            {"obj_id": self.obj_id, "T_cam_obj": h.T_cam_obj, "score": h.score}
            for h in self.estimator.estimate(color, depth, K, refine=depth is not None, targets=known)
        ]


class _BopEstimator:
    """A BOP scene's estimator (classes ``obj_XXXXXX``) as ``estimate(color, depth, K,
    targets=None)`` dicts; it pickles with its detector, to be shipped to Dask workers."""

    def __init__(self, estimator: PoseEstimator):
        self.estimator = estimator

    def __call__(self, color, depth, K, targets=None):
        known = None if targets is None else {f"obj_{int(o):06d}": int(n) for o, n in targets.items()}
        return [
            {"obj_id": int(h.class_id[4:]), "T_cam_obj": h.T_cam_obj, "score": h.score}
            for h in self.estimator.estimate(color, depth, K, refine=depth is not None, targets=known)
        ]
