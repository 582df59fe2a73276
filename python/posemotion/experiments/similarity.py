"""The report's LINEMOD experiments, on rendered views (sections 3.5, 3.6.2 and 3.4.3).

**Similarity against turntable angle** (section 3.5.1, figures 3.14-3.16). The report puts
a Kinect 40 cm above a turntable, 100 cm from the object, looking down at it; one
template set is registered at 0 degrees (and, in a second run, at -10 degrees); the
similarity of the observed view with the registered set is recorded from -20 to +20
degrees in 1-degree steps, about 100 frames per degree, and plotted as mean and two
standard deviations. Here the Kinect is replaced by a rendered scene:

* Geometry: the object's +z axis is the turntable axis, through the centre of the mesh's
  bounding box; the object stands on a table plane at the bottom of its bounding box. The
  camera sits ``camera_height`` above the object's centre at a line-of-sight distance
  ``camera_distance`` (elevation asin(h / d) = 23.6 degrees for the report's 0.4 m and 1 m)
  and looks at the centre. Turning the table by +a turns the object by +a about +z.
* Registration: one template set per registered angle, from a noise-free render composited
  over the background (one class; the template id is the set's index).
* Observation: one render per observed angle, composited over the background (colour: a
  plain table colour or a given frame; depth: the table plane, computed per ray), then
  ``observations`` noisy copies from :class:`NoiseModel`. The similarity of each copy with
  each registered set is the best ``Match.similarity`` (percent; ``cpp/linemod/README.md``)
  over positions in a window around the object: ``Detector.match`` with threshold 0 and no
  non-maximum suppression on a crop of the frame (the union of the object's boxes over all
  views plus a margin), the best match per template set kept. The box shifts as the object
  turns, so a fixed position would under-read the similarity. This is the similarity the
  detector itself reports, thresholds and ranks by: LINEMOD scores positions on its grid of
  T pixels (the spreading cell, ``Match.x = cx T + (T - 1) / 2``). Between grid positions
  ``Detector.similarity`` can read a few points higher (the experiments benchmark measures
  it), so the curves carry a small grid-phase term as the box moves; a per-pixel search
  would cost about T^2 times as much.

The same loop runs the experiments recommended in section 3.6.2: similarity against the
camera distance (:func:`similarity_vs_distance`), against roll about the camera's principal
axis (:func:`similarity_vs_roll`), under a brightness change (:func:`similarity_vs_illumination`,
the report's section 3.5.2), and for every non-empty combination of the modalities
(:func:`modality_combinations`).

Noise model: :class:`NoiseModel` documents its sources.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import os
from concurrent.futures import ThreadPoolExecutor
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np

from .._util import as_count, as_floats
from ..geometry import validate_intrinsics
from ..io.mesh import Mesh
from ..linemod import MODALITIES, Detector
from .curves import SimilarityCurve, plot_similarity_curve
from .detector_settings import check_mesh, check_modalities, detector_settings
from .noise import NoiseModel
from .turntable import LINEMOD_KINECT_K, check_background, render_frames, search_window, turntable_pose

__all__ = [
    "SimilarityCurve",
    "modality_combinations",
    "plot_similarity_curve",
    "similarity_curve",
    "similarity_vs_distance",
    "similarity_vs_illumination",
    "similarity_vs_roll",
]


def _run(
    settings: dict,
    mesh: Mesh,
    registered: List[Tuple[np.ndarray, np.ndarray]],
    observed: List[Tuple[np.ndarray, np.ndarray]],
    K,
    size,
    background,
    noise: NoiseModel,
    observations: int,
    seed: int,
    threads: int = 0,
) -> np.ndarray:
    """samples[k, i, j]: best similarity of registered set k with noisy copy j of view i."""
    if not isinstance(noise, NoiseModel):
        raise ValueError(f"noise: expected a NoiseModel, got {type(noise).__name__}")
    reg = render_frames(mesh, registered, K, size, background)
    obs = render_frames(mesh, observed, K, size, background)
    det = Detector(**settings)
    uses_depth = "depth_normal" in settings["modalities"]
    tids = []
    for s in reg:
        depth_mm = np.rint(s.depth * 1000.0).astype(np.uint16)
        tids.append(det.add_template("object", s.color, s.mask, depth=depth_mm, K=K))
    x0, y0, x1, y1 = search_window(reg + obs, size)
    K_win = K.copy()
    K_win[0, 2] -= x0
    K_win[1, 2] -= y0
    K_arg = K_win if uses_depth else None

    def score(color, depth) -> List[float]:
        # Detector.match is const and keeps its buffers per thread; it releases the GIL.
        best = dict.fromkeys(tids, 0.0)
        for m in det.match(color, depth=depth, K=K_arg, threshold=0.0, nms=False):
            if m.similarity > best[m.template_id]:
                best[m.template_id] = m.similarity
        return [best[t] for t in tids]

    pool = ThreadPoolExecutor(max_workers=threads or os.cpu_count() or 1)
    rng = np.random.default_rng(seed)
    samples = np.zeros((len(tids), len(obs), observations))
    chunk = 25
    for i, s in enumerate(obs):
        c_win = np.ascontiguousarray(s.color[y0:y1, x0:x1])
        d_win = np.ascontiguousarray(s.depth[y0:y1, x0:x1])
        for start in range(0, observations, chunk):
            n = min(chunk, observations - start)
            colors = noise.color(c_win, n, rng)
            depths = noise.depth(d_win, n, rng) if uses_depth else [None] * n
            for j, best in enumerate(pool.map(lambda j: score(colors[j], depths[j]), range(n))):
                samples[:, i, start + j] = best
    pool.shutdown()
    return samples


def _sweep(settings, mesh, pose, registered, observed, K, size, background, noise, observations, seed, threads):
    """:func:`_run` with the sets registered at ``pose(x)`` for x in ``registered`` and the
    views observed at ``pose(x)`` for x in ``observed``."""
    return _run(
        settings,
        mesh,
        [pose(x) for x in registered],
        [pose(x) for x in observed],
        K,
        size,
        check_background(background, size),
        noise,
        observations,
        seed,
        as_count(threads, "threads", 0),
    )


def _curve(samples, x, registered_x, x_label, settings, mesh_name) -> SimilarityCurve:
    return SimilarityCurve(
        x=np.asarray(x, dtype=np.float64),
        registered=np.asarray(registered_x, dtype=np.float64),
        mean=samples.mean(axis=2),
        std=samples.std(axis=2, ddof=1) if samples.shape[2] > 1 else np.zeros(samples.shape[:2]),
        samples=samples,
        x_label=x_label,
        modalities=tuple(settings["modalities"]),
        object_name=mesh_name,
    )


def similarity_curve(
    det_or_settings=None,
    mesh: Optional[Mesh] = None,
    registered_deg: Sequence[float] = (0.0, -10.0),
    observed_deg: Iterable[float] = range(-20, 21),
    observations: int = 100,
    camera_distance: float = 1.0,
    camera_height: float = 0.4,
    K=LINEMOD_KINECT_K,
    size: Tuple[int, int] = (640, 480),
    noise: NoiseModel = NoiseModel(),
    modalities: Optional[Sequence[str]] = None,
    background: Optional[np.ndarray] = None,
    seed: int = 0,
    name: str = "",
    threads: int = 0,
) -> SimilarityCurve:
    """The turntable experiment of section 3.5 (module doc): similarity of the views at
    ``observed_deg`` with template sets registered at ``registered_deg`` (degrees), mean and
    standard deviation over ``observations`` noisy frames per angle. ``det_or_settings``
    (a Detector, whose settings are copied into a fresh detector, or a dict of Detector
    arguments, or None) and ``modalities`` choose the detector; ``background`` an HxWx3
    uint8 frame behind the object (default: the plain ``TABLE_COLOR``). ``threads``: frames
    matched in parallel (0: one per core); results do not depend on it."""
    mesh = check_mesh(mesh)
    settings = detector_settings(det_or_settings, modalities)
    reg = as_floats(registered_deg, "registered_deg")
    obs = as_floats(observed_deg, "observed_deg")
    n = as_count(observations, "observations")
    K = validate_intrinsics(K)

    def pose(a):
        return turntable_pose(mesh, a, camera_distance, camera_height)

    samples = _sweep(settings, mesh, pose, reg, obs, K, size, background, noise, n, seed, threads)
    return _curve(samples, obs, reg, "turntable angle [deg]", settings, name)


def similarity_vs_distance(
    det_or_settings=None,
    mesh: Optional[Mesh] = None,
    registered_m: Sequence[float] = (1.0,),
    observed_m: Iterable[float] = np.round(np.arange(0.6, 1.81, 0.1), 3),
    observations: int = 100,
    angle_deg: float = 0.0,
    elevation_deg: float = 23.578,
    K=LINEMOD_KINECT_K,
    size: Tuple[int, int] = (640, 480),
    noise: NoiseModel = NoiseModel(),
    modalities: Optional[Sequence[str]] = None,
    background: Optional[np.ndarray] = None,
    seed: int = 0,
    name: str = "",
    threads: int = 0,
) -> SimilarityCurve:
    """Section 3.6.2: similarity against the camera-object distance (metres) along a fixed line
    of sight (``elevation_deg`` above the table; the default is the turntable set-up's
    asin(0.4 / 1.0)), the object's orientation relative to the camera unchanged; template
    sets registered at the distances ``registered_m``."""
    mesh = check_mesh(mesh)
    settings = detector_settings(det_or_settings, modalities)
    reg = as_floats(registered_m, "registered_m")
    obs = as_floats(observed_m, "observed_m")
    for name_, arr in (("registered_m", reg), ("observed_m", obs)):
        if np.any(arr <= 0):
            raise ValueError(f"{name_}: distances must be positive, got {arr}")
    n = as_count(observations, "observations")
    K = validate_intrinsics(K)
    s = math.sin(math.radians(elevation_deg))

    def pose(d):
        return turntable_pose(mesh, angle_deg, d, d * s)

    samples = _sweep(settings, mesh, pose, reg, obs, K, size, background, noise, n, seed, threads)
    return _curve(samples, obs, reg, "camera distance [m]", settings, name)


def similarity_vs_roll(
    det_or_settings=None,
    mesh: Optional[Mesh] = None,
    registered_deg: Sequence[float] = (0.0,),
    observed_deg: Iterable[float] = range(-30, 31, 2),
    observations: int = 100,
    angle_deg: float = 0.0,
    camera_distance: float = 1.0,
    camera_height: float = 0.4,
    K=LINEMOD_KINECT_K,
    size: Tuple[int, int] = (640, 480),
    noise: NoiseModel = NoiseModel(),
    modalities: Optional[Sequence[str]] = None,
    background: Optional[np.ndarray] = None,
    seed: int = 0,
    name: str = "",
    threads: int = 0,
) -> SimilarityCurve:
    """Section 3.6.2: similarity against roll of the camera about its principal (optical)
    axis, degrees; template sets registered at the rolls ``registered_deg``."""
    mesh = check_mesh(mesh)
    settings = detector_settings(det_or_settings, modalities)
    reg = as_floats(registered_deg, "registered_deg")
    obs = as_floats(observed_deg, "observed_deg")
    n = as_count(observations, "observations")
    K = validate_intrinsics(K)

    def pose(r):
        return turntable_pose(mesh, angle_deg, camera_distance, camera_height, roll_deg=r)

    samples = _sweep(settings, mesh, pose, reg, obs, K, size, background, noise, n, seed, threads)
    return _curve(samples, obs, reg, "camera roll about the optical axis [deg]", settings, name)


def similarity_vs_illumination(
    det_or_settings=None,
    mesh: Optional[Mesh] = None,
    gains: Iterable[float] = (0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.7, 2.0),
    observations: int = 100,
    angle_deg: float = 0.0,
    camera_distance: float = 1.0,
    camera_height: float = 0.4,
    K=LINEMOD_KINECT_K,
    size: Tuple[int, int] = (640, 480),
    noise: NoiseModel = NoiseModel(),
    modalities: Optional[Sequence[str]] = None,
    background: Optional[np.ndarray] = None,
    seed: int = 0,
    name: str = "",
    threads: int = 0,
) -> SimilarityCurve:
    """Section 3.5.2: similarity of the registered view (registered at gain 1) observed under a
    global brightness gain (``NoiseModel.gain``, the rest of ``noise`` unchanged; saturation
    clips at 255), one set registered at ``angle_deg``."""
    mesh = check_mesh(mesh)
    settings = detector_settings(det_or_settings, modalities)
    g = as_floats(gains, "gains")
    if np.any(g <= 0):
        raise ValueError(f"gains: must be positive, got {g}")
    n = as_count(observations, "observations")
    K = validate_intrinsics(K)
    if not isinstance(noise, NoiseModel):
        raise ValueError(f"noise: expected a NoiseModel, got {type(noise).__name__}")
    pose = turntable_pose(mesh, angle_deg, camera_distance, camera_height)
    bg = check_background(background, size)
    samples = np.concatenate(
        [
            _run(
                settings,
                mesh,
                [pose],
                [pose],
                K,
                size,
                bg,
                dataclasses.replace(noise, gain=float(gi)),
                n,
                seed + i,
                as_count(threads, "threads", 0),
            )
            for i, gi in enumerate(g)
        ],
        axis=1,
    )
    return _curve(samples, g, [1.0], "illumination gain [-]", settings, name)


def modality_combinations(
    det_or_settings=None, mesh: Optional[Mesh] = None, modalities: Sequence[str] = MODALITIES, **kwargs
) -> Dict[Tuple[str, ...], SimilarityCurve]:
    """Section 3.6.2: :func:`similarity_curve` for every non-empty subset of ``modalities``
    (keyword arguments passed on), keyed by the subset."""
    mods = check_modalities(modalities)
    if "modalities" in kwargs:
        raise ValueError("modalities: pass the set to combine as the modalities argument only")
    out = {}
    for r in range(1, len(mods) + 1):
        for subset in itertools.combinations(mods, r):
            out[subset] = similarity_curve(det_or_settings, mesh, modalities=subset, **kwargs)
    return out
