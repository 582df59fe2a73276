"""BOP scoring: the AR arithmetic on hand-made errors, and the runner on a synthetic BOP scene
with depth (VSD; results written and scored back) and on LINEMOD-Occluded (no depth)."""

import math
import re
from pathlib import Path

import numpy as np
import pytest
from _scenes import pose, rot, write_scene

import posemotion as pm
from posemotion.evaluation import bop_results as B
from posemotion.evaluation import metrics as M
from posemotion.evaluation import runner as E
from posemotion.evaluation.results import EvaluationResult, InstanceResult

ROOT = Path(__file__).resolve().parents[3]
LMO = ROOT / "tests/data/lmo_sample"


# ----------------------------------------------------------------------------- AR arithmetic


def test_vsd_recall_over_taus_and_thetas():
    taus = [0.1, 0.2]
    thetas = [0.3, 0.6]
    errors = [[0.5, 0.2], [0.7, 0.4], [1.0, 1.0]]  # instance x tau
    # tau 0.1: below 0.3 none, below 0.6 one; tau 0.2: below 0.3 one, below 0.6 two.
    np.testing.assert_allclose(M.vsd_recalls(errors, thetas), [[0, 1 / 3], [1 / 3, 2 / 3]])
    assert M.vsd_average_recall(errors, thetas) == pytest.approx((0 + 1 + 1 + 2) / 12)
    assert M.vsd_recalls(np.zeros((0, len(taus))), thetas).tolist() == [[0, 0], [0, 0]]
    assert M.vsd_recalls([[0.3, 0.3]], [0.3]).tolist() == [[0.0], [0.0]]  # strictly below
    with pytest.raises(ValueError, match="errors"):
        M.vsd_recalls([0.1, 0.2])


def test_bop_average_recall_is_the_mean_of_what_is_computable():
    assert M.bop_average_recall(0.3, 0.6, 0.9) == pytest.approx(0.6)
    assert M.bop_average_recall(None, 0.6, 0.9) == pytest.approx(0.75)
    assert M.bop_average_recall(math.nan, 0.6, 0.9) == pytest.approx(0.75)


def _instance(image_id, obj_id, mssd, mspd, vsd):
    return InstanceResult(
        image_id, obj_id, True, True, "ADD", 0.0, True, 0.0, 0.0, mssd, mspd, 1.0, None, 0.1, 1.0, tuple(vsd)
    )


def test_ar_per_object_and_pooled_over_instances():
    """Object 1: one instance, VSD 0.12 at every tau (below 8 of the 10 thetas), MSSD 0.12 d
    (below 8 of 10), MSPD 12 px (below 8 of 10): AR 0.8. Object 2: three missed instances:
    AR 0. Pooled as BOP does, over the 4 instances: 0.2 (the mean of the objects' ARs would
    be 0.4)."""
    d = {1: 0.1, 2: 0.2}
    rows = [_instance(0, 1, 0.012, 12.0, [0.12] * 10)]
    rows += [_instance(i, 2, math.inf, math.inf, [1.0] * 10) for i in range(3)]
    result = EvaluationResult(rows, {0: 0.1, 1: 0.1, 2: 0.1}, d, 640, 0.1, {1: [0], 2: [0, 1, 2]})
    s1, s2, pooled = result.summaries()
    assert (s1.ar_vsd, s1.ar_mssd, s1.ar_mspd, s1.ar) == pytest.approx((0.8, 0.8, 0.8, 0.8))
    assert (s2.ar_vsd, s2.ar_mssd, s2.ar_mspd, s2.ar) == (0.0, 0.0, 0.0, 0.0)
    assert pooled.obj_id == "all" and pooled.instances == 4
    assert (pooled.ar_vsd, pooled.ar_mssd, pooled.ar_mspd, pooled.ar) == pytest.approx((0.2, 0.2, 0.2, 0.2))
    assert result.vsd_computed and "AR: mean of AR_VSD, AR_MSSD, AR_MSPD" in result.table()
    # Without VSD (no depth): AR over MSSD and MSPD, and the table says so.
    no_depth = EvaluationResult(
        [_instance(0, 1, 0.012, 27.0, [])], {0: 0.1}, {1: 0.1}, 640, 0.1, {1: [0]}
    )  # MSPD 27 px: below 5 of the 10 thresholds (30..50)
    s = no_depth.summary(1)
    assert math.isnan(s.ar_vsd) and s.ar == pytest.approx((0.8 + 0.5) / 2)
    table = no_depth.table()
    assert "VSD needs a depth image" in table and not no_depth.vsd_computed
    head = re.split(r"\s{2,}", table.splitlines()[0].strip())  # columns are 2+ spaces apart
    row = next(re.split(r"\s{2,}", line.strip()) for line in table.splitlines() if line.split()[:1] == ["1"])
    cell = dict(zip(head, row))
    assert cell["AR VSD"] == "-" and cell["AR"] == "0.650"


