"""Synthetic RGB-D scenes with ground truth, in the BOP format, over real background frames.

:func:`synthesize_scenes` puts rendered objects at rest on the support plane of real RGB-D
frames (:mod:`.backgrounds`, :mod:`.placement`) and writes what BOP data sets hold
(:mod:`.bop_writer`), so that :class:`BopScene` and ``posemotion evaluate`` read it back.
Each scene is one background frame; each of its images a new arrangement of objects on it.

One image:

1. **Layout**: ``objects_per_image`` instances (distinct objects while there are enough
   meshes) rest on the plane (:mod:`.placement`), the first at a camera distance in
   ``distance``, the others at most ``spread`` from touching it.
2. **Lighting**: each object's colour (its vertex colours, grey without them) is shaded
   by a directional light within ``light_angle_deg`` of the plane's normal (overhead), with
   an ambient share drawn from ``ambient``: ``albedo * (a + (1 - a) max(0, n . l))``.
3. **Composition** by z-buffer: a pixel shows the nearest object, unless the background's
   measured depth there is more than ``VISIBILITY_TOLERANCE`` (15 mm, BOP's visibility
   tolerance delta) nearer: an object behind a real surface is hidden. Pixels where the
   background has no depth show the object. The masks come from this z-buffer (exact, not
   estimated from the noisy depth as BOP does for real data). An instance whose visible
   fraction is below ``min_visib_fract`` is taken out of the image (least visible first)
   and the rest composed again; an image that keeps fewer than the minimum of
   ``objects_per_image`` instances is laid out again.
4. **Camera**: the whole frame is scaled by a brightness gain drawn from ``brightness``
   and a per-channel white-balance gain drawn from ``white_balance``, then gets the colour
   noise of ``noise`` (:class:`posemotion.render.NoiseModel`). The objects' depth gets the
   depth noise of ``noise`` (axial noise growing with the square of the distance, Nguyen et
   al. 2012; millimetre quantisation; holes at depth edges and on dark or near-saturated
   pixels of the final colour); the background keeps its real, measured depth, apart from
   the edge holes along the objects' outlines.

Ground truth as BOP (Hodan et al. 2018, 2020): ``scene_gt.json``, ``scene_gt_info.json``
(``bbox_obj``, ``bbox_visib``, ``px_count_all`` counting the silhouette also outside the
image, ``px_count_valid``, ``px_count_visib``, ``visib_fract``), ``mask/``, ``mask_visib/``,
``scene_camera.json``; ``models/`` and ``camera.json`` (of the first background) at the top.
Every image draws its random numbers from a generator seeded with ``(seed, scene, image)``:
the same seed gives the same files, and a scene does not depend on how many follow it.
"""

from __future__ import annotations

import logging
import math
import numbers
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from ... import _core
from ..._util import as_count, as_positive, progress_bar
from ...io.mesh import Mesh
from ...render import NoiseModel, render
from . import bop_writer
from .backgrounds import Background, SupportPlane, find_support_plane, plane_pixels
from .placement import Placement, place_objects
from .synthesis_args import (
    checked_backgrounds,
    checked_meshes,
    checked_output,
    checked_rest_axes,
    checked_symmetries,
    interval,
)

__all__ = ["VISIBILITY_TOLERANCE", "synthesize_scenes"]

log = logging.getLogger(__name__)

PathLike = Union[str, "os.PathLike[str]"]

#: An object pixel is hidden where the background's depth is this much nearer (metres).
VISIBILITY_TOLERANCE = 0.015
#: Layouts tried per image before giving up.
MAX_LAYOUTS = 20

#: The generator's default noise: the Kinect model without its own gain draw (the
#: generator's ``brightness`` range stands for the illumination).
SCENE_NOISE = NoiseModel(gain_sigma=0.0)


@dataclass(frozen=True)
class _Lighting:
    brightness: Tuple[float, float]
    white_balance: Tuple[float, float]
    ambient: Tuple[float, float]
    light_angle: float  # radians


@dataclass
class _Instance:
    placement: Placement
    depth: np.ndarray  # (H, W) float32 metres, 0 outside the silhouette
    color: np.ndarray  # (H, W, 3) float32 lit colour
    px_count_all: int  # silhouette pixels, also outside the image
    bbox_obj: List[int]


# ----------------------------------------------------------------------------- one image


