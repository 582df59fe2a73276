"""Generated RGB-D benchmark of the 8 LM-O objects in known-instances mode: posemotion's
estimator (colour gradients + depth normals, ICP) beside OpenCV's ``cv2.linemod`` with
templates from the same renders.

**Data** (``pm.datasets.synthesize_scenes``, cached): the 8 models of
tests/data/lmo_sample/models (millimetres, loaded with scale 0.001; the symmetries of its
``models_info.json``, so objects 10 and 11 are scored with ADD-S) resting on the support
plane of the 8 bundled real RGB-D background frames (scene ``s`` uses background ``s mod
8``), on any of the six faces of their box (the generator's default) or, with ``--upright``,
standing on their model z axis as LINEMOD's objects stood on their capture table.
``--scenes`` x ``--images-per-scene`` images (default 40 x 5 = 200), 2 to 4 objects per
image, every instance at least half visible (``min_visib_fract`` 0.5; less visible ones are
left out by the generator), the first object's resting point at a camera distance drawn
uniformly from ``--distance`` (default 0.65-1.3 m), the generator's lighting and camera
jitter (brightness gain 0.7-1.3, per-channel white balance 0.9-1.1, ambient share 0.4-0.8,
light within 60 degrees of the plane's normal) and its Kinect-like colour and depth noise.

**Not seen in training**: the templates are rendered on an empty background (the object
alone), so every background of the benchmark is unseen; they are rendered at the fixed
radii ``--radii`` (default 0.8 and 1.1 m), while the scenes' distances are continuous, so
almost no object is seen at a trained distance; lighting, noise and occlusion are not in the
renders either.

**Templates**: ``--templates`` template sets per object (default 1000): Fibonacci
directions over ``--elevation`` (default the whole sphere, -90 to 90 degrees), split evenly over the radii,
each at the in-plane rotations ``--inplane`` (default 0 degrees only; k angles make k times
the sets), rendered with the scenes' camera (``camera.json``, 640 x 480) by
``train_object``. The same views train both detectors below. The objects rest on a plane
with any spin about its normal, so their in-plane roll about the viewing ray is anything; the
script prints how far each instance's roll is from the nearest template's (``roll_to_views``,
after turning the instance's ray onto the optical axis): with in-plane 0 alone most instances
are tens of degrees away, which the estimator's roll estimate would have to cover.

**Rows** (each object's annotated count per image is the target, BOP's task since 2019):

- posemotion: one ``Detector(modalities=("color_gradient", "depth_normal"))``;
  ``PoseEstimator(det, meshes, max_matches=100)``, ``estimate(color, depth, K,
  targets={class_id: n})`` with depth (refinement by ICP, the default when depth is given).
- OpenCV LINE-2D (``cv2.linemod``, colour gradients only). OpenCV's LINEMOD (gradients +
  normals) cannot be run on the same templates: ``Detector.save_opencv`` refuses the
  ``depth_normal`` modality (and ``load_opencv`` OpenCV's ``DepthNormal``) because the two
  quantise normals differently: posemotion's with the camera intrinsics into 9 labels (8
  directions and frontal), cv::linemod's with a fixed focal length into 8, so a saved normal
  feature would not mean the same to ``cv2.linemod``. The row is therefore a parity-mode
  (``opencv_parity=True``) ``color_gradient`` detector trained on the same views, saved with
  ``save_opencv`` and matched by ``cv2.linemod`` on the colour image in its own process
  (cv2_line2d_match.py). Per target class its best ``n`` matches are kept (LINE-2D has no
  NMS: a match is skipped when its box overlaps a kept one of the class by more than half)
  and made into poses as an OpenCV user would: the matched template's training pose moved
  to the match position (no in-plane roll), the origin depth from the scene depth by eq.
  3.26 (scene depth under the template's features minus their depth below the origin at
  training, inliers within 15 mm of the median, ``_core.depth_from_features``), no ICP.

**Metrics** (``posemotion.evaluation``, known instances, VSD on): detection (origin inside
the annotated box), ADD(-S) recall at 10 % of the diameter, 2D projection recall at 5 and
10 px, BOP's AR_VSD, AR_MSSD, AR_MSPD and their mean AR; median rotation (degrees) and
translation (mm) errors over the instances that got an estimate; per object and over all
instances. ms/frame: posemotion's whole ``estimate()`` call; OpenCV's ``match`` plus making
its poses. Issue 15's acceptance: ADD(-S) recall >= 0.90 (posemotion, all instances).

    .venv/bin/python tests/benchmarks/bench_generated.py [--scenes 40] [--images-per-scene 5]
        [--templates 1000] [--radii 0.8 1.1] [--inplane 0] [--distance 0.65 1.3] [--cache DIR]
        [--workers N]

``--cache``: where scenes and detectors are kept, each keyed on the settings that shape it
(default: posemotion-bench-generated in the system's temporary folder). ``--workers N``:
evaluate on a local Dask cluster of N processes (needs ``posemotion[distributed]``). The
cv2 side runs with ``$POSEMOTION_CV2_PYTHON`` (default: this interpreter).
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import os
import tempfile
import time
from pathlib import Path
from typing import Dict, List, Mapping, Sequence, Tuple

import numpy as np

import posemotion as pm
from posemotion import _core
from posemotion.app.detector_cache import cached_detector
from posemotion.evaluation import evaluate, evaluate_results
from posemotion.evaluation.bop_results import BopEstimate
from posemotion.geometry import rodrigues
from posemotion.linemod import Detector
from posemotion.pose import PoseEstimator
from posemotion.pose.templates import TemplateGeometry, template_geometry
from posemotion.render import sample_views
from posemotion.training import train_object

HERE = Path(__file__).resolve().parent
MODELS = HERE.parent / "data" / "lmo_sample" / "models"
#: LINEMOD similarity threshold of both rows (percent).
THRESHOLD = 80.0
#: Inlier tolerance of the OpenCV row's origin depth (eq. 3.26), millimetres.
DEPTH_TOLERANCE_MM = 15.0
#: Image ids of the pooled scenes: scene * IMAGE_STRIDE + image id within the scene.
IMAGE_STRIDE = 100000
OBJECTS_PER_IMAGE = (2, 4)
MIN_VISIB_FRACT = 0.5
SEED = 0


def settings_key(settings: Mapping) -> str:
    """16 hex digits of SHA-256 over the settings (as sorted JSON)."""
    return hashlib.sha256(json.dumps(settings, sort_keys=True).encode()).hexdigest()[:16]


def class_name(obj_id: int) -> str:
    return f"obj_{int(obj_id):06d}"


# ----------------------------------------------------------------------------- data


class GeneratedScenes:
    """The generated BOP scenes as one data set for ``evaluate``: frames of every scene, image
    ids ``scene * IMAGE_STRIDE + image``; meshes, model points (metres) and models_info from the shared
    ``models/`` folder."""

    def __init__(self, folders: Sequence[Path]):
        self.scenes = [pm.datasets.BopScene(f) for f in folders]
        self.image_ids = [s * IMAGE_STRIDE + i for s, sc in enumerate(self.scenes) for i in sc.image_ids]
        self.objects = sorted({o for sc in self.scenes for o in sc.objects})

    def __len__(self) -> int:
        return len(self.image_ids)

    def __getitem__(self, index: int) -> pm.datasets.Frame:
        image_id = self.image_ids[index]
        frame = self.scenes[image_id // IMAGE_STRIDE].frame(image_id % IMAGE_STRIDE)
        return dataclasses.replace(frame, image_id=image_id)

    def __iter__(self):
        return (self[i] for i in range(len(self)))

    def color_path(self, image_id: int) -> Path:
        scene = self.scenes[image_id // IMAGE_STRIDE]
        return scene._image_file(scene.rgb_dir, image_id % IMAGE_STRIDE)

    @property
    def models_info(self):
        return self.scenes[0].models_info

    def model_path(self, obj_id: int) -> Path:
        return self.scenes[0].model_path(obj_id)

    def model_points(self, obj_id: int) -> np.ndarray:
        return self.scenes[0].model_points(obj_id)


def lmo_models() -> Tuple[Dict[int, pm.Mesh], Dict[int, dict]]:
    """The LM-O meshes in metres and their BOP symmetries."""
    info = json.loads((MODELS / "models_info.json").read_text())
    meshes = {int(k): pm.Mesh.load(MODELS / f"obj_{int(k):06d}.ply", scale=0.001) for k in sorted(info, key=int)}
    symmetries = {}
    for key, entry in info.items():
        sym = {k: v for k, v in entry.items() if k.startswith("symmetries_")}
        if sym:
            symmetries[int(key)] = sym
    return meshes, symmetries


def generated_scenes(args, cache: Path) -> Tuple[GeneratedScenes, float]:
    """The benchmark's scenes (generated into the cache unless already there) and the seconds
    generating took (0 when cached)."""
    settings = {
        "version": 1,
        "scenes": args.scenes,
        "images_per_scene": args.images_per_scene,
        "objects_per_image": list(OBJECTS_PER_IMAGE),
        "distance": list(args.distance),
        "min_visib_fract": MIN_VISIB_FRACT,
        "seed": SEED,
        "upright": bool(args.upright),
        "models": hashlib.sha256(b"".join(p.read_bytes() for p in sorted(MODELS.iterdir()))).hexdigest(),
    }
    folder = cache / f"scenes-{settings_key(settings)}"
    marker = folder / "benchmark_settings.json"
    folders = [folder / f"{s:06d}" for s in range(args.scenes)]
    if marker.is_file():
        return GeneratedScenes(folders), 0.0
    meshes, symmetries = lmo_models()
    t = time.perf_counter()
    pm.datasets.synthesize_scenes(
        meshes,
        args.scenes,
        output=folder,
        images_per_scene=args.images_per_scene,
        objects_per_image=OBJECTS_PER_IMAGE,
        distance=tuple(args.distance),
        min_visib_fract=MIN_VISIB_FRACT,
        symmetries=symmetries,
        rest_axes={o: [[0.0, 0.0, 1.0]] for o in meshes} if args.upright else None,
        seed=SEED,
        overwrite=True,
    )
    seconds = time.perf_counter() - t
    marker.write_text(json.dumps(settings, indent=1))
    return GeneratedScenes(folders), seconds


# ----------------------------------------------------------------------------- training


def training_views(args) -> np.ndarray:
    """The training poses T_cam_obj (N, 4, 4) of every object (module doc, templates)."""
    n = max(1, args.templates // len(args.radii))
    return sample_views(n=n, radius=list(args.radii), elevation=tuple(args.elevation), inplane=list(args.inplane))


def roll_to_views(T_cam_obj: np.ndarray, views: np.ndarray) -> float:
    """|In-plane roll| (degrees) of the pose ``T_cam_obj`` about its viewing ray from the
    nearest of ``views`` (training poses looking at the object origin): the pose's rotation is
    first turned so that its origin ray is the optical axis (as ``pose_from_match`` does the
    other way), the views of the nearest viewing direction are compared by their rotation about
    the optical axis, the smallest |roll| kept."""
    t = T_cam_obj[:3, 3]
    ray = t / np.linalg.norm(t)
    axis = np.cross(ray, [0.0, 0.0, 1.0])
    s = float(np.linalg.norm(axis))
    R = T_cam_obj[:3, :3]
    if s > 1e-12:
        R = rodrigues(axis / s, float(np.arctan2(s, ray[2]))) @ R
    camera = -R.T @ [0.0, 0.0, 1.0]  # the direction towards the camera, object frame
    towards = -np.einsum("nji,nj->ni", views[:, :3, :3], views[:, :3, 3])
    towards /= np.linalg.norm(towards, axis=1, keepdims=True)
    cos = towards @ camera
    best = np.nonzero(cos >= cos.max() - 1e-9)[0]
    D = np.einsum("ij,nkj->nik", R, views[best, :3, :3])  # R @ R_view^T
    rolls = np.degrees(np.arctan2(D[:, 1, 0] - D[:, 0, 1], D[:, 0, 0] + D[:, 1, 1]))
    return float(np.min(np.abs(rolls)))


def trained_detector(name, ds, args, cache: Path, **detector_args) -> Tuple[Detector, float]:
    """A detector of every object over the benchmark's views (cached) and the seconds its
    training took (0 when read from the cache)."""
    frame = ds[0]
    K = frame.K
    H, W = frame.color.shape[:2]
    modalities = detector_args["modalities"]
    settings = {
        "version": 1,
        "templates": args.templates,
        "radii": list(args.radii),
        "inplane": list(args.inplane),
        "size": [W, H],
        "elevation": list(args.elevation),
        "detector": {k: list(v) if isinstance(v, tuple) else v for k, v in detector_args.items()},
    }
    took = [0.0]

    def train() -> Detector:
        t = time.perf_counter()
        views = training_views(args)
        det = Detector(
            modalities=modalities, num_threads=2, **{k: v for k, v in detector_args.items() if k != "modalities"}
        )
        for obj in ds.objects:
            mesh = pm.Mesh.load(ds.model_path(obj), scale=0.001)
            train_object(det, mesh, class_name(obj), K, (W, H), views, progress=False)
        took[0] = time.perf_counter() - t
        return det

    paths = [ds.model_path(o) for o in ds.objects]
    det = cached_detector(name, settings, K, paths, train, cache)
    return det, took[0]


# ----------------------------------------------------------------------------- posemotion


class KnownInstances:
    """``estimate(color, depth, K, targets={obj_id: n})`` of a PoseEstimator over classes
    ``obj_XXXXXX``, as the dicts ``evaluate`` takes (picklable for Dask workers)."""

    def __init__(self, estimator: PoseEstimator):
        self.estimator = estimator

    def __call__(self, color, depth, K, targets=None):
        known = None if targets is None else {class_name(o): int(n) for o, n in targets.items()}
        return [
            {"obj_id": int(h.class_id[4:]), "T_cam_obj": h.T_cam_obj, "score": h.score}
            for h in self.estimator.estimate(color, depth, K, targets=known)
        ]


# ----------------------------------------------------------------------------- OpenCV


def overlap(a, b) -> float:
    """Intersection over the smaller box of two (x, y, w, h) boxes."""
    w = min(a[0] + a[2], b[0] + b[2]) - max(a[0], b[0])
    h = min(a[1] + a[3], b[1] + b[3]) - max(a[1], b[1])
    return max(w, 0) * max(h, 0) / max(min(a[2] * a[3], b[2] * b[3]), 1)


def best_matches(matches, wanted: Mapping[str, int], box_size, max_overlap: float = 0.5):
    """Per class of ``wanted`` ({class_id: n}) its best ``n`` of ``matches`` ([class_id,
    template_id, x, y, similarity], any order) by similarity, a match skipped when its box
    overlaps a kept one of the class by more than ``max_overlap`` (intersection over the
    smaller box). ``box_size(class_id, template_id)`` -> (width, height) in pixels. Returns
    [(class_id, template_id, x, y, similarity)], best first within each class."""
    out = []
    kept: Dict[str, List[tuple]] = {c: [] for c in wanted}
    for cls, tid, x, y, sim in sorted(matches, key=lambda m: -m[4]):
        if cls not in kept or len(kept[cls]) >= wanted[cls]:
            continue
        box = (x, y, *box_size(cls, tid))
        if any(overlap(box, b) > max_overlap for b in kept[cls]):
            continue
        kept[cls].append(box)
        out.append((cls, tid, x, y, sim))
    return out


def opencv_pose(g: TemplateGeometry, x: float, y: float, K, depth_mm, tolerance_mm: float = DEPTH_TOLERANCE_MM):
    """T_cam_obj (4x4, metres) of a match with box corner (x, y) (pixels) as an OpenCV user
    makes it: the template's training pose moved to the match position, no in-plane roll;
    the origin depth by eq. 3.26 from ``depth_mm`` (HxW uint16 millimetres, 0 = none) under
    the template's features, or, when none has a scene depth, the template's distance."""
    z = float("nan")
    if depth_mm is not None and len(g.depth_xy):
        H, W = depth_mm.shape
        u = np.rint(g.depth_xy[:, 0] + x).astype(np.int64)
        v = np.rint(g.depth_xy[:, 1] + y).astype(np.int64)
        inside = (u >= 0) & (u < W) & (v >= 0) & (v < H)
        zs = np.zeros(len(u))
        zs[inside] = depth_mm[v[inside], u[inside]]
        if np.any(zs > 0):
            z = _core.depth_from_features(zs, g.depth_mm, 1000.0 * g.T_cam_obj[2, 3], tolerance_mm).z
    return _core.pose_from_match(g.view, float(x), float(y), K, 0.0, g.pivot, z)


def opencv_line2d(ds: GeneratedScenes, det: Detector, work: Path) -> Tuple[List[BopEstimate], str]:
    """OpenCV LINE-2D estimates of every frame (the module doc) and cv2's version."""
    from cv2_line2d_client import match_line2d, opencv_template_ids  # beside this script

    global_id = opencv_template_ids(det)
    folder = work / "line2d"
    det.save_opencv(str(folder))
    frames = [(ds.color_path(i), targets) for i, targets in zip(ds.image_ids, _targets(ds))]
    answer = match_line2d(folder, THRESHOLD, frames, work)
    geometry: Dict[int, TemplateGeometry] = {}
    infos: Dict[int, dict] = {}

    def info(cls, tid):
        gid = global_id[(cls, tid)]
        if gid not in infos:
            infos[gid] = det.template_info(gid)
        return infos[gid]

    out = []
    for frame, wanted, res in zip(ds, _targets(ds), answer["frames"]):
        t = time.perf_counter()
        poses = []
        for cls, tid, x, y, sim in best_matches(
            res["matches"], wanted, lambda c, i: (info(c, i)["width"], info(c, i)["height"])
        ):
            gid = global_id[(cls, tid)]
            if gid not in geometry:
                geometry[gid] = template_geometry(det, gid)
            poses.append((int(cls[4:]), sim / 100.0, opencv_pose(geometry[gid], x, y, frame.K, frame.depth)))
        seconds = res["seconds"] + time.perf_counter() - t
        out += [BopEstimate(0, frame.image_id, obj, s, T, seconds) for obj, s, T in poses]
    return out, answer["version"]


