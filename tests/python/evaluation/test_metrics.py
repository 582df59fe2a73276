"""posemotion.metrics against hand-computed cases (translations, a 90-degree rotation,
symmetric objects) and against brute-force references."""

from pathlib import Path

import numpy as np
import pytest

import posemotion as pm
from posemotion.evaluation import metrics as M

ROOT = Path(__file__).resolve().parents[3]


def pose(R=np.eye(3), t=(0.0, 0.0, 0.0)):
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = t
    return T


def rot_z(deg):
    a = np.radians(deg)
    return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])


def rot_x(deg):
    a = np.radians(deg)
    return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])


RNG = np.random.default_rng(7)
T_GT = pose(rot_x(30) @ rot_z(-20), (0.1, -0.05, 0.8))  # a general ground truth
CUBE = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float) * 0.05


def test_pure_translation():
    offset = np.array([0.03, 0.04, 0.0])  # 5 cm
    T_est = T_GT.copy()
    T_est[:3, 3] += offset
    assert M.translation_error(T_est, T_GT) == pytest.approx(0.05, abs=1e-15)
    assert M.rotation_error_deg(T_est, T_GT) == 0.0
    assert M.add(T_est, T_GT, CUBE) == pytest.approx(0.05, abs=1e-12)
    assert M.mssd(T_est, T_GT, CUBE) == pytest.approx(0.05, abs=1e-12)
    # ADD-S of one point is its distance; of the cube, the closest corner may be nearer.
    assert M.add_s(T_est, T_GT, CUBE[:1]) == pytest.approx(0.05, abs=1e-9)
    assert M.add_s(T_est, T_GT, CUBE) <= M.add(T_est, T_GT, CUBE) + 1e-12


def test_ninety_degree_rotation_of_three_points():
    X = np.eye(3) * 0.1  # (0.1,0,0), (0,0.1,0), (0,0,0.1)
    T_gt = np.eye(4)
    T_est = pose(rot_z(90))  # x -> y, y -> -x, z fixed
    assert M.rotation_error_deg(T_est, T_gt) == pytest.approx(90.0, abs=1e-12)
    assert M.translation_error(T_est, T_gt) == 0.0
    # Distances sqrt(2)*0.1, sqrt(2)*0.1, 0.
    assert M.add(T_est, T_gt, X) == pytest.approx(2 * np.sqrt(2) / 3 * 0.1, abs=1e-15)
    assert M.mssd(T_est, T_gt, X) == pytest.approx(np.sqrt(2) * 0.1, abs=1e-15)
    # Closest points: (0,.1,0) -> itself, (-.1,0,0) -> sqrt(2)*0.1, (0,0,.1) -> itself.
    assert M.add_s(T_est, T_gt, X) == pytest.approx(np.sqrt(2) / 3 * 0.1, abs=1e-9)


def test_rotation_error_is_accurate_for_tiny_and_half_turns():
    for angle in (1e-9, 1e-6, 0.01, 179.999, 180.0):
        T = pose(rot_x(30) @ rot_z(angle))
        assert M.rotation_error_deg(T, pose(rot_x(30))) == pytest.approx(angle, rel=1e-6)
    # Symmetric in its arguments, whatever the translation.
    A, B = pose(rot_z(40), (1, 2, 3)), pose(rot_x(25) @ rot_z(10))
    assert M.rotation_error_deg(A, B) == pytest.approx(M.rotation_error_deg(B, A), abs=1e-12)


def square(a=0.04, per_edge=9):
    """Points on the edges of a square of half-side a in the z = 0 plane (4-fold symmetric)."""
    s = np.linspace(-a, a, per_edge)
    edges = [
        np.c_[s, np.full_like(s, a)],
        np.c_[s, np.full_like(s, -a)],
        np.c_[np.full_like(s, a), s],
        np.c_[np.full_like(s, -a), s],
    ]
    xy = np.unique(np.round(np.concatenate(edges), 12), axis=0)
    return np.c_[xy, np.zeros(len(xy))]


def test_symmetric_square_add_large_add_s_zero_mssd_zero_with_symmetries():
    X = square()
    S = pose(rot_z(90))  # the square's symmetry
    T_est = T_GT @ S  # the estimate differs from the truth by the symmetry
    assert M.rotation_error_deg(T_est, T_GT) == pytest.approx(90.0)
    # Corner (a, a) moves to (-a, a): 2a = 8 cm; ADD is large (several cm).
    assert M.add(T_est, T_GT, X) > 0.03
    assert M.add_s(T_est, T_GT, X) == pytest.approx(0.0, abs=1e-7)
    assert M.mssd(T_est, T_GT, X) == pytest.approx(0.08, abs=1e-12)  # max: the corners
    assert M.mssd(T_est, T_GT, X, symmetries=[S, S @ S, S @ S @ S]) == pytest.approx(0.0, abs=1e-12)
    K = np.array([[600.0, 0, 320], [0, 600.0, 240], [0, 0, 1]])
    assert M.mspd(T_est, T_GT, X, K) > 30
    assert M.mspd(T_est, T_GT, X, K, symmetries=[S, S @ S, S @ S @ S]) == pytest.approx(0.0, abs=1e-9)