# ----------------------------------------------------------------------------- the runner


def shift(distance):
    def perturb(image_id, obj_id, T):
        out = T.copy()
        out[0, 3] += distance
        return out

    return perturb


def test_runner_scores_vsd_on_a_scene_with_depth(tmp_path):
    scene = pm.datasets.BopScene(write_scene(tmp_path))
    exact = E.evaluate(scene, E.OracleEstimator(scene), progress=False)
    s = exact.summary("all")
    assert exact.vsd_computed and (s.ar_vsd, s.ar_mssd, s.ar_mspd, s.ar) == (1.0, 1.0, 1.0, 1.0)
    assert s.recall_proj_2d == 1.0 and all(r.vsd == (0.0,) * 10 for r in exact.instances)
    # 20 cm sideways: nothing overlaps, every recall is 0.
    far = E.evaluate(scene, E.OracleEstimator(scene, shift(0.2)), progress=False)
    assert all(r.vsd == (1.0,) * 10 for r in far.instances) and far.summary("all").ar == 0.0
    # Turned by the listed symmetry: MSSD/MSPD/VSD all perfect, ADD-S is the metric.
    flipped = E.evaluate(scene, E.OracleEstimator(scene, lambda i, o, T: T @ pose(rot([0, 0, 1], 180))), progress=False)
    s = flipped.summary(1)
    assert s.metric == "ADD-S" and s.ar_mssd == 1.0 and s.ar_mspd == 1.0 and s.ar_vsd > 0.99
    assert s.recall_proj_2d == 0.0  # the 2D projection error knows no symmetry
    # Missed instances are wrong under VSD too; compute_vsd=False leaves VSD out.
    none = E.evaluate(scene, lambda c, d, k: [], progress=False)
    assert all(r.vsd == (1.0,) * 10 for r in none.instances) and none.summary("all").ar_vsd == 0.0
    off = E.evaluate(scene, E.OracleEstimator(scene), progress=False, compute_vsd=False)
    assert not off.vsd_computed and math.isnan(off.summary(1).ar_vsd)


def test_results_file_round_trip_scores_the_same(tmp_path):
    scene = pm.datasets.BopScene(write_scene(tmp_path))
    result = E.evaluate(scene, E.OracleEstimator(scene, shift(0.004)), progress=False)
    assert 0 < result.summary("all").ar_vsd < 1
    path = tmp_path / "results.csv"
    assert result.to_bop_csv(path) == 3
    assert {line.split(",")[0] for line in path.read_text().splitlines()[1:]} == {"3"}  # the scene folder's id
    estimates = pm.evaluation.read_bop_results(path)
    again = E.evaluate_results(scene, estimates, progress=False)
    for a, b in zip(result.summaries(), again.summaries()):
        assert (a.ar_vsd, a.ar_mssd, a.ar_mspd, a.recall_add) == pytest.approx(
            (b.ar_vsd, b.ar_mssd, b.ar_mspd, b.recall_add)
        )
    assert again.frame_times_s == pytest.approx(result.frame_times_s)
    # Estimates of another scene only: scored on this one (a folder name need not be the id).
    moved = [B.BopEstimate(9, e.im_id, e.obj_id, e.score, e.T_cam_obj, e.time_s) for e in estimates]
    assert E.evaluate_results(scene, moved, progress=False).summary("all").ar == pytest.approx(result.summary("all").ar)
    with pytest.raises(ValueError, match="no estimate of scene 3"):
        E.evaluate_results(scene, moved + [B.BopEstimate(8, 0, 1, 1.0, np.eye(4))], progress=False)
    # An image the file skips is missed.
    partial = E.evaluate_results(scene, [e for e in estimates if e.im_id != 1], progress=False)
    assert sum(r.found for r in partial.instances) == 2


def test_lmo_has_no_depth_so_ar_is_over_mssd_and_mspd():
    lmo = pm.datasets.BopScene(LMO)
    result = E.evaluate(lmo, E.OracleEstimator(lmo), objects=[1, 11], progress=False, max_model_points=300)
    s = result.summary("all")
    assert not result.vsd_computed and math.isnan(s.ar_vsd)
    assert (s.ar_mssd, s.ar_mspd, s.ar, s.recall_proj_2d) == (1.0, 1.0, 1.0, 1.0)
    assert "VSD needs a depth image" in result.table()
    assert len(result.estimates) == sum(len(f.gt) for f in lmo)  # every hypothesis, all objects
