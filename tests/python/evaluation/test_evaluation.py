"""The evaluation runner on the LINEMOD-Occluded sample with estimators whose errors are
known exactly: an oracle perturbed by set amounts, one that finds nothing, one that
misses an object, and decoys with lower scores."""

import csv
import io
from pathlib import Path

import numpy as np
import pytest

import posemotion as pm
from posemotion.evaluation import runner as E

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def lmo():
    return pm.datasets.BopScene(ROOT / "tests/data/lmo_sample")


def rot_z(deg):
    a = np.radians(deg)
    R = np.eye(4)
    R[:2, :2] = [[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]
    return R


def along_ray(T, distance):
    """Move the object along its viewing ray: its origin keeps its pixel."""
    out = T.copy()
    out[:3, 3] += distance * T[:3, 3] / np.linalg.norm(T[:3, 3])
    return out


def perturbation_rule(lmo):
    """Frame k (in image-id order) gets case k % 4:
    0 exact; 1 rotated 2 degrees about the object's z axis (ADD <= 0.035 d: correct);
    2 moved 5 mm along its viewing ray (ADD = 5 mm < 0.1 d for every object here: correct);
    3 moved 2 diameters along the ray (ADD and ADD-S >= d: wrong)."""
    index = {image_id: k for k, image_id in enumerate(lmo.image_ids)}
    diam = {o: i.diameter for o, i in lmo.models_info.items()}

    def case(image_id):
        return index[image_id] % 4

    def perturb(image_id, obj_id, T):
        c = case(image_id)
        if c == 0:
            return T
        if c == 1:
            return T @ rot_z(2.0)
        if c == 2:
            return along_ray(T, 0.005)
        return along_ray(T, 2 * diam[obj_id])

    return case, perturb, diam


def test_perturbed_oracle_gives_the_known_recall_and_medians(lmo):
    case, perturb, diam = perturbation_rule(lmo)
    result = E.evaluate(lmo, E.OracleEstimator(lmo, perturb), progress=False, max_model_points=400)
    assert len(result.instances) == sum(len(lmo.ground_truth(i)) for i in lmo.image_ids) == 150
    for obj in lmo.objects:
        cases = [case(i) for i in lmo.image_ids for g in lmo.ground_truth(i) if g.obj_id == obj]
        rot = {0: 0.0, 1: 2.0, 2: 0.0, 3: 0.0}
        trans_mm = {0: 0.0, 1: 0.0, 2: 5.0, 3: 2000 * diam[obj]}
        s = result.summary(obj)
        assert s.instances == len(cases)
        assert s.recall_add == pytest.approx(sum(c != 3 for c in cases) / len(cases))
        assert s.detection_recall == 1.0  # every estimate keeps the origin's pixel
        assert s.median_rotation_error_deg == pytest.approx(np.median([rot[c] for c in cases]), abs=1e-6)
        assert s.median_translation_error_mm == pytest.approx(np.median([trans_mm[c] for c in cases]), abs=1e-6)
        assert s.metric == ("ADD-S" if obj in (10, 11) else "ADD")
    # Per instance: the errors are the set amounts.
    for r in result.instances:
        c = case(r.image_id)
        if c == 2 and r.metric == "ADD":
            assert r.add_error == pytest.approx(0.005, abs=1e-9) and r.correct
        if c == 3:
            assert r.add_error >= diam[r.obj_id] and not r.correct
            assert r.mssd == pytest.approx(2 * diam[r.obj_id], rel=1e-9)
        if c == 0:
            assert r.add_error == pytest.approx(0.0, abs=1e-8) and r.mspd == pytest.approx(0.0, abs=1e-9)
    overall = result.summary("all")
    assert overall.instances == 150
    assert overall.recall_add == pytest.approx(sum(case(r.image_id) != 3 for r in result.instances) / 150)


def test_estimator_that_finds_nothing_scores_zero(lmo, tmp_path):
    result = E.evaluate(lmo, lambda color, depth, K: [], objects=[1, 10], progress=False)
    assert {r.obj_id for r in result.instances} == {1, 10}
    for obj in (1, 10, "all"):
        s = result.summary(obj)
        assert s.recall_add == 0.0 and s.detection_recall == 0.0 and s.ar_mssd == 0.0 and s.ar_mspd == 0.0
        assert np.isnan(s.median_rotation_error_deg) and np.isnan(s.median_translation_error_mm)
    assert "-" in result.table().splitlines()[2]
    path = tmp_path / "r.csv"
    result.to_csv(path)
    rows = list(csv.DictReader(open(path)))
    assert [r["obj_id"] for r in rows] == ["1", "10", "all"]
    assert float(rows[0]["recall_add"]) == 0.0 and rows[0]["instances"] == "20"


def test_missing_object_wrong_ids_and_decoys(lmo, tmp_path):
    class Estimator:
        def __init__(self):
            self.oracle = E.OracleEstimator(lmo)

        def estimate(self, color, depth, K):
            out = []
            for h in self.oracle.estimate(color, depth, K):
                if h.obj_id == 5:
                    continue  # never finds object 5
                decoy = along_ray(h.T_cam_obj, 0.5)
                out.append({"class_id": f"obj_{h.obj_id:06d}", "T_cam_obj": decoy, "score": 0.2})  # worse, lower score
                out.append((h.obj_id, h.T_cam_obj, 0.9))
                out.append(E.Hypothesis(99, h.T_cam_obj, 5.0))  # an object that is not there
            return out

    result = E.evaluate(lmo, Estimator(), objects=[1, 5, 12], progress=False, max_model_points=300)
    assert result.summary(5).recall_add == 0.0 and result.summary(5).detection_recall == 0.0
    for obj in (1, 12):
        assert result.summary(obj).recall_add == 1.0
        assert result.summary(obj).median_translation_error_mm == pytest.approx(0.0, abs=1e-9)
    assert result.summary("all").recall_add == pytest.approx(40 / 60)
    result.to_csv(tmp_path / "i.csv", per_instance=True)
    rows = list(csv.DictReader(open(tmp_path / "i.csv")))
    assert len(rows) == 60 and {r["found"] for r in rows if r["obj_id"] == "5"} == {"False"}
    text = result.recall_table("mspd").to_text()
    assert "MSPD" in text and text.splitlines()[-1].split()[1] == "60"


def test_progress_bar_only_when_asked_or_on_a_terminal(lmo):
    stream = io.StringIO()
    E.evaluate(lmo, lambda c, d, K: [], objects=[1], progress=True, stream=stream)
    assert "20/20" in stream.getvalue() and stream.getvalue().endswith("\n")
    quiet = io.StringIO()
    E.evaluate(lmo, lambda c, d, K: [], objects=[1], progress=None, stream=quiet)  # StringIO is no TTY
    assert quiet.getvalue() == ""


def test_bearing_frame_evaluates_as_a_one_frame_dataset():
    b = pm.datasets.BearingFrame()
    result = E.evaluate(b, E.OracleEstimator(b, lambda i, o, T: along_ray(T, 0.004)), progress=False)
    s = result.summary(1)
    assert s.instances == 1 and s.recall_add == 1.0  # 4 mm < 10 % of the 54.6 mm diameter
    assert s.median_translation_error_mm == pytest.approx(4.0)


@pytest.mark.parametrize(
    "kwargs, estimator, message",
    [
        ({"objects": [2]}, lambda c, d, K: [], "objects: \\[2\\] not annotated"),
        ({}, 42, "estimator: int has no estimate"),
        ({}, lambda c, d, K: 3, "expected a list of hypotheses"),
        ({}, lambda c, d, K: [(1, np.eye(3), 1.0)], "T_cam_obj must be 4x4"),
        ({}, lambda c, d, K: [(1, np.diag([2.0, 1, 1, 1]), 1.0)], "hypothesis 0 T_cam_obj"),
        ({}, lambda c, d, K: [("cup", np.eye(4), 1.0)], "neither an integer"),
        ({}, lambda c, d, K: [object()], "has no obj_id"),
        ({"max_model_points": 0}, lambda c, d, K: [], "max_model_points"),
        ({"min_visib_fract": 2}, lambda c, d, K: [], "min_visib_fract"),
    ],
)
def test_bad_estimators_and_arguments(lmo, kwargs, estimator, message):
    with pytest.raises(ValueError, match=message):
        E.evaluate(lmo, estimator, progress=False, **kwargs)


def test_min_visib_fract_skips_occluded_instances(lmo):
    result = E.evaluate(lmo, lambda c, d, K: [], progress=False, min_visib_fract=0.5)
    expected = sum(1 for i in lmo.image_ids for g in lmo.ground_truth(i) if g.visib_fract >= 0.5)
    assert len(result.instances) == expected < 150


def test_known_instances_tell_the_estimator_each_frames_objects(lmo):
    seen = []

    class Recorder:
        def __init__(self):
            self.oracle = E.OracleEstimator(lmo)

        def estimate(self, color, depth, K, targets=None):
            seen.append(dict(targets))
            return self.oracle.estimate(color, depth, K, targets=targets)

    result = E.evaluate(lmo, Recorder(), objects=[1, 5], progress=False, known_instances=True, max_model_points=200)
    expected = []
    for frame in lmo:
        counts = {}
        for gt in frame.gt:
            if gt.obj_id in (1, 5):
                counts[gt.obj_id] = counts.get(gt.obj_id, 0) + 1
        if counts:
            expected.append(counts)
    assert seen == expected and len(seen) > 0
    assert all(s.recall_add == 1.0 for s in result.summaries())
    with pytest.raises(ValueError, match="known_instances needs"):
        E.evaluate(lmo, lambda color, depth, K: [], progress=False, known_instances=True)


def test_2d_projection_recall_at_5_and_10_px(lmo):
    fx = lmo.K[0, 0] if hasattr(lmo, "K") else next(iter(lmo)).K[0, 0]

    def sideways(_i, _o, T):  # about 7.5 px of image motion for every model point
        T2 = T.copy()
        T2[0, 3] += 7.5 * T[2, 3] / fx
        return T2

    result = E.evaluate(lmo, E.OracleEstimator(lmo, sideways), progress=False, max_model_points=300)
    overall = result.summaries()[-1]
    assert overall.recall_proj_2d == 0.0 and overall.recall_proj_2d_loose == 1.0
    assert "Proj 10px" in result.table()