def test_cylinder_with_continuous_symmetry():
    # A cylinder of radius 3 cm around z, sampled every 2 degrees: any rotation about z
    # is a symmetry up to the sampling.
    ang = np.radians(np.arange(0, 360, 2.0))
    X = np.concatenate([np.c_[0.03 * np.cos(ang), 0.03 * np.sin(ang), np.full_like(ang, h)] for h in (-0.05, 0, 0.05)])
    T_est = T_GT @ pose(rot_z(37))
    assert M.add(T_est, T_GT, X) == pytest.approx(2 * 0.03 * np.sin(np.radians(37) / 2), rel=1e-9)
    # Nearest sample is at most 1 degree of arc away.
    assert M.add_s(T_est, T_GT, X) <= 0.03 * np.radians(1.0) + 1e-9
    info = pm.datasets.ModelInfo(1, 0.1166, symmetries_continuous=[(np.array([0, 0, 1.0]), np.zeros(3))])
    syms = info.symmetry_transforms(max_step_fraction=0.01)
    assert syms.shape[0] == 315 and np.allclose(syms[0], np.eye(4))
    assert M.mssd(T_est, T_GT, X, syms) < 0.01 * 0.1166


def test_mspd_of_a_sideways_shift_is_fx_times_shift_over_depth():
    X = square()  # all points at depth 1 m under T_gt
    T_gt = pose(t=(0.0, 0.0, 1.0))
    K = np.array([[572.4114, 0, 325.2611], [0, 573.57043, 242.04899], [0, 0, 1]])
    assert M.mspd(pose(t=(0.01, 0, 1.0)), T_gt, X, K) == pytest.approx(5.724114, abs=1e-9)
    assert M.mspd(pose(t=(0, -0.02, 1.0)), T_gt, X, K) == pytest.approx(2 * 5.7357043, abs=1e-9)
    assert M.mspd(pose(t=(0, 0, -1.0)), T_gt, X, K) == np.inf  # estimate behind the camera
    with pytest.raises(ValueError, match="behind the camera"):
        M.mspd(T_gt, pose(t=(0, 0, -1.0)), X, K)


def test_add_s_matches_brute_force_and_subsamples_deterministically():
    X = RNG.normal(size=(60, 3)) * 0.05
    T_est = T_GT @ pose(rot_z(12) @ rot_x(-7), (0.01, 0.0, -0.02))
    a = (T_est[:3, :3] @ X.T).T + T_est[:3, 3]
    b = (T_GT[:3, :3] @ X.T).T + T_GT[:3, 3]
    reference = np.mean([min(np.linalg.norm(p - q) for q in b) for p in a])
    assert M.add_s(T_est, T_GT, X) == pytest.approx(reference, abs=1e-10)
    big = RNG.normal(size=(9000, 3)) * 0.05
    assert M.add_s(T_GT, T_GT, big) == pytest.approx(0.0, abs=1e-9)
    assert M.add_s(T_est, T_GT, big) == M.add_s(T_est, T_GT, big)
    assert M.add_s(T_est, T_GT, big, max_points=100) != M.add_s(T_est, T_GT, big, max_points=200)


def test_real_eggbox_symmetry():
    ds = pm.datasets.BopScene(ROOT / "tests/data/lmo_sample")
    info = ds.models_info[10]  # eggbox: one discrete 180-degree symmetry
    assert info.is_symmetric and not ds.models_info[1].is_symmetric
    X = ds.model_points(10)[::5]
    S = info.symmetries_discrete[0]
    T_gt = ds[0].gt[[g.obj_id for g in ds[0].gt].index(10)].T_cam_obj
    T_est = T_gt @ S
    assert M.rotation_error_deg(T_est, T_gt) == pytest.approx(180.0, abs=2.0)
    assert M.add(T_est, T_gt, X) > 0.5 * info.diameter  # far off without symmetry ...
    assert M.add_s(T_est, T_gt, X) < 0.02 * info.diameter  # ... close with it
    assert not M.add_correct(M.add(T_est, T_gt, X), info.diameter)
    assert M.add_correct(M.add_s(T_est, T_gt, X), info.diameter)
    assert M.mssd(T_est, T_gt, X, info.symmetry_transforms()) == pytest.approx(0.0, abs=1e-12)