def _targets(ds: GeneratedScenes):
    """{class_id: annotated count} of every frame, in frame order (ground truth only)."""
    for scene in ds.scenes:
        for image_id in scene.image_ids:
            wanted: Dict[str, int] = {}
            for g in scene.ground_truth(image_id):
                wanted[class_name(g.obj_id)] = wanted.get(class_name(g.obj_id), 0) + 1
            yield wanted


# ----------------------------------------------------------------------------- tables


def _f(x: float, digits: int) -> str:
    return f"{x:.{digits}f}" if np.isfinite(x) else "-"


HEADER = (
    "| {first} | metric | n | detected | ADD(-S) 10 % | Proj 5 px | Proj 10 px | AR_VSD | AR_MSSD | AR_MSPD | AR "
    "| med rot deg | med trans mm | ms/frame |\n"
    "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
)


def table_row(label: str, s) -> str:
    cells = [
        label,
        s.metric,
        str(s.instances),
        _f(s.detection_recall, 3),
        _f(s.recall_add, 3),
        _f(s.recall_proj_2d, 3),
        _f(s.recall_proj_2d_loose, 3),
        _f(s.ar_vsd, 3),
        _f(s.ar_mssd, 3),
        _f(s.ar_mspd, 3),
        _f(s.ar, 3),
        _f(s.median_rotation_error_deg, 1),
        _f(s.median_translation_error_mm, 1),
        _f(s.mean_time_per_frame_ms, 0),
    ]
    return "| " + " | ".join(cells) + " |"