def _light_direction(normal: np.ndarray, max_angle: float, rng: np.random.Generator) -> np.ndarray:
    """A unit vector uniform on the cap within ``max_angle`` of ``normal``."""
    cos_t = rng.uniform(math.cos(max_angle), 1.0)
    phi = rng.uniform(0.0, 2.0 * math.pi)
    u = np.cross(normal, np.eye(3)[int(np.argmin(np.abs(normal)))])
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    sin_t = math.sqrt(max(0.0, 1.0 - cos_t * cos_t))
    return cos_t * normal + sin_t * (math.cos(phi) * u + math.sin(phi) * v)


def _render_instance(mesh: Mesh, p: Placement, K: np.ndarray, size, light: np.ndarray, ambient: float) -> _Instance:
    """Render on a canvas three times the image (BOP counts the silhouette beyond the image)."""
    W, H = size
    K_big = K.copy()
    K_big[0, 2] += W
    K_big[1, 2] += H
    r = render(mesh, p.T_cam_obj, K_big, (3 * W, 3 * H), crop=True, shade=False)
    x0, y0, w, h = r.bbox
    m = r.mask > 0
    ys, xs = np.nonzero(m)
    depth = np.zeros((H, W), np.float32)
    color = np.zeros((H, W, 3), np.float32)
    # the crop's part inside the image
    ix0, iy0 = max(x0, W), max(y0, H)
    ix1, iy1 = min(x0 + w, 2 * W), min(y0 + h, 2 * H)
    if ix1 > ix0 and iy1 > iy0:
        cs = (slice(iy0 - y0, iy1 - y0), slice(ix0 - x0, ix1 - x0))
        fs = (slice(iy0 - H, iy1 - H), slice(ix0 - W, ix1 - W))
        assert r.depth is not None and r.color is not None and r.normals is not None
        shade = ambient + (1.0 - ambient) * np.clip(r.normals[cs] @ light, 0.0, None)
        depth[fs] = np.where(m[cs], r.depth[cs], 0.0)
        color[fs] = r.color[cs].astype(np.float32) * shade[..., None].astype(np.float32) * m[cs][..., None]
    return _Instance(p, depth, color, int(m.sum()), bop_writer.bop_box(xs + x0 - W, ys + y0 - H))


def _visibility(instances: Sequence[_Instance], bg_m: np.ndarray):
    """(index of the front instance per pixel or -1, depth of it): the z-buffer of the
    module doc, step 3."""
    H, W = bg_m.shape
    if not instances:
        return np.full((H, W), -1, np.int64), np.zeros((H, W), np.float32)
    z = np.stack([np.where(i.depth > 0, i.depth, np.inf) for i in instances])
    front = np.argmin(z, axis=0)
    z_front = np.take_along_axis(z, front[None], 0)[0]
    background = np.where(bg_m > 0, bg_m, np.inf)
    shown = np.isfinite(z_front) & (z_front <= background + VISIBILITY_TOLERANCE)
    return np.where(shown, front, -1), np.where(shown, z_front, 0.0).astype(np.float32)


def _compose(
    meshes: Mapping[int, Mesh],
    placements: Sequence[Placement],
    bg: Background,
    plane: SupportPlane,
    lighting: _Lighting,
    min_visib_fract: float,
    rng: np.random.Generator,
):
    light = _light_direction(plane.normal, lighting.light_angle, rng)
    ambient = float(rng.uniform(*lighting.ambient))
    bg_m = bg.depth_mm.astype(np.float32) * np.float32(1e-3)
    inst = [_render_instance(meshes[p.obj_id], p, bg.K, bg.size, light, ambient) for p in placements]
    inst = [i for i in inst if i.px_count_all > 0]
    while True:
        front, z_front = _visibility(inst, bg_m)
        counts = np.bincount(front[front >= 0], minlength=len(inst))
        fracts = [c / i.px_count_all for c, i in zip(counts, inst)]
        if not inst or min(fracts) >= min_visib_fract:
            return inst, front, z_front
        inst.pop(int(np.argmin(fracts)))


def _camera_image(bg: Background, inst, front, z_front, lighting: _Lighting, noise: NoiseModel, rng):
    """(colour, depth_mm) of the composed frame through the camera model (module doc, step 4)."""
    color = bg.color.astype(np.float32)
    for k, i in enumerate(inst):
        sel = front == k
        color[sel] = i.color[sel]
    gain = rng.uniform(*lighting.brightness) * rng.uniform(*lighting.white_balance, size=3)
    color = np.clip(np.rint(color * gain.astype(np.float32)), 0, 255).astype(np.uint8)
    color = noise.color(color, 1, rng)[0]
    shown = front >= 0
    clean = np.where(shown, z_front, bg.depth_mm.astype(np.float32) * np.float32(1e-3))
    noisy = noise.depth(clean, 1, rng, color=color)[0]
    depth = bg.depth_mm.copy()
    depth[shown] = noisy[shown]
    outline = _core.dilate_mask(np.ascontiguousarray(shown), 1) & ~shown
    depth[outline & (noisy == 0)] = 0  # edge holes of the objects' outlines
    return color, depth