def test_add_correct_and_recall():
    assert M.add_correct(0.0099, 0.1) and M.add_correct(0.01, 0.1)
    assert not M.add_correct(0.0101, 0.1)
    np.testing.assert_array_equal(M.add_correct([0.001, 0.02, np.inf, np.nan], 0.1), [True, False, False, False])
    assert M.add_correct(0.015, 0.1, threshold=0.2)
    np.testing.assert_allclose(M.recall([0.01, 0.02, np.inf], [0.015, 0.025]), [1 / 3, 2 / 3])
    assert M.recall([0.01], [0.01])[0] == 0.0  # strictly below, as BOP
    assert M.average_recall([0.01, 0.03], [0.02, 0.04]) == pytest.approx(0.75)
    np.testing.assert_allclose(M.recall([], [1.0]), [0.0])
    np.testing.assert_allclose(M.bop_mspd_thresholds(640), np.arange(5, 51, 5))


def test_recall_table_relative_to_diameter():
    table = M.recall_table(
        {1: [0.001, 0.012, np.inf], 5: [0.05]}, thresholds=[0.05, 0.1, 0.3], diameters={1: 0.1, 5: 0.2}, metric="MSSD"
    )
    np.testing.assert_allclose(table.recalls[1], [1 / 3, 1 / 3, 2 / 3])
    np.testing.assert_allclose(table.recalls[5], [0.0, 0.0, 1.0])
    np.testing.assert_allclose(table.overall(), [0.25, 0.25, 0.75])
    assert table.average_recall()[5] == pytest.approx(1 / 3)
    text = table.to_text()
    assert "MSSD" in text and "<0.1xd" in text and text.splitlines()[-1].split()[0] == "all"
    with pytest.raises(ValueError, match="no diameter for object 5"):
        M.recall_table({5: [0.1]}, diameters={1: 0.1})


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: M.add(np.diag([1.1, 1, 1, 1]), np.eye(4), CUBE), "T_est"),
        (lambda: M.add(np.eye(4), np.eye(3), CUBE), "T_gt: expected a 4x4"),
        (lambda: M.add(np.eye(4), np.eye(4), np.zeros((4, 2))), "points: expected an \\(N, 3\\)"),
        (lambda: M.add(np.eye(4), np.eye(4), np.zeros((0, 3))), "points: no points"),
        (lambda: M.add_s(np.eye(4), np.eye(4), [[0, np.nan, 0]]), "points: contains NaN"),
        (lambda: M.add_s(np.eye(4), np.eye(4), CUBE, max_points=0), "max_points"),
        (lambda: M.mssd(np.eye(4), np.eye(4), CUBE, symmetries=np.zeros((2, 3, 3))), "symmetries"),
        (lambda: M.mssd(np.eye(4), np.eye(4), CUBE, symmetries=[np.diag([1, 1, -1, 1.0])]), "symmetries\\[0\\]"),
        (lambda: M.mspd(np.eye(4), pose(t=(0, 0, 1)), CUBE, np.eye(4)), "K:"),
        (lambda: M.mspd(np.eye(4), pose(t=(0, 0, 1)), CUBE, -np.eye(3)), "K:"),
        (lambda: M.rotation_error_deg(np.full((4, 4), np.nan), np.eye(4)), "NaN"),
        (lambda: M.add_correct(0.01, 0.0), "diameter"),
        (lambda: M.recall([0.1], [-1.0]), "thresholds"),
        (lambda: M.recall([-0.1], [1.0]), "non-negative"),
    ],
)
def test_bad_input_raises_value_error_naming_the_argument(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def random_rotation(rng):
    q = rng.normal(size=4)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def axis_angle(axis, angle_deg):
    a = axis / np.linalg.norm(axis)
    S = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    t = np.radians(angle_deg)
    return np.eye(3) + np.sin(t) * S + (1 - np.cos(t)) * S @ S


def test_random_poses_satisfy_the_metric_identities():
    import os

    rng = np.random.default_rng(2024)
    for _ in range(int(os.environ.get("POSEMOTION_PROPERTY_CASES", "40"))):
        T_gt = pose(random_rotation(rng), rng.normal(size=3) * 0.2 + (0, 0, 1.0))
        angle = rng.uniform(0, 180)
        delta = rng.normal(size=3) * 0.02
        T_est = T_gt @ pose(axis_angle(rng.normal(size=3), angle))
        T_est[:3, 3] += delta
        X = rng.normal(size=(50, 3)) * 0.04
        assert M.rotation_error_deg(T_est, T_gt) == pytest.approx(angle, abs=1e-7)
        assert M.translation_error(T_est, T_gt) == pytest.approx(np.linalg.norm(delta), abs=1e-12)
        add, add_s, mssd = M.add(T_est, T_gt, X), M.add_s(T_est, T_gt, X), M.mssd(T_est, T_gt, X)
        assert add_s <= add + 1e-9 and add <= mssd + 1e-12
        S = pose(axis_angle(rng.normal(size=3), 90), rng.normal(size=3) * 0.01)
        assert M.mssd(T_est, T_gt, X, [S]) <= mssd + 1e-12  # more symmetries never increase it
        assert M.mssd(T_gt @ S, T_gt, X, [S]) == pytest.approx(0.0, abs=1e-12)
