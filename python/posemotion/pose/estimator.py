"""Pose estimation from LINEMOD matches (report section 3.4; Hinterstoisser et al., ACCV 2012).

``PoseEstimator(detector, meshes).estimate(color, depth=None, K=K)`` returns
:class:`PoseHypothesis` objects, best first. The estimator only orchestrates; each stage
is its own object:

1. **Orientation** (eq. 3.6-3.9): the matched template set's training pose composed with
   the residual in-plane roll theta_p, from the template's unquantised feature orientations
   against the scene's, with the box corner searched within a few pixels
   (``_core.align_corners_and_rolls``, section 3.4.3).
2. **Translation**: with depth, eq. 3.26 (:class:`~posemotion.pose.checks.HypothesisChecks`);
   without, the template's distance (LINEMOD matches at one scale), scaled by the
   focal-length ratio (``_core.pose_from_match``).
3. **Checks** (feature depth, colour) and the **score** (``checks``).
4. **Dense edge search** on the best ``edge_refine`` hypotheses (``edges``).
5. **3-D NMS**: hypotheses of one class closer than ``nms_radius`` x diameter are one object.
6. **Depth refinement** with ICP on the best ``max_refine`` (``refine``), then the
   **support plane** (``support_plane``) when enabled, and NMS again.

In the known-instances mode with depth the candidates are verified (``verify``) before and
after ICP. ICP runs in two grades: every screened seed gets a coarse refinement (one pass,
few points and iterations) and is verified, and only each class's best few are then refined
fully from there (``verify_fine``): the coarse grade is a third of the cost and ranks the
seeds about as well, and the full refinement starting from its result ends closer than
from the seed. With ``verify_flips`` each class's best are also tried turned by half a turn
about each axis of the model frame (``_flips``): a view and its back view often have
mirrored, nearly identical silhouettes (a can, a driller or a duck seen from the front or
from behind), which LINEMOD's similarity cannot tell apart and ICP cannot turn into each
other, while the verification's depth and silhouette can.
"""

from __future__ import annotations

import dataclasses
import logging
import numbers
import os
import time
from concurrent.futures import ThreadPoolExecutor
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .. import _core
from ..geometry import rodrigues, validate_intrinsics
from ..io.mesh import Mesh
from .checks import HypothesisChecks
from .edges import EdgeSearch
from .hypothesis import PoseHypothesis
from .refine import DepthRefinement
from .scene import Scene
from .settings import EstimatorSettings
from .support_plane import SupportPlaneRefinement
from .templates import TemplateGeometry, TemplateLibrary
from .verify import Verification

__all__ = ["PoseEstimator"]

log = logging.getLogger(__name__)

#: Fixed-point iterations of the roll estimate and the corner search radius (pixels).
ROLL_ITERATIONS = 6
ALIGN_RADIUS_PX = 3
#: The half turns of ``verify_flips``: about the model frame's x, y and z axes. The best
#: turn of a hypothesis is refined fully only when, refined coarsely, it scores at least
#: ``FLIP_PROMISE`` of its parent (measured on the generated benchmark: about a third fall
#: short, and one of the 41 turns that beat their parent after the full refinement).
FLIP_AXES = np.eye(3)
FLIP_PROMISE = 0.5


def _check_inputs(detector, meshes) -> Dict[str, Mesh]:
    if not hasattr(detector, "match") or not hasattr(detector, "template_info"):
        raise ValueError(f"detector: expected a posemotion.linemod.Detector, got {type(detector).__name__}")
    if not isinstance(meshes, Mapping) or not meshes:
        raise ValueError("meshes: expected a non-empty {class_id: Mesh} mapping")
    for cid, m in meshes.items():
        if not isinstance(m, Mesh):
            raise ValueError(f"meshes: entry {cid!r} is {type(m).__name__}, not a posemotion.Mesh")
    missing = [c for c in detector.class_ids if c not in meshes]
    if missing:
        raise ValueError(f"meshes: no mesh for the detector's classes {missing}")
    return dict(meshes)