# ----------------------------------------------------------------------------- the generator


def synthesize_scenes(
    meshes: Mapping[int, Mesh],
    n: int,
    *,
    output: PathLike,
    backgrounds: Optional[Sequence[Background]] = None,
    images_per_scene: int = 5,
    objects_per_image: Union[int, Tuple[int, int]] = (1, 4),
    distance: Union[float, Tuple[float, float]] = (0.8, 1.8),
    spread: float = 0.1,
    min_visib_fract: float = 0.1,
    brightness: Union[float, Tuple[float, float]] = (0.7, 1.3),
    white_balance: Union[float, Tuple[float, float]] = (0.9, 1.1),
    ambient: Union[float, Tuple[float, float]] = (0.4, 0.8),
    light_angle_deg: float = 60.0,
    noise: NoiseModel = SCENE_NOISE,
    rest_axes: Optional[Mapping[int, Sequence[Sequence[float]]]] = None,
    symmetries: Optional[Mapping[int, Mapping]] = None,
    seed: int = 0,
    overwrite: bool = False,
    progress: Optional[bool] = None,
) -> List[Path]:
    """Write ``n`` BOP scenes of ``images_per_scene`` images each into ``output`` and return
    the scene folders (``output/000000``, ...). The module doc describes the generation.

    ``meshes``: ``{obj_id: Mesh}`` in metres (ids >= 1). ``backgrounds``: the frames the
    scenes use in turn (scene ``s`` uses ``backgrounds[s % len]``); default: the eight
    bundled ones. ``objects_per_image``: a count or a (min, max) range. ``distance``:
    range (metres) of the camera's distance to the first object's resting point.
    ``spread`` (metres): the other objects rest at most this far from touching the first.
    ``min_visib_fract``: instances less visible are left out. ``brightness``,
    ``white_balance``, ``ambient``: ranges drawn uniformly per image (gains; the ambient
    share of the shading); ``light_angle_deg``: the light's largest angle from the plane's
    normal. ``noise``: the sensor model. ``rest_axes``: ``{obj_id: [model-frame axis, ...]}``
    that may point up (default: +-x, +-y, +-z). ``symmetries``: ``{obj_id: {"symmetries_discrete":
    ..., "symmetries_continuous": ...}}`` in BOP's units, copied into ``models_info.json``.
    ``overwrite``: write into a non-empty ``output``. ``progress``: a bar on stderr (None:
    only on a terminal). Bad arguments raise ``ValueError`` naming the argument.

    Guidance for evaluating (do not test only on the settings you trained with): vary
    ``distance`` and the lighting ranges, and use background frames other than the ones
    the estimator was tuned on.
    """
    mesh_map = checked_meshes(meshes)
    ids = sorted(mesh_map)
    n_scenes = as_count(n, "n", 1)
    n_images = as_count(images_per_scene, "images_per_scene", 1)
    if isinstance(objects_per_image, numbers.Integral) and not isinstance(objects_per_image, bool):
        objects_per_image = (int(objects_per_image), int(objects_per_image))
    lo, hi = interval(objects_per_image, "objects_per_image", 1, 100)
    if lo != int(lo) or hi != int(hi):
        raise ValueError(f"objects_per_image: expected whole numbers, got {objects_per_image!r}")
    count_range = (int(lo), int(hi))
    dist = interval(distance, "distance", 0.05, 20.0, "metres")
    spread_m = as_positive(spread, "spread", "metres")
    vis = interval(min_visib_fract, "min_visib_fract", 0.0, 1.0)[0]
    lighting = _Lighting(
        brightness=interval(brightness, "brightness", 0.0, 10.0),
        white_balance=interval(white_balance, "white_balance", 0.0, 10.0),
        ambient=interval(ambient, "ambient", 0.0, 1.0),
        light_angle=math.radians(interval(light_angle_deg, "light_angle_deg", 0.0, 90.0, "degrees")[0]),
    )
    if not isinstance(noise, NoiseModel):
        raise ValueError(f"noise: expected a posemotion.render.NoiseModel, got {type(noise).__name__}")
    axes = checked_rest_axes(rest_axes, ids)
    sym = checked_symmetries(symmetries, ids)
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"seed: expected a non-negative integer, got {seed!r}")
    bgs = checked_backgrounds(backgrounds)
    root = checked_output(output, bool(overwrite))

    # the support plane and the candidate resting points of every background used
    used = sorted({s % len(bgs) for s in range(n_scenes)})
    planes: Dict[int, SupportPlane] = {}
    points: Dict[int, np.ndarray] = {}
    for b in used:
        planes[b] = find_support_plane(bgs[b])
        _, X = plane_pixels(planes[b], bgs[b].K)
        r = np.linalg.norm(X, axis=1)
        points[b] = X[(r >= dist[0]) & (r <= dist[1])]
        if len(points[b]) == 0:
            raise ValueError(
                f"distance: background {bgs[b].name} shows no support plane between {dist[0]:g} and {dist[1]:g} m "
                f"(its plane is seen at {r.min():.2f}-{r.max():.2f} m)"
                if len(r)
                else f"backgrounds: {bgs[b].name} has no usable support-plane pixels"
            )

    t0 = time.perf_counter()
    root.mkdir(parents=True, exist_ok=True)
    bop_writer.write_models(root / "models", mesh_map, sym)
    bop_writer.write_camera(root / "camera.json", bgs[used[0]].K, bgs[used[0]].size)
    scenes = []
    instances = 0
    bar = progress_bar(n_scenes * n_images, "synthesize", enabled=progress)
    try:
        for s in range(n_scenes):
            b = s % len(bgs)
            bg, plane = bgs[b], planes[b]
            scene_dir = root / f"{s:06d}"
            for sub in ("rgb", "depth", "mask", "mask_visib"):
                (scene_dir / sub).mkdir(parents=True, exist_ok=True)
            cams, gts, infos = {}, {}, {}
            for image_id in range(n_images):
                rng = np.random.default_rng([int(seed), s, image_id])
                inst, front, z_front = _layout(
                    mesh_map, ids, count_range, bg, plane, points[b], spread_m, axes, lighting, vis, rng
                )
                color, depth = _camera_image(bg, inst, front, z_front, lighting, noise, rng)
                masks = [i.depth > 0 for i in inst]
                visible = [front == k for k in range(len(inst))]
                bop_writer.write_image(scene_dir, image_id, color, depth)
                bop_writer.write_masks(scene_dir, image_id, masks, visible)
                cams[image_id] = bg.K
                gts[image_id] = [bop_writer.gt_entry(i.placement.obj_id, i.placement.T_cam_obj) for i in inst]
                infos[image_id] = [_gt_info(i, m, v, depth) for i, m, v in zip(inst, masks, visible)]
                instances += len(inst)
                log.debug("scene %d image %d (%s): %d objects", s, image_id, bg.name, len(inst))
                bar.update(1)
            bop_writer.write_scene_files(scene_dir, cams, gts, infos)
            scenes.append(scene_dir)
    finally:
        bar.close()
    log.info(
        "synthesized %d scenes, %d images, %d instances in %s (%.2f s)",
        n_scenes,
        n_scenes * n_images,
        instances,
        root,
        time.perf_counter() - t0,
    )
    return scenes


