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
  ``Detector.similarity`` can read a few points higher (``tests/benchmarks/
  bench_experiments.py`` measures it: up to about 5 points on the driller), so the curves
  carry a small grid-phase term as the box moves; a per-pixel search would cost ~100x.

The same loop runs the experiments recommended in section 3.6.2: similarity against the
camera distance (:func:`similarity_vs_distance`), against roll about the camera's principal
axis (:func:`similarity_vs_roll`), under a brightness change (:func:`similarity_vs_illumination`,
the report's section 3.5.2), and for every non-empty combination of the modalities
(:func:`modality_combinations`).

**Measured orientation error** (:func:`measured_orientation_error`, sections 3.4.2-3.4.3):
a detector trained on ``n`` Fibonacci view directions over the hemisphere (in-plane angle
fixed at 0, so n counts view directions as in the report's model) is shown random other
views; the error is the angle between the test view direction and that of the best
matching template set (and, as an oracle, of the nearest template direction), compared
with ``pm.accuracy.accuracy_for_templates(n)`` (eq. 3.25).

Noise model: :class:`NoiseModel` documents its sources.
"""
from __future__ import annotations

import dataclasses
import itertools
import os
from concurrent.futures import ThreadPoolExecutor
import math
import numbers
from dataclasses import dataclass, field
from typing import Dict, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core, linemod
from .accuracy import accuracy_for_templates
from .mesh import Mesh
from .render import render_many
from .views import sample_views

__all__ = ["LINEMOD_KINECT_K", "NoiseModel", "OrientationErrors", "SimilarityCurve", "TABLE_COLOR",
           "measured_orientation_error", "modality_combinations", "plot_similarity_curve",
           "similarity_curve", "similarity_vs_distance", "similarity_vs_illumination", "similarity_vs_roll",
           "turntable_pose"]

# Intrinsics of the LINEMOD data set's Kinect (Hinterstoisser et al. ACCV 2012), 640x480.
LINEMOD_KINECT_K = np.array([[572.4114, 0.0, 325.2611], [0.0, 573.5704, 242.0490], [0.0, 0.0, 1.0]])
TABLE_COLOR = (150, 138, 120)  # plain light-brown table top (our choice), RGB
DEFAULT_MODALITIES = ("color_gradient", "depth_normal")
_WINDOW_MARGIN_PX = 24  # search margin around the object's boxes: 3 cells of T = 8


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

    def __post_init__(self):
        for name in ("depth_sigma_base", "depth_sigma_quad", "depth_sigma_ref", "edge_jump", "edge_dropout",
                     "color_sigma", "gain_sigma", "gain"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v) or v < 0:
                raise ValueError(f"{name}: expected a finite non-negative number, got {v!r}")
        if self.edge_dropout > 1:
            raise ValueError(f"edge_dropout: is a probability, got {self.edge_dropout!r}")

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

    def depth(self, depth_m: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
        """``n`` noisy copies (n, H, W) uint16 mm of a clean depth image in metres (0 = none)."""
        d = np.asarray(depth_m, dtype=np.float32)
        if d.ndim != 2:
            raise ValueError(f"depth_m: expected an HxW array, got shape {d.shape}")
        valid = d > 0
        sigma = self.sigma_z(d).astype(np.float32)
        noisy = d[None] + rng.standard_normal((n,) + d.shape, dtype=np.float32) * sigma[None]
        mm = np.rint(noisy * 1000.0)
        mm = np.where(valid[None] & (mm > 0), np.minimum(mm, 65535), 0).astype(np.uint16)
        if self.edge_dropout > 0:
            edge = self.edge_pixels(d)
            drop = edge[None] & (rng.random((n,) + d.shape, dtype=np.float32) < self.edge_dropout)
            mm[drop] = 0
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


# ----------------------------------------------------------------------------- results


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


def plot_similarity_curve(curve: SimilarityCurve, ax=None, *, sigmas: float = 2.0, labels=None,
                          mark_switches: bool = True):
    """Mean similarity of every registered set with ``sigmas`` standard deviations as error
    bars (the report's figures 3.14-3.16 show 2 sigma), the registered positions as dotted
    lines and the switches of the recognised set as shaded bands. Returns the axes."""
    import matplotlib.pyplot as plt

    if ax is None:
        ax = plt.gca()
    unit = curve.x_label[curve.x_label.find("["):] if "[" in curve.x_label else ""
    for k in range(curve.mean.shape[0]):
        label = labels[k] if labels is not None else f"registered at {curve.registered[k]:g} {unit.strip('[]')}"
        line = ax.errorbar(curve.x, curve.mean[k], yerr=sigmas * curve.std[k], fmt="o-", ms=3, lw=1,
                           capsize=2, label=label)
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


# ----------------------------------------------------------------------------- scene


def _rz(angle_rad: float) -> np.ndarray:
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    return T


def _centre(mesh: Mesh) -> np.ndarray:
    lo, hi = mesh.bounds
    return 0.5 * (np.asarray(lo) + np.asarray(hi))


def turntable_pose(mesh: Mesh, angle_deg: float, camera_distance: float = 1.0, camera_height: float = 0.4,
                   roll_deg: float = 0.0) -> Tuple[np.ndarray, np.ndarray]:
    """``(T_cam_obj, T_cam_table)`` of the turntable scene (module doc): the table frame has its
    origin at the centre of the object's bounding box, +z the turntable axis; the object is
    turned by ``angle_deg`` about it; the camera looks at the origin from ``camera_height``
    above it at line-of-sight distance ``camera_distance`` (metres), rolled by ``roll_deg``
    about its optical axis."""
    d, h = float(camera_distance), float(camera_height)
    if not (math.isfinite(d) and d > 0):
        raise ValueError(f"camera_distance: expected a positive distance in metres, got {camera_distance!r}")
    if not (math.isfinite(h) and abs(h) < d):
        raise ValueError(f"camera_height: expected |camera_height| < camera_distance, got {camera_height!r}")
    position = np.array([math.sqrt(d * d - h * h), 0.0, h])
    T_cam_table = _core.look_at_origin(position, math.radians(roll_deg))
    T_table_obj = _rz(math.radians(angle_deg))
    T_table_obj[:3, 3] = -T_table_obj[:3, :3] @ _centre(mesh)
    return T_cam_table @ T_table_obj, T_cam_table


def _table_depth(T_cam_table: np.ndarray, z_table: float, K: np.ndarray, size: Tuple[int, int],
                 radius: float = 0.5) -> np.ndarray:
    """Depth (metres, camera z) of the table plane z = ``z_table`` (table frame), limited to a
    disc of ``radius`` metres about the axis; 0 elsewhere and behind the camera."""
    w, h = size
    u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
    rays = np.stack([u, v, np.ones_like(u)], axis=-1) @ np.linalg.inv(K).T  # z = 1
    R, t = T_cam_table[:3, :3], T_cam_table[:3, 3]
    normal = R[:, 2]
    point = t + R[:, 2] * z_table
    denom = rays @ normal
    with np.errstate(divide="ignore", invalid="ignore"):
        z = (point @ normal) / denom
    pts_table = (rays * z[..., None] - t) @ R  # back into the table frame
    ok = np.isfinite(z) & (z > 0) & (np.hypot(pts_table[..., 0], pts_table[..., 1]) <= radius)
    return np.where(ok, z, 0.0).astype(np.float32)


# ----------------------------------------------------------------------------- validation


def _floats(values, name: str) -> np.ndarray:
    if isinstance(values, numbers.Real) and not isinstance(values, bool):
        values = [values]
    try:
        arr = np.asarray(list(values), dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a sequence of numbers, got {values!r}") from None
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{name}: needs at least one value")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: values must be finite, got {arr}")
    return arr


def _count(value, name: str, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or int(value) != value or value < minimum:
        raise ValueError(f"{name}: expected an integer >= {minimum}, got {value!r}")
    return int(value)


def _modalities(modalities) -> Tuple[str, ...]:
    if isinstance(modalities, str):
        modalities = (modalities,)
    mods = tuple(modalities)
    if not mods:
        raise ValueError("modalities: needs at least one modality")
    for m in mods:
        if m not in linemod.MODALITIES:
            raise ValueError(f"modalities: unknown modality {m!r}; expected some of {linemod.MODALITIES}")
    if len(set(mods)) != len(mods):
        raise ValueError(f"modalities: repeated modality in {mods}")
    return mods


def _detector_factory(det_or_settings, modalities):
    """A function building fresh, empty detectors like ``det_or_settings`` (a Detector: its
    modalities, T, num_features, opencv_parity; a dict: Detector keyword arguments; None:
    defaults), with ``modalities`` overriding when given."""
    if det_or_settings is None:
        kwargs: dict = {}
    elif isinstance(det_or_settings, linemod.Detector):
        d = det_or_settings
        kwargs = dict(modalities=tuple(d.modalities), T=tuple(d.T), num_features=d.num_features,
                      opencv_parity=d.opencv_parity, num_threads=d.num_threads)
    elif isinstance(det_or_settings, dict):
        kwargs = dict(det_or_settings)
    else:
        raise ValueError(f"det_or_settings: expected a linemod.Detector, a dict of Detector settings or None, "
                         f"got {type(det_or_settings).__name__}")
    if modalities is not None:
        kwargs["modalities"] = modalities
    kwargs["modalities"] = _modalities(kwargs.get("modalities", DEFAULT_MODALITIES))
    try:
        linemod.Detector(**kwargs)  # fail early on bad settings
    except TypeError as e:
        raise ValueError(f"det_or_settings: not valid Detector settings ({e})") from None
    return kwargs


def _intrinsics(K) -> np.ndarray:
    K = np.asarray(K, dtype=np.float64)
    if K.shape != (3, 3) or not np.all(np.isfinite(K)) or K[0, 0] <= 0 or K[1, 1] <= 0:
        raise ValueError(f"K: expected a 3x3 camera matrix with positive focal lengths, got {K.tolist()}")
    return K


def _background(background, size) -> Optional[np.ndarray]:
    if background is None:
        return None
    bg = np.asarray(background)
    w, h = size
    if bg.shape != (h, w, 3) or bg.dtype != np.uint8:
        raise ValueError(f"background: expected a {h}x{w}x3 uint8 RGB image (size {size}), got {bg.dtype} {bg.shape}")
    return bg


# ----------------------------------------------------------------------------- core loop


@dataclass
class _Scene:
    color: np.ndarray  # full frame, composited, uint8
    depth: np.ndarray  # full frame, metres
    mask: np.ndarray
    bbox: Tuple[int, int, int, int]


def _scenes(mesh: Mesh, poses: List[Tuple[np.ndarray, np.ndarray]], K, size, background) -> List[_Scene]:
    renders = render_many(mesh, np.stack([p[0] for p in poses]), K, size, crop=False, normals=False)
    z_table = float(mesh.bounds[0][2] - _centre(mesh)[2])
    w, h = size
    out = []
    plane_cache: Dict[bytes, np.ndarray] = {}
    for (T, T_cam_table), r in zip(poses, renders):
        if r.bbox[2] == 0 or r.bbox[3] == 0:
            raise ValueError("mesh: not visible from one of the requested views (check distances and K)")
        key = np.round(T_cam_table, 12).tobytes()
        if key not in plane_cache:
            plane_cache[key] = _table_depth(T_cam_table, z_table, K, size)
        plane = plane_cache[key]
        m = r.mask > 0
        bg = background if background is not None else np.broadcast_to(np.array(TABLE_COLOR, np.uint8), (h, w, 3))
        color = np.where(m[..., None], r.color, bg).astype(np.uint8)
        depth = np.where(m, r.depth, plane).astype(np.float32)
        out.append(_Scene(color, depth, r.mask, tuple(int(v) for v in r.bbox)))
    return out


def _window(scenes: Sequence[_Scene], size) -> Tuple[int, int, int, int]:
    x0 = min(s.bbox[0] for s in scenes) - _WINDOW_MARGIN_PX
    y0 = min(s.bbox[1] for s in scenes) - _WINDOW_MARGIN_PX
    x1 = max(s.bbox[0] + s.bbox[2] for s in scenes) + _WINDOW_MARGIN_PX
    y1 = max(s.bbox[1] + s.bbox[3] for s in scenes) + _WINDOW_MARGIN_PX
    return max(0, x0), max(0, y0), min(size[0], x1), min(size[1], y1)


def _run(settings: dict, mesh: Mesh, registered: List[Tuple[np.ndarray, np.ndarray]],
         observed: List[Tuple[np.ndarray, np.ndarray]], K, size, background, noise: NoiseModel,
         observations: int, seed: int, threads: int = 0) -> np.ndarray:
    """samples[k, i, j]: best similarity of registered set k with noisy copy j of view i."""
    if not isinstance(noise, NoiseModel):
        raise ValueError(f"noise: expected a NoiseModel, got {type(noise).__name__}")
    reg = _scenes(mesh, registered, K, size, background)
    obs = _scenes(mesh, observed, K, size, background)
    det = linemod.Detector(**settings)
    uses_depth = "depth_normal" in settings["modalities"]
    tids = []
    for s in reg:
        depth_mm = np.rint(s.depth * 1000.0).astype(np.uint16)
        tids.append(det.add_template("object", s.color, s.mask, depth=depth_mm, K=K))
    x0, y0, x1, y1 = _window(reg + obs, size)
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


def _curve(samples, x, registered_x, x_label, settings, mesh_name) -> SimilarityCurve:
    return SimilarityCurve(x=np.asarray(x, dtype=np.float64), registered=np.asarray(registered_x, dtype=np.float64),
                           mean=samples.mean(axis=2), std=samples.std(axis=2, ddof=1) if samples.shape[2] > 1
                           else np.zeros(samples.shape[:2]), samples=samples, x_label=x_label,
                           modalities=tuple(settings["modalities"]), object_name=mesh_name)


def _check_mesh(mesh) -> Mesh:
    if not isinstance(mesh, Mesh):
        raise ValueError(f"mesh: expected a posemotion.Mesh, got {type(mesh).__name__}")
    return mesh


# ----------------------------------------------------------------------------- experiments


def similarity_curve(det_or_settings=None, mesh: Mesh = None, registered_deg: Sequence[float] = (0.0, -10.0),
                     observed_deg: Iterable[float] = range(-20, 21), observations: int = 100,
                     camera_distance: float = 1.0, camera_height: float = 0.4, K=LINEMOD_KINECT_K,
                     size: Tuple[int, int] = (640, 480), noise: NoiseModel = NoiseModel(),
                     modalities: Optional[Sequence[str]] = None, background: Optional[np.ndarray] = None,
                     seed: int = 0, name: str = "", threads: int = 0) -> SimilarityCurve:
    """The turntable experiment of section 3.5 (module doc): similarity of the views at
    ``observed_deg`` with template sets registered at ``registered_deg`` (degrees), mean and
    standard deviation over ``observations`` noisy frames per angle. ``det_or_settings``
    (a Detector, whose settings are copied into a fresh detector, or a dict of Detector
    arguments, or None) and ``modalities`` choose the detector; ``background`` an HxWx3
    uint8 frame behind the object (default: the plain ``TABLE_COLOR``). ``threads``: frames
    matched in parallel (0: one per core); results do not depend on it."""
    mesh = _check_mesh(mesh)
    settings = _detector_factory(det_or_settings, modalities)
    reg = _floats(registered_deg, "registered_deg")
    obs = _floats(observed_deg, "observed_deg")
    n = _count(observations, "observations")
    K = _intrinsics(K)
    pose = lambda a: turntable_pose(mesh, a, camera_distance, camera_height)  # noqa: E731
    samples = _run(settings, mesh, [pose(a) for a in reg], [pose(a) for a in obs], K, size,
                   _background(background, size), noise, n, seed, _count(threads, "threads", 0))
    return _curve(samples, obs, reg, "turntable angle [deg]", settings, name)


def similarity_vs_distance(det_or_settings=None, mesh: Mesh = None, registered_m: Sequence[float] = (1.0,),
                           observed_m: Iterable[float] = np.round(np.arange(0.6, 1.81, 0.1), 3),
                           observations: int = 100, angle_deg: float = 0.0, elevation_deg: float = 23.578,
                           K=LINEMOD_KINECT_K, size: Tuple[int, int] = (640, 480), noise: NoiseModel = NoiseModel(),
                           modalities: Optional[Sequence[str]] = None, background: Optional[np.ndarray] = None,
                           seed: int = 0, name: str = "", threads: int = 0) -> SimilarityCurve:
    """Section 3.6.2: similarity against the camera-object distance (metres) along a fixed line
    of sight (``elevation_deg`` above the table; the default is the turntable set-up's
    asin(0.4 / 1.0)), the object's orientation relative to the camera unchanged; template
    sets registered at the distances ``registered_m``."""
    mesh = _check_mesh(mesh)
    settings = _detector_factory(det_or_settings, modalities)
    reg = _floats(registered_m, "registered_m")
    obs = _floats(observed_m, "observed_m")
    for name_, arr in (("registered_m", reg), ("observed_m", obs)):
        if np.any(arr <= 0):
            raise ValueError(f"{name_}: distances must be positive, got {arr}")
    n = _count(observations, "observations")
    K = _intrinsics(K)
    s = math.sin(math.radians(elevation_deg))
    pose = lambda d: turntable_pose(mesh, angle_deg, d, d * s)  # noqa: E731
    samples = _run(settings, mesh, [pose(d) for d in reg], [pose(d) for d in obs], K, size,
                   _background(background, size), noise, n, seed, _count(threads, "threads", 0))
    return _curve(samples, obs, reg, "camera distance [m]", settings, name)


def similarity_vs_roll(det_or_settings=None, mesh: Mesh = None, registered_deg: Sequence[float] = (0.0,),
                       observed_deg: Iterable[float] = range(-30, 31, 2), observations: int = 100,
                       angle_deg: float = 0.0, camera_distance: float = 1.0, camera_height: float = 0.4,
                       K=LINEMOD_KINECT_K, size: Tuple[int, int] = (640, 480), noise: NoiseModel = NoiseModel(),
                       modalities: Optional[Sequence[str]] = None, background: Optional[np.ndarray] = None,
                       seed: int = 0, name: str = "", threads: int = 0) -> SimilarityCurve:
    """Section 3.6.2: similarity against roll of the camera about its principal (optical)
    axis, degrees; template sets registered at the rolls ``registered_deg``."""
    mesh = _check_mesh(mesh)
    settings = _detector_factory(det_or_settings, modalities)
    reg = _floats(registered_deg, "registered_deg")
    obs = _floats(observed_deg, "observed_deg")
    n = _count(observations, "observations")
    K = _intrinsics(K)
    pose = lambda r: turntable_pose(mesh, angle_deg, camera_distance, camera_height, roll_deg=r)  # noqa: E731
    samples = _run(settings, mesh, [pose(r) for r in reg], [pose(r) for r in obs], K, size,
                   _background(background, size), noise, n, seed, _count(threads, "threads", 0))
    return _curve(samples, obs, reg, "camera roll about the optical axis [deg]", settings, name)


def similarity_vs_illumination(det_or_settings=None, mesh: Mesh = None, gains: Iterable[float] = (0.4, 0.6, 0.8, 1.0,
                                                                                          1.2, 1.4, 1.7, 2.0),
                               observations: int = 100, angle_deg: float = 0.0, camera_distance: float = 1.0,
                               camera_height: float = 0.4, K=LINEMOD_KINECT_K, size: Tuple[int, int] = (640, 480),
                               noise: NoiseModel = NoiseModel(), modalities: Optional[Sequence[str]] = None,
                               background: Optional[np.ndarray] = None, seed: int = 0, name: str = "",
                               threads: int = 0) -> SimilarityCurve:
    """Section 3.5.2: similarity of the registered view (registered at gain 1) observed under a
    global brightness gain (``NoiseModel.gain``, the rest of ``noise`` unchanged; saturation
    clips at 255), one set registered at ``angle_deg``."""
    mesh = _check_mesh(mesh)
    settings = _detector_factory(det_or_settings, modalities)
    g = _floats(gains, "gains")
    if np.any(g <= 0):
        raise ValueError(f"gains: must be positive, got {g}")
    n = _count(observations, "observations")
    K = _intrinsics(K)
    if not isinstance(noise, NoiseModel):
        raise ValueError(f"noise: expected a NoiseModel, got {type(noise).__name__}")
    pose = turntable_pose(mesh, angle_deg, camera_distance, camera_height)
    bg = _background(background, size)
    samples = np.concatenate([
        _run(settings, mesh, [pose], [pose], K, size, bg, dataclasses.replace(noise, gain=float(gi)), n, seed + i,
             _count(threads, "threads", 0)) for i, gi in enumerate(g)], axis=1)
    return _curve(samples, g, [1.0], "illumination gain [-]", settings, name)


def modality_combinations(det_or_settings=None, mesh: Mesh = None,
                          modalities: Sequence[str] = linemod.MODALITIES, **kwargs) -> Dict[Tuple[str, ...], SimilarityCurve]:
    """Section 3.6.2: :func:`similarity_curve` for every non-empty subset of ``modalities``
    (keyword arguments passed on), keyed by the subset."""
    mods = _modalities(modalities)
    if "modalities" in kwargs:
        raise ValueError("modalities: pass the set to combine as the modalities argument only")
    out = {}
    for r in range(1, len(mods) + 1):
        for subset in itertools.combinations(mods, r):
            out[subset] = similarity_curve(det_or_settings, mesh, modalities=subset, **kwargs)
    return out


# ----------------------------------------------------------------------------- accuracy


@dataclass
class OrientationErrors:
    """Per test view (radians): ``matched`` the angle between the test view direction and
    that of the best-matching template set; ``nearest`` the same for the nearest template
    direction (what a perfect matcher would reach); ``rotation`` the full rotation angle
    between the test pose and the best template's pose. ``predicted``: the model's
    ``accuracy_for_templates(n)`` (eq. 3.25). ``found``: views where any template matched."""

    n_templates: int
    matched: np.ndarray
    nearest: np.ndarray
    rotation: np.ndarray
    found: np.ndarray
    predicted: float

    def summary(self) -> Dict[str, float]:
        """Mean, median and max of the matched and nearest errors, degrees."""
        out = {"n": self.n_templates, "predicted_deg": math.degrees(self.predicted)}
        for key in ("matched", "nearest", "rotation"):
            v = np.degrees(getattr(self, key))
            out.update({f"{key}_mean_deg": float(v.mean()), f"{key}_median_deg": float(np.median(v)),
                        f"{key}_max_deg": float(v.max())})
        out["found_fraction"] = float(self.found.mean())
        return out


def _view_dirs(T: np.ndarray) -> np.ndarray:
    """Unit direction object -> camera, object frame, of every pose (N, 4, 4)."""
    p = -np.einsum("nji,nj->ni", T[:, :3, :3], T[:, :3, 3])
    return p / np.linalg.norm(p, axis=1, keepdims=True)


def _rotation_angle(Ra: np.ndarray, Rb: np.ndarray) -> float:
    c = 0.5 * (np.trace(Ra.T @ Rb) - 1.0)
    return float(math.acos(min(1.0, max(-1.0, c))))


def measured_orientation_error(mesh: Mesh, n_templates: int, n_test: int = 50, *, radius: float = 0.6,
                               elevation_deg: Tuple[float, float] = (0.0, 90.0), K=LINEMOD_KINECT_K,
                               size: Tuple[int, int] = (640, 480), modalities: Sequence[str] = DEFAULT_MODALITIES,
                               seed: int = 0, num_threads: int = 1) -> OrientationErrors:
    """Train a detector on ``n_templates`` Fibonacci view directions over the hemisphere
    (elevations ``elevation_deg``, in-plane angle 0, distance ``radius`` metres), render
    ``n_test`` views from random directions (uniform over the same band, seeded) and measure
    the orientation error of the best-matching template set (class doc). Frames are the
    rendered object on an empty background, cropped to its box plus a margin."""
    mesh = _check_mesh(mesh)
    n = _count(n_templates, "n_templates")
    n_test = _count(n_test, "n_test")
    K = _intrinsics(K)
    mods = _modalities(modalities)
    lo, hi = (math.radians(float(e)) for e in elevation_deg)
    if not (-math.pi / 2 <= lo < hi <= math.pi / 2):
        raise ValueError(f"elevation_deg: expected -90 <= min < max <= 90, got {elevation_deg!r}")
    band = 2.0 * math.pi * (math.sin(hi) - math.sin(lo))
    centre = _centre(mesh)
    shift = np.eye(4)
    shift[:3, 3] = -centre  # views look at the centre of the bounding box
    T_views = sample_views(n=n, radius=radius, elevation=elevation_deg, method="fibonacci") @ shift
    det = linemod.Detector(modalities=mods, num_threads=num_threads)
    uses_depth = "depth_normal" in mods
    for T, r in zip(T_views, render_many(mesh, T_views, K, size, crop=True, normals=False)):
        c, d, msk = _frame(r)
        det.add_template("object", c, msk, depth=d if uses_depth else None, K=_shifted(K, r) if uses_depth else None,
                         T_cam_obj=T)
    rng = np.random.default_rng(seed)
    sin_el = rng.uniform(math.sin(lo), math.sin(hi), n_test)  # uniform over the band's area
    az = rng.uniform(-math.pi, math.pi, n_test)
    cos_el = np.sqrt(1.0 - sin_el ** 2)
    dirs = np.stack([cos_el * np.cos(az), cos_el * np.sin(az), sin_el], axis=1)
    T_test = np.stack([_core.look_at_origin(radius * d, 0.0) for d in dirs]) @ shift
    template_dirs = _view_dirs(T_views)
    matched = np.zeros(n_test)
    nearest = np.zeros(n_test)
    rotation = np.zeros(n_test)
    found = np.zeros(n_test, dtype=bool)
    for i, r in enumerate(render_many(mesh, T_test, K, size, crop=True, normals=False)):
        c, d, _ = _frame(r)
        cos_all = np.clip(template_dirs @ dirs[i], -1.0, 1.0)
        nearest[i] = math.acos(cos_all.max())
        ms = det.match(c, depth=d if uses_depth else None, K=_shifted(K, r) if uses_depth else None,
                       threshold=0.0, nms=False)
        if ms:
            best = max(ms, key=lambda m: m.similarity)
            found[i] = True
            tid = best.template_id
        else:  # nothing scored: count the worst template as chosen
            tid = int(np.argmin(cos_all))
        matched[i] = math.acos(cos_all[tid])
        rotation[i] = _rotation_angle(T_test[i, :3, :3], T_views[tid, :3, :3])
    return OrientationErrors(n, matched, nearest, rotation, found, accuracy_for_templates(n, solid_angle=band))


_FRAME_MARGIN_PX = 16


def _frame(r):
    """A crop's colour, depth and mask padded by a margin (matching needs the box inside)."""
    m = _FRAME_MARGIN_PX
    pad = lambda a: np.pad(a, ((m, m), (m, m)) + ((0, 0),) * (a.ndim - 2))  # noqa: E731
    return (np.ascontiguousarray(pad(r.color)), np.ascontiguousarray(pad(r.depth_mm)),
            np.ascontiguousarray(pad(r.mask)))


def _shifted(K: np.ndarray, r) -> np.ndarray:
    K2 = K.copy()
    K2[0, 2] -= r.offset[0] - _FRAME_MARGIN_PX
    K2[1, 2] -= r.offset[1] - _FRAME_MARGIN_PX
    return K2
