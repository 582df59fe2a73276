"""Known-instances mode (BOP's task): estimate(..., targets={class_id: n})."""

from pathlib import Path

import numpy as np
import pytest

import posemotion as pm
from posemotion import linemod

DATA = Path(__file__).resolve().parents[2] / "data" / "lmo_sample"
K = np.array([[572.4114, 0.0, 325.2611], [0.0, 573.57043, 242.04899], [0.0, 0.0, 1.0]])
SIZE = (640, 480)


@pytest.fixture(scope="module")
def two_classes():
    meshes = {
        "ape": pm.Mesh.load(DATA / "models" / "obj_000001.ply", scale=0.001),
        "cat": pm.Mesh.load(DATA / "models" / "obj_000006.ply", scale=0.001),
    }
    views = pm.sample_views(n=40, radius=0.6, elevation=(20.0, 70.0))
    det = linemod.Detector(modalities=("color_gradient",))
    for name, mesh in meshes.items():
        pm.train_object(det, mesh, name, K=K, size=SIZE, views=views, progress=False)
    return det, meshes, views


def _shifted(T, dx_m):
    """``T`` moved sideways in the camera frame by ``dx_m`` metres."""
    out = T.copy()
    out[0, 3] += dx_m
    return out


def _compose(items):
    """One frame with every (mesh, T_cam_obj) rendered over black, nearest surface wins."""
    color = np.zeros((SIZE[1], SIZE[0], 3), np.uint8)
    zbuf = np.full((SIZE[1], SIZE[0]), np.inf)
    for mesh, T in items:
        r = pm.render(mesh, T, K, SIZE)
        m = (r.mask > 0) & (r.depth < zbuf)
        color[m], zbuf[m] = r.color[m], r.depth[m]
    return color


def _near(h, T, mesh, tol=0.25):
    return np.linalg.norm(h.T_cam_obj[:3, 3] - T[:3, 3]) < tol * mesh.diameter


def test_each_listed_class_keeps_its_own_candidates(two_classes):
    det, meshes, views = two_classes
    T_ape, T_cat = _shifted(views[7], -0.09), _shifted(views[12], 0.09)
    color = _compose([(meshes["ape"], T_ape), (meshes["cat"], T_cat)])
    est = pm.PoseEstimator(det, meshes, threshold=80.0, max_matches=1, max_align=1)
    open_world = est.estimate(color, None, K)
    assert len({h.class_id for h in open_world}) == 1  # one match: the other class is crowded out
    known = est.estimate(color, None, K, targets={"ape": 1, "cat": 1})
    assert sorted(h.class_id for h in known) == ["ape", "cat"]
    by_class = {h.class_id: h for h in known}
    assert _near(by_class["ape"], T_ape, meshes["ape"]) and _near(by_class["cat"], T_cat, meshes["cat"])
    assert [h.score for h in known] == sorted((h.score for h in known), reverse=True)


def test_n_instances_of_one_class(two_classes):
    det, meshes, views = two_classes
    T_left, T_right = _shifted(views[7], -0.1), _shifted(views[7], 0.1)
    color = _compose([(meshes["ape"], T_left), (meshes["ape"], T_right)])
    est = pm.PoseEstimator(det, meshes, threshold=80.0)
    two = est.estimate(color, None, K, targets={"ape": 2})
    assert len(two) == 2 and all(h.class_id == "ape" for h in two)
    assert sum(_near(h, T_left, meshes["ape"]) for h in two) == 1
    assert sum(_near(h, T_right, meshes["ape"]) for h in two) == 1
    one = est.estimate(color, None, K, targets={"ape": 1})
    assert len(one) == 1 and one[0].score == two[0].score
    stages = est.estimate_stages(color, None, K, edge_refine=(0,), targets={"ape": 2})[0]
    assert [h.score for h in stages] == [h.score for h in two]


@pytest.mark.parametrize(
    "targets, needle",
    [
        ({"dog": 1}, "class 'dog' has no templates"),
        ({"ape": 0}, r"targets\['ape'\]: expected a count >= 1"),
        ({"ape": 1.5}, r"targets\['ape'\]"),
        ({"ape": True}, r"targets\['ape'\]"),
        ({}, "non-empty"),
        (["ape"], "mapping"),
    ],
)
def test_bad_targets(two_classes, targets, needle):
    det, meshes, _ = two_classes
    est = pm.PoseEstimator(det, meshes)
    color = np.zeros((SIZE[1], SIZE[0], 3), np.uint8)
    with pytest.raises(ValueError, match=needle):
        est.estimate(color, None, K, targets=targets)


def test_targets_and_class_ids_are_exclusive(two_classes):
    det, meshes, _ = two_classes
    color = np.zeros((SIZE[1], SIZE[0], 3), np.uint8)
    with pytest.raises(ValueError, match="targets and class_ids"):
        pm.PoseEstimator(det, meshes).estimate(color, None, K, targets={"ape": 1}, class_ids=["ape"])


class _RecordingDetector:
    """A detector that records the thresholds it is asked to match at."""

    def __init__(self, det):
        self._det, self.thresholds = det, []

    def __getattr__(self, name):
        return getattr(self._det, name)

    def match(self, *args, threshold, **kwargs):
        self.thresholds.append(threshold)
        return self._det.match(*args, threshold=threshold, **kwargs)


def test_verified_known_instances_match_down_to_the_verify_threshold(two_classes):
    det, meshes, views = two_classes
    color = _compose([(meshes["ape"], views[7])])
    depth = np.full((SIZE[1], SIZE[0]), 900, np.uint16)
    est = pm.PoseEstimator(det, meshes, threshold=80.0, verify_threshold=65.0)
    est.detector = rec = _RecordingDetector(det)
    est.estimate(color, depth, K, targets={"ape": 1})  # verified: the lower threshold
    est.estimate(color, None, K, targets={"ape": 1})  # no depth, no verification
    est.estimate(color, depth, K)  # open world
    est.estimate(color, depth, K, targets={"ape": 1}, threshold=90.0)  # given: as given
    assert rec.thresholds == [65.0, 80.0, 80.0, 90.0]
    lower = pm.PoseEstimator(det, meshes, threshold=60.0, verify_threshold=65.0)
    lower.detector = rec = _RecordingDetector(det)
    lower.estimate(color, depth, K, targets={"ape": 1})  # never above the general threshold
    assert rec.thresholds == [60.0]