def _layout(mesh_map, ids, count_range, bg, plane, points, spread, axes, lighting, vis, rng):
    """Lay out and compose one image, again while it keeps too few instances."""
    lo, hi = count_range
    for _ in range(MAX_LAYOUTS):
        k = int(rng.integers(lo, hi + 1))
        chosen = [int(i) for i in rng.choice(ids, size=k, replace=k > len(ids))]
        placements = place_objects(mesh_map, chosen, plane.normal, points, spread, axes, rng)
        inst, front, z_front = _compose(mesh_map, placements, bg, plane, lighting, vis, rng)
        if len(inst) >= lo:
            return inst, front, z_front
    raise ValueError(
        f"objects_per_image: no layout on background {bg.name} kept {lo} objects without overlap and "
        f"at least {vis:g} visible (min_visib_fract) "
        f"in {MAX_LAYOUTS} tries (lower objects_per_image or min_visib_fract, or widen spread or distance)"
    )


def _gt_info(inst: _Instance, mask: np.ndarray, visible: np.ndarray, depth_mm: np.ndarray) -> dict:
    ys, xs = np.nonzero(visible)
    n_visib = int(len(xs))
    return {
        "bbox_obj": inst.bbox_obj,
        "bbox_visib": bop_writer.bop_box(xs, ys),
        "px_count_all": inst.px_count_all,
        "px_count_valid": int(np.count_nonzero(depth_mm[mask] > 0)),
        "px_count_visib": n_visib,
        "visib_fract": n_visib / inst.px_count_all if inst.px_count_all else 0.0,
    }