def per_object_table(result) -> str:
    rows = [table_row("all" if s.obj_id == "all" else f"obj {s.obj_id}", s) for s in result.summaries()]
    return "\n".join([HEADER.format(first="object"), *rows])


# ----------------------------------------------------------------------------- main


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=40, help="scenes (one background each; default 40)")
    ap.add_argument("--images-per-scene", type=int, default=5, help="images per scene (default 5)")
    ap.add_argument("--templates", type=int, default=1000, help="template sets per object (default 1000)")
    ap.add_argument("--radii", type=float, nargs="+", default=[0.8, 1.1], help="template radii, m (default 0.8 1.1)")
    ap.add_argument(
        "--inplane", type=float, nargs="+", default=[0.0], help="template in-plane rotations, degrees (default 0)"
    )
    ap.add_argument(
        "--distance", type=float, nargs=2, default=[0.65, 1.3], help="scene camera distance range, m (0.65 1.3)"
    )
    ap.add_argument(
        "--upright",
        action="store_true",
        help="objects rest on their model z axis (LINEMOD's objects stand so on their table); default: any face",
    )
    ap.add_argument(
        "--elevation", type=float, nargs=2, default=[-90.0, 90.0], help="template elevation range, deg (-90 90)"
    )
    ap.add_argument("--cache", type=Path, default=Path(tempfile.gettempdir()) / "posemotion-bench-generated")
    ap.add_argument("--workers", type=int, default=None, help="evaluate on a local Dask cluster of N processes")
    args = ap.parse_args()
    if args.scenes < 1 or not 1 <= args.images_per_scene < IMAGE_STRIDE or args.templates < 1:
        ap.error("--scenes, --images-per-scene and --templates: expected positive counts")
    if not -90 <= args.elevation[0] < args.elevation[1] <= 90:
        ap.error("--elevation: expected an increasing range within -90 to 90 degrees")
    if min(args.radii) <= 0 or not 0 < args.distance[0] <= args.distance[1]:
        ap.error("--radii, --distance: expected positive distances (an increasing range)")
    start = time.perf_counter()
    args.cache.mkdir(parents=True, exist_ok=True)

    ds, t_gen = generated_scenes(args, args.cache)
    n_instances = sum(len(sc.ground_truth(i)) for sc in ds.scenes for i in sc.image_ids)
    visib = [
        g.visib_fract for sc in ds.scenes for i in sc.image_ids for g in sc.ground_truth(i) if g.visib_fract is not None
    ]
    views = training_views(args)
    rolls = np.array(
        [roll_to_views(g.T_cam_obj, views) for sc in ds.scenes for i in sc.image_ids for g in sc.ground_truth(i)]
    )
    det, t_train = trained_detector(
        "bench-generated-linemod", ds, args, args.cache, modalities=("color_gradient", "depth_normal")
    )
    line2d, t_train_cv = trained_detector(
        "bench-generated-line2d", ds, args, args.cache, modalities=("color_gradient",), opencv_parity=True
    )
    threads = 1 if args.workers else 2
    det.num_threads = threads
    meshes = {class_name(o): pm.Mesh.load(ds.model_path(o), scale=0.001) for o in ds.objects}

    t = time.perf_counter()
    est = KnownInstances(PoseEstimator(det, meshes, max_matches=100))
    result_pm = evaluate(ds, est, known_instances=True, compute_vsd=True, workers=args.workers)
    t_pm = time.perf_counter() - t
    t = time.perf_counter()
    with tempfile.TemporaryDirectory() as work:
        estimates, cv_version = opencv_line2d(ds, line2d, Path(work))
    result_cv = evaluate_results(ds, estimates, compute_vsd=True, workers=args.workers)
    t_cv = time.perf_counter() - t

    def seconds(x: float) -> str:
        return f"{x:.1f} s" if x > 0 else "read from the cache"

    print("## Generated RGB-D benchmark, LM-O objects, known instances\n")
    print(
        f"- data: {args.scenes} scenes x {args.images_per_scene} images = {len(ds)} RGB-D images (640 x 480), "
        f"{n_instances} instances of objects {ds.objects}; {OBJECTS_PER_IMAGE[0]}-{OBJECTS_PER_IMAGE[1]} objects "
        f"per image, visible fraction >= {MIN_VISIB_FRACT:g} (median {np.median(visib):.2f}), camera distance "
        f"{args.distance[0]:g}-{args.distance[1]:g} m, 8 bundled real backgrounds, seed {SEED}; generated: "
        f"{seconds(t_gen)}"
    )
    print(
        f"- templates: {len(views)} per object ({max(1, args.templates // len(args.radii))} Fibonacci directions "
        f"over elevation {args.elevation[0]:g} to {args.elevation[1]:g} deg x radii "
        f"{', '.join(f'{r:g}' for r in args.radii)} m x in-plane "
        f"{', '.join(f'{a:g}' for a in args.inplane)} deg), rendered without background; posemotion detector "
        f"(color_gradient + depth_normal): {det.num_templates()} template sets, "
        f"trained in {seconds(t_train)}; parity LINE-2D detector: {line2d.num_templates()}, {seconds(t_train_cv)}"
    )
    print(
        f"- in-plane roll of the instances from the nearest template: median {np.median(rolls):.0f} deg; within "
        f"10 / 20 / 30 deg: {np.mean(rolls <= 10):.2f} / {np.mean(rolls <= 20):.2f} / {np.mean(rolls <= 30):.2f}"
    )
    print(
        f"- LINEMOD threshold {THRESHOLD:g} %; matcher threads {threads}; workers {args.workers or 'none'}; "
        f"OpenCV {cv_version}; cache {args.cache}"
    )
    print(
        f"- machine: {os.cpu_count()} cores, load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}; "
        f"posemotion row (estimate + scoring) {t_pm:.0f} s, OpenCV row (match + poses + scoring) {t_cv:.0f} s\n"
    )
    print("### Overall\n")
    print(HEADER.format(first="method"))
    print(table_row("posemotion (gradients + normals, ICP)", result_pm.summaries()[-1]))
    print(table_row(f"OpenCV {cv_version} LINE-2D + depth (cv2.linemod)", result_cv.summaries()[-1]))
    s = result_pm.summaries()[-1]
    verdict = "met" if s.recall_add >= 0.9 else "not met"
    print(
        f"\nIssue 15 acceptance (posemotion ADD(-S) recall >= 0.90): {s.recall_add:.3f}, {verdict}; BOP AR {s.ar:.3f}"
    )
    print("\n### posemotion, per object\n")
    print(per_object_table(result_pm))
    print(f"\n### OpenCV {cv_version} LINE-2D + depth, per object\n")
    print(per_object_table(result_cv))
    print(f"\ntotal run time: {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