class PoseEstimator:
    """6-DoF poses of the detector's classes in a frame (module doc).

    ``detector``: a trained :class:`posemotion.linemod.Detector` whose template sets carry
    ``T_cam_obj`` and ``K`` (as :func:`posemotion.train_object` makes them); ``meshes``:
    ``{class_id: Mesh}`` in metres. ``settings`` (an :class:`EstimatorSettings`) and keyword
    overrides of its fields choose what each stage does.
    """

    def __init__(self, detector, meshes: Mapping[str, Mesh], settings: Optional[EstimatorSettings] = None, **overrides):
        self.meshes = _check_inputs(detector, meshes)
        self.detector = detector
        self.settings = dataclasses.replace(settings or EstimatorSettings(), **overrides)
        unknown = [c for c in self.settings.rest_axes if c not in self.meshes]
        if unknown:
            raise ValueError(f"rest_axes: {unknown[0]!r} is not one of the meshes' classes")
        self.templates = TemplateLibrary(detector)
        self.checks = HypothesisChecks(self.meshes, self.settings)
        self.edges = EdgeSearch(self.meshes)
        self.depth_refinement = DepthRefinement(self.meshes, self.checks)
        self.support = SupportPlaneRefinement(self.meshes, self.checks, self.edges, self.depth_refinement)
        self.verification = Verification(self.checks)

    def __reduce__(self):
        # Pickled as what it is built from (the detector pickles its template sets, a mesh its
        # arrays), e.g. to ship it to Dask workers once; the stages and their caches are made anew.
        return (PoseEstimator, (self.detector, self.meshes, self.settings))

    # -- one frame ----------------------------------------------------------------------
    def estimate(
        self,
        color: np.ndarray,
        depth: Optional[np.ndarray] = None,
        K=None,
        *,
        refine: bool = True,
        class_ids: Optional[Sequence[str]] = None,
        threshold: Optional[float] = None,
        targets: Optional[Mapping[str, int]] = None,
    ) -> List[PoseHypothesis]:
        """Pose hypotheses in one frame, best first (module doc). ``refine`` runs the depth
        refinement on the best ``max_refine`` hypotheses when ``depth`` is given.

        ``targets={class_id: n}`` is the known-instances mode (BOP's task since 2019): only
        the listed classes are searched, each keeps its own candidates (a strong match of one
        class cannot crowd out another), and at most ``n`` hypotheses of each are returned.
        With ``depth``, matches down to ``verify_threshold`` (or ``threshold`` if lower) are
        taken unless ``threshold`` is given here, and each class's best
        ``n + verify_candidates`` seeds are screened by the occlusion-aware verification
        (:mod:`.verify`);
        the best ``n + verify_refine`` of them are refined coarsely with ICP and verified
        again, the best ``n + verify_fine`` of those refined fully and verified, with
        ``verify_flips`` the best ``n`` also turned half a turn about the model's axes
        (module doc), before the best ``n`` are kept."""
        t0 = time.perf_counter()
        scene = Scene(color, depth, K)
        wanted = self._targets(targets, class_ids)
        k = self.settings.edge_refine
        verify = refine and scene.depth is not None and wanted is not None and self.settings.max_refine > 0
        extra = self.settings.verify_candidates if verify else 0
        hyps = self._stages(scene, (k,), class_ids, threshold, wanted, extra, verify)[k]
        t1 = time.perf_counter()
        if verify and wanted is not None:
            screened = {c: n + self.settings.verify_refine for c, n in wanted.items()}
            hyps = self._keep(self._screened(hyps, scene), screened)
        if refine and scene.depth is not None:
            if verify and wanted is not None:
                hyps = self._refine_verified(hyps, scene, wanted)
            else:
                self._refine_all(hyps[: self.settings.max_refine], scene, None)
            hyps = self.suppress(hyps)
            if verify and wanted is not None and self.settings.verify_flips:
                hyps = self.suppress(hyps + self._flips(self._keep(hyps, wanted), scene))
            hyps = self._keep(hyps, wanted)
        if log.isEnabledFor(logging.DEBUG):
            log.debug(
                "estimate: %d hypotheses; matching + alignment %.1f ms, refinement %.1f ms",
                len(hyps),
                1e3 * (t1 - t0),
                1e3 * (time.perf_counter() - t1),
            )
        return hyps

    def estimate_stages(
        self,
        color: np.ndarray,
        depth: Optional[np.ndarray] = None,
        K=None,
        *,
        edge_refine: Sequence[int] = (0,),
        class_ids: Optional[Sequence[str]] = None,
        threshold: Optional[float] = None,
        targets: Optional[Mapping[str, int]] = None,
    ) -> Dict[int, List[PoseHypothesis]]:
        """Hypotheses before depth refinement for several ``edge_refine`` settings from one
        LINEMOD match and one corner + roll search per match: {k: list, best first}, each as
        ``estimate(..., refine=False)`` with ``edge_refine=k`` gives."""
        wanted = self._targets(targets, class_ids)
        return self._stages(Scene(color, depth, K), edge_refine, class_ids, threshold, wanted)

    def _targets(self, targets, class_ids) -> Optional[Dict[str, int]]:
        """``targets`` checked against the detector's classes: {class_id: n >= 1} or None."""
        if targets is None:
            return None
        if class_ids is not None:
            raise ValueError("targets and class_ids: give one of them (targets names the classes)")
        if not isinstance(targets, Mapping) or not targets:
            raise ValueError(f"targets: expected a non-empty {{class_id: count}} mapping, got {targets!r}")
        known = set(self.detector.class_ids)
        out: Dict[str, int] = {}
        for cid, n in targets.items():
            if cid not in known:
                raise ValueError(f"targets: class {cid!r} has no templates (known: {sorted(known)})")
            if isinstance(n, bool) or not isinstance(n, numbers.Integral) or int(n) < 1:
                raise ValueError(f"targets[{cid!r}]: expected a count >= 1, got {n!r}")
            out[str(cid)] = int(n)
        return out

    def _screened(self, hyps: List[PoseHypothesis], scene: Scene) -> List[PoseHypothesis]:
        """``hyps`` re-scored by the verification with the screening tolerance, best first
        (each class's candidates for ICP)."""
        self.verification.rescore_all(hyps, scene, self.settings.verify_screen_tolerance)
        return sorted(hyps, key=lambda h: -h.score)

    def _flipped(self, hyps: List[PoseHypothesis]) -> List[PoseHypothesis]:
        """Each of ``hyps`` turned by half a turn about each of ``FLIP_AXES`` through the
        centre of its model's bounding box; each keeps its parent's similarity."""
        out = []
        for h in hyps:
            lo, hi = self.meshes[h.class_id].bounds
            centre = 0.5 * (lo + hi)
            for axis in FLIP_AXES:
                F = np.eye(4)
                F[:3, :3] = rodrigues(axis, np.pi)
                F[:3, 3] = centre - F[:3, :3] @ centre
                g = h.copy()
                g.T_cam_obj = h.T_cam_obj @ F
                out.append(g)
        return out

    def _refine_all(
        self,
        hyps: Sequence[PoseHypothesis],
        scene: Scene,
        turn: Optional[float],
        support: bool = True,
        coarse: bool = False,
    ) -> None:
        """Depth refinement of each of ``hyps`` in place (ICP turns up to ``turn`` degrees;
        each class's in one C++ call on the detector's matcher threads), then the support
        plane when enabled and ``support`` (the hypotheses spread over as many Python
        threads: its renders and ICP release the GIL). The results do not depend on the
        thread count."""
        if not hyps:
            return
        threads = int(getattr(self.detector, "num_threads", 1) or 0) or (os.cpu_count() or 1)
        self.depth_refinement.refine_all(hyps, scene, turn, threads, coarse=coarse)
        if not (support and self.settings.support_plane):
            return
        scene.doubled  # noqa: B018 -- computed once here, not by every thread
        with ThreadPoolExecutor(max_workers=max(1, min(len(hyps), threads))) as pool:
            list(pool.map(lambda h: self.support.refine(h, scene), hyps))

    def _refine_verified(
        self, hyps: List[PoseHypothesis], scene: Scene, wanted: Mapping[str, int]
    ) -> List[PoseHypothesis]:
        """The screened seeds ``hyps`` refined coarsely and verified, then each class's best
        ``n + verify_fine`` of them refined fully from there and verified again: those, best
        first (the coarse refinement only ranks)."""
        turn = self.settings.verify_max_icp_rotation_deg
        self._refine_all(hyps, scene, turn, support=False, coarse=True)
        ranked = sorted(self.verification.rescore_all(hyps, scene), key=lambda h: -h.score)
        best = self._keep(ranked, {c: n + self.settings.verify_fine for c, n in wanted.items()})
        self._refine_all(best, scene, turn)
        return sorted(self.verification.rescore_all(best, scene), key=lambda h: -h.score)

    def _flips(self, hyps: List[PoseHypothesis], scene: Scene) -> List[PoseHypothesis]:
        """Each of ``hyps`` turned half a turn about each model axis (``_flipped``), refined
        coarsely and verified; the best of each one's turns, when it scores at least
        ``FLIP_PROMISE`` of its parent, refined fully and verified again: those."""
        turn = self.settings.verify_max_icp_rotation_deg
        flips = self._flipped(hyps)
        self._refine_all(flips, scene, turn, support=False, coarse=True)
        self.verification.rescore_all(flips, scene)
        k = len(FLIP_AXES)
        best = [max(flips[i * k : (i + 1) * k], key=lambda g: g.score) for i in range(len(hyps))]
        promising = [g for g, h in zip(best, hyps) if g.score >= FLIP_PROMISE * h.score]
        self._refine_all(promising, scene, turn, support=False)
        return self.verification.rescore_all(promising, scene)

    @staticmethod
    def _keep(hyps: List[PoseHypothesis], wanted: Optional[Mapping[str, int]]) -> List[PoseHypothesis]:
        """At most ``wanted[c]`` hypotheses of each class c, order kept (all when None)."""
        if wanted is None:
            return hyps
        taken: Dict[str, int] = {}
        out = []
        for h in hyps:
            if taken.get(h.class_id, 0) < wanted[h.class_id]:
                taken[h.class_id] = taken.get(h.class_id, 0) + 1
                out.append(h)
        return out

    def _stages(
        self,
        scene: Scene,
        edge_refine: Sequence[int],
        class_ids,
        threshold,
        wanted: Optional[Mapping[str, int]] = None,
        extra: int = 0,
        verify: bool = False,
    ) -> Dict[int, List[PoseHypothesis]]:
        """Steps 1-5 for the frame; with ``wanted``, per class, keeping ``n + extra`` of each
        (``verify``: the best seeds without NMS, which the depth verification then does, from
        matches down to the lower of ``threshold`` and ``verify_threshold``)."""
        s = self.settings
        default = min(s.threshold, s.verify_threshold) if verify else s.threshold
        thr = default if threshold is None else float(threshold)
        match_depth = scene.depth if "depth_normal" in self.detector.modalities else None
        searched = list(wanted) if wanted is not None else (list(class_ids) if class_ids else None)
        matches = self.detector.match(
            scene.color,
            depth=match_depth,
            K=scene.K if match_depth is not None else None,
            threshold=thr,
            class_ids=searched,
        )
        if wanted is None:
            return self._stages_of(matches, scene, edge_refine)
        # known instances: every class goes through the stages with its own matches
        by_class: Dict[str, list] = {c: [] for c in wanted}
        for m in matches:
            by_class[m.class_id].append(m)
        out: Dict[int, List[PoseHypothesis]] = {int(k): [] for k in edge_refine}
        for cid, ms in by_class.items():
            keep = wanted[cid] + extra
            for k, hyps in self._stages_of(ms, scene, edge_refine, minimum=keep, diverse=verify).items():
                out[k] += hyps[:keep]
        for hyps in out.values():
            hyps.sort(key=lambda h: -h.score)
        return out

    def _stages_of(
        self, matches, scene: Scene, edge_refine: Sequence[int], minimum: int = 0, diverse: bool = False
    ) -> Dict[int, List[PoseHypothesis]]:
        """Steps 1-5 of the module doc for ``matches`` (best first); ``minimum``: align at
        least this many seeds. ``diverse``: the best seeds by score, with several views of
        one object kept (no NMS: the depth verification chooses among them)."""
        s = self.settings
        first = [h for h in self._hypotheses(matches[: s.max_matches], scene, align=False) if h is not None]
        aligned: Dict[int, Optional[PoseHypothesis]] = {}  # per match: its corner + roll search

        def align(hyps: List[PoseHypothesis]) -> List[PoseHypothesis]:
            todo = [h for h in hyps if id(h) not in aligned]
            for h, a in zip(todo, self._hypotheses([h.match for h in todo], scene)):
                aligned[id(h)] = a
            return [a.copy() for a in (aligned[id(h)] for h in hyps) if a is not None]

        n_align = max(s.max_align, minimum)
        out: Dict[int, List[PoseHypothesis]] = {}
        for k in (int(k) for k in edge_refine):
            # the corner + roll search only for the survivors of a first NMS; with the edge
            # search, for the best seeds over all classes instead (several seeds per object,
            # NMS afterwards: the similarity is flat across neighbouring views, the dense
            # edge score is not)
            by_score = sorted(first, key=lambda h: -h.score)
            seeds = by_score[: max(n_align, k)] if (k or diverse) else self.suppress(first)[:n_align]
            hyps = align(seeds)
            if k:
                hyps.sort(key=lambda h: -h.score)
                hyps = hyps[: max(k, minimum)]
                for h in hyps:
                    h.edge_score = self.edges.refine(h, scene, depth=scene.depth is None)
                    h.score = h.edge_score * (self.checks.score(h) / max(h.similarity / 100.0, 1e-9))
                hyps.sort(key=lambda h: -h.score)
            out[k] = hyps if diverse else self.suppress(hyps)
        return out

    # -- matches to hypotheses ----------------------------------------------------------
    def _hypotheses(
        self, matches, scene: Scene, check: bool = True, align: bool = True
    ) -> List[Optional[PoseHypothesis]]:
        """Pose, checks and score of each LINEMOD match (None where a check rejects it). The
        colour checks of one class run in one C++ call on all cores."""
        aligned = self._aligned(matches, scene, ALIGN_RADIUS_PX if align else 0)
        placed = [self._placed(m, scene, check, corner, roll) for m, (corner, roll) in zip(matches, aligned)]
        by_class: Dict[str, List[PoseHypothesis]] = {}
        for h in placed:
            if h is not None:
                by_class.setdefault(h.class_id, []).append(h)
        for cid, hyps in by_class.items():
            used = [(h.template_id, self.templates[h.template_id]) for h in hyps]
            for h, c in zip(hyps, self.checks.color_fractions(cid, used, [h.T_cam_obj for h in hyps], scene)):
                h.color_fraction = float(c)
        out: List[Optional[PoseHypothesis]] = []
        for h in placed:
            if h is not None and check and h.color_fraction < self.settings.min_color_fraction:  # False for NaN
                h = None
            if h is not None:
                h.score = self.checks.score(h)
            out.append(h)
        return out

    def _aligned(self, matches, scene: Scene, radius: int) -> List[Tuple[np.ndarray, float]]:
        """(box corner, in-plane roll theta_p) of each match (section 3.4.3). The spread
        responses make the similarity flat over +-T/2 pixels, so the match's corner is
        uncertain by a pixel or two and a shifted sampling biases the roll by degrees: every
        corner within ``radius`` gets the roll by a fixed point, the corner whose unquantised
        orientations agree best wins (``_core.align_corners_and_rolls``, all matches in one
        call on every core). A template with fewer than 3 gradient features keeps the
        match's corner and roll 0."""
        out = [(np.array([m.x, m.y], dtype=np.float64), 0.0) for m in matches]
        todo = [i for i, m in enumerate(matches) if len(self.templates[m.template_id].grad_xy) >= 3]
        if todo:
            gs = [self.templates[matches[i].template_id] for i in todo]
            corners, rolls, _ = _core.align_corners_and_rolls(
                scene.doubled,
                [g.grad_xy for g in gs],
                [g.grad_angle for g in gs],
                np.array([g.pivot for g in gs], dtype=np.float64).reshape(-1, 2),
                np.array([out[i][0] for i in todo]).reshape(-1, 2),
                radius,
                ROLL_ITERATIONS,
            )
            for k, i in enumerate(todo):
                out[i] = (np.asarray(corners[k], dtype=np.float64), float(rolls[k]))
        return out

    def _placed(self, m, scene: Scene, check: bool, corner: np.ndarray, roll: float) -> Optional[PoseHypothesis]:
        """A match's pose (orientation, translation) and feature-depth check (steps 1-2)."""
        g = self.templates[m.template_id]
        z, depth_fraction = self.checks.feature_depth(m.class_id, g, scene, corner, roll)
        if check and depth_fraction < self.settings.min_depth_fraction:  # False for NaN
            return None
        T = _core.pose_from_match(g.view, float(corner[0]), float(corner[1]), scene.K, roll, g.pivot, z)
        return PoseHypothesis(
            m.class_id,
            T,
            0.0,
            int(m.template_id),
            similarity=float(m.similarity),
            depth_fraction=depth_fraction,
            roll=roll,
            match=m,
        )

    def hypothesis_from_match(
        self, m, color: np.ndarray, depth: Optional[np.ndarray], K, check: bool = True, align: bool = True
    ) -> Optional[PoseHypothesis]:
        """Pose, checks and score of one LINEMOD match; None when a check rejects it.
        ``align``: search the box corner and the roll; else the roll at the match's corner."""
        return self._hypotheses([m], Scene(color, depth, K), check, align)[0]

    # -- helpers for callers ------------------------------------------------------------
    def geometry(self, template_id: int) -> TemplateGeometry:
        """The level-0 features and training pose of a template set."""
        return self.templates[template_id]

    def depth_agreement(self, class_id: str, T_cam_obj: np.ndarray, depth: np.ndarray, K) -> tuple:
        """(fraction, median |residual| metres) of the dense depth check at ``T_cam_obj``."""
        return self.checks.depth_agreement(class_id, T_cam_obj, depth, validate_intrinsics(K))

    def refine_support(self, h: PoseHypothesis, color: np.ndarray, depth: np.ndarray, K) -> PoseHypothesis:
        """The support-plane step on ``h`` (in place)."""
        return self.support.refine(h, Scene(color, depth, K))

    def suppress(self, hyps: List[PoseHypothesis]) -> List[PoseHypothesis]:
        """3-D NMS (``_core.nms_3d``): per class, radius = nms_radius x diameter."""
        if not hyps:
            return []
        classes = sorted({h.class_id for h in hyps})
        index = {c: i for i, c in enumerate(classes)}
        P = np.array([h.T_cam_obj[:3, 3] for h in hyps])
        radii = [self.settings.nms_radius * self.checks.diameter[c] for c in classes]
        kept = _core.nms_3d(P, [h.score for h in hyps], [index[h.class_id] for h in hyps], radii)
        return [hyps[i] for i in kept]
