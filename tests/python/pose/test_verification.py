"""Occlusion-aware depth agreement and verification (posemotion.pose.verify), and the
known-instances RGB-D path that uses them."""

from pathlib import Path

import numpy as np
import pytest

import posemotion as pm
from posemotion import linemod
from posemotion.geometry import rodrigues
from posemotion.pose.checks import MIN_VISIBLE_SHARE
from posemotion.pose.scene import Scene

DATA = Path(__file__).resolve().parents[2] / "data" / "lmo_sample"
K = np.array([[572.4114, 0.0, 325.2611], [0.0, 573.57043, 242.04899], [0.0, 0.0, 1.0]])
SIZE = (640, 480)


@pytest.fixture(scope="module")
def cat():
    mesh = pm.Mesh.load(DATA / "models" / "obj_000006.ply", scale=0.001)
    views = pm.sample_views(n=40, radius=0.7, elevation=(20.0, 70.0))
    det = linemod.Detector(modalities=("color_gradient", "depth_normal"))
    pm.train_object(det, mesh, "cat", K=K, size=SIZE, views=views, progress=False)
    return det, mesh, views


def _frame(mesh, T, floor_m=1.2):
    """Colour and depth (uint16 mm) of ``mesh`` at ``T`` in front of a grey wall at ``floor_m``."""
    r = pm.render(mesh, T, K, SIZE)
    color = np.full((SIZE[1], SIZE[0], 3), 90, np.uint8)
    depth = np.full((SIZE[1], SIZE[0]), floor_m * 1000.0)
    m = r.mask > 0
    color[m], depth[m] = r.color[m], 1000.0 * r.depth[m]
    return color, depth.astype(np.uint16), m


def _left_half(mask, share=0.5):
    xs = np.nonzero(mask.any(0))[0]
    cut = int(xs[0] + share * (xs[-1] - xs[0]))
    out = mask.copy()
    out[:, cut:] = False
    return out


def test_an_occluder_in_front_is_not_a_contradiction(cat):
    det, mesh, views = cat
    est = pm.PoseEstimator(det, {"cat": mesh})
    T = views[5]
    color, depth, mask = _frame(mesh, T)
    full, _ = est.depth_agreement("cat", T, depth, K)
    assert full > 0.95
    hidden = _left_half(mask)
    in_front = depth.copy()
    in_front[hidden] = int(1000 * T[2, 3] - 200)  # a box 0.2 m in front of the object
    occluded, _ = est.depth_agreement("cat", T, in_front, K)
    assert occluded > 0.9  # the hidden half is left out, the rest agrees
    behind = depth.copy()
    behind[hidden] = int(1000 * T[2, 3] + 300)  # the scene seen through the object: contradiction
    contradicted, _ = est.depth_agreement("cat", T, behind, K)
    assert contradicted < 0.7


def test_a_hypothesis_hidden_behind_a_surface_has_little_support(cat):
    det, mesh, views = cat
    est = pm.PoseEstimator(det, {"cat": mesh})
    T = views[5]
    _, depth, mask = _frame(mesh, T)
    wall = np.full_like(depth, int(1000 * T[2, 3] - 300))
    share, _ = est.depth_agreement("cat", T, wall, K)
    assert share == 0.0
    # nine tenths hidden: the agreeing tenth counts over a quarter of the silhouette
    ys, xs = np.nonzero(mask)
    keep = np.zeros_like(mask)
    order = np.argsort(xs)
    tenth = order[: len(order) // 10]
    keep[ys[tenth], xs[tenth]] = True
    mostly = depth.copy()
    mostly[mask & ~keep] = int(1000 * T[2, 3] - 300)
    share, _ = est.depth_agreement("cat", T, mostly, K)
    assert 0.2 < share <= 0.1 / MIN_VISIBLE_SHARE + 0.02


def test_verification_prefers_the_true_pose_and_ignores_the_occluded_part(cat):
    det, mesh, views = cat
    est = pm.PoseEstimator(det, {"cat": mesh})
    T = views[5]
    color, depth, mask = _frame(mesh, T)
    hidden = _left_half(mask)
    color[hidden] = (40, 160, 40)
    depth[hidden] = int(1000 * T[2, 3] - 200)
    scene = Scene(color, depth, K)
    right = est.verification.agreement("cat", T, scene)
    turned = T.copy()
    turned[:3, :3] = rodrigues(np.array([0.0, 1.0, 0.0]), np.radians(35.0)) @ T[:3, :3]
    wrong = est.verification.agreement("cat", turned, scene)
    for a in (right, wrong):
        assert 0.0 <= a.depth <= 1.0 and 0.0 <= a.edges <= 1.0 and 0.0 <= a.visible <= 1.0
    assert 0.35 < right.visible < 0.65  # about half hidden
    assert right.depth > 0.9 and right.edges > 0.6
    assert right.depth * right.edges > 1.5 * wrong.depth * wrong.edges
    with pytest.raises(ValueError, match="verification: needs a depth image"):
        est.verification.agreement("cat", T, Scene(color, None, K))


def test_the_screening_tolerance_keeps_a_seed_a_few_degrees_off_within_reach(cat):
    det, mesh, views = cat
    est = pm.PoseEstimator(det, {"cat": mesh})
    T = views[5]
    color, depth, _ = _frame(mesh, T)
    scene = Scene(color, depth, K)
    off = T.copy()  # a seed 12 degrees off about the vertical axis through the object
    off[:3, :3] = rodrigues(np.array([0.0, 1.0, 0.0]), np.radians(12.0)) @ T[:3, :3]
    tight = est.verification.agreement("cat", off, scene)
    wide = est.verification.agreement("cat", off, scene, tolerance_scale=3.0)
    assert wide.depth > tight.depth + 0.1
    # the true pose agrees either way
    assert est.verification.agreement("cat", T, scene, tolerance_scale=3.0).depth > 0.95


def test_known_instances_with_depth_verifies_several_views(cat):
    det, mesh, views = cat
    T = views[11].copy()
    T[:3, :3] = rodrigues(np.array([0.0, 0.0, 1.0]), np.radians(4.0)) @ T[:3, :3]
    T[:3, 3] = rodrigues(np.array([0.0, 0.0, 1.0]), np.radians(4.0)) @ T[:3, 3]
    color, depth, mask = _frame(mesh, T)
    hidden = _left_half(mask, 0.3)
    color[hidden] = (40, 160, 40)
    depth[hidden] = int(1000 * T[2, 3] - 150)
    est = pm.PoseEstimator(det, {"cat": mesh}, threshold=70.0)
    (h,) = est.estimate(color, depth, K, targets={"cat": 1})
    assert h.refined and np.isfinite(h.edge_score)
    err = pm.evaluation.metrics.add(h.T_cam_obj, T, np.asarray(mesh.vertices)[::10])
    assert err < 0.1 * mesh.diameter


@pytest.mark.parametrize(
    "field, value",
    [
        ("verify_candidates", -1),
        ("verify_refine", 1.5),
        ("verify_fine", -1),
        ("verify_max_icp_rotation_deg", 0.0),
        ("verify_flips", "yes"),
        ("verify_screen_tolerance", 0.0),
        ("verify_screen_tolerance", float("nan")),
        ("verify_threshold", 101.0),
        ("verify_threshold", float("nan")),
    ],
)
def test_bad_verification_settings(cat, field, value):
    det, mesh, _ = cat
    with pytest.raises(ValueError, match=field):
        pm.PoseEstimator(det, {"cat": mesh}, **{field: value})


def test_a_pose_inside_a_surface_has_no_silhouette_support(cat):
    det, mesh, views = cat
    est = pm.PoseEstimator(det, {"cat": mesh})
    T = views[5]
    color, depth, _ = _frame(mesh, T)
    standing = est.verification.agreement("cat", T, Scene(color, depth, K))
    assert standing.silhouette > 0.9  # the wall behind lies far beyond the silhouette
    # the object's depth, and around it a surface that continues the depth of its edge
    r = pm.render(mesh, T, K, SIZE)
    m = r.mask > 0
    surface = np.where(m, r.depth, 0.0)
    for _ in range(8):
        surface = np.maximum.reduce([surface] + [np.roll(surface, s, a) for s in (-1, 1) for a in (0, 1)])
    flat = np.where(m, depth, np.rint(1000 * surface)).astype(np.uint16)
    inside = est.verification.agreement("cat", T, Scene(color, flat, K))
    assert inside.depth > 0.9 and inside.silhouette < 0.1
    # an occluder all around is left out, not a contradiction: nothing supports the pose
    boxed = np.full_like(depth, int(1000 * T[2, 3] - 300))
    boxed[m] = depth[m]
    assert est.verification.agreement("cat", T, Scene(color, boxed, K)).silhouette == 0.0


def test_known_instances_with_depth_recovers_the_back_view(cat):
    det, mesh, views = cat
    T = views[11]
    color, depth, _ = _frame(mesh, T)
    V = np.asarray(mesh.vertices)
    centre = 0.5 * (V.min(0) + V.max(0))
    F = np.eye(4)
    F[:3, :3] = rodrigues(np.array([0.0, 0.0, 1.0]), np.pi)
    F[:3, 3] = centre - F[:3, :3] @ centre
    back = T @ F  # the cat turned about its vertical axis: the view a flip must undo
    est = pm.PoseEstimator(det, {"cat": mesh}, threshold=70.0)
    scene = Scene(color, depth, K)
    h = pm.PoseHypothesis("cat", back.copy(), 0.0, 0, similarity=90.0)
    h.score = est.verification.rescore(h.copy(), scene).score
    turned = est._flips([h], scene)
    assert len(turned) == 1  # the best of the three turns, refined fully
    best = turned[0]
    err = pm.evaluation.metrics.add(best.T_cam_obj, T, V[::10])
    assert err < 0.1 * mesh.diameter
    assert best.score > est.verification.rescore(h.copy(), scene).score


# -- the C++ agreements against a numpy statement of the module doc ---------------------


def _reference_agreement(checks, class_id, T, scene, tol):
    """The verification's agreements in numpy, as the module doc states them."""
    from posemotion.pose.checks import color_agreement, visible_depth
    from posemotion.pose.edges import render_edges
    from posemotion.pose.scene import sample_image

    depth = scene.depth
    r = checks.render(class_id, T, scene.K, scene.size, color=True)
    if r.bbox[2] == 0:
        return (0.0, 0.0, 0.0, 0.0, 0.0)
    d = visible_depth(r, depth, tol)
    x0, y0 = r.offset
    ys, xs = d.ys[d.seen], d.xs[d.seen]
    color = color_agreement(scene.color[ys + y0, xs + x0], r.color[ys, xs])
    px, theta, z_edge = render_edges(r)
    edges = 0.0
    if len(theta):
        zs = sample_image(depth, px)[0] * 1e-3
        seen = ~((zs > 0) & (zs < z_edge - tol))
        c = scene.alignment_at(theta[seen], px[seen])
        c[~np.isfinite(c)] = 0.0
        edges = float(c.sum()) / max(float(seen.sum()), MIN_VISIBLE_SHARE * len(theta))
    inner, outer = 2, 5
    p = outer + 1
    hh, w = r.mask.shape
    mask = np.zeros((hh + 2 * p, w + 2 * p), bool)
    mask[p : p + hh, p : p + w] = r.mask > 0
    z_model = np.zeros(mask.shape)
    z_model[p : p + hh, p : p + w] = np.where(r.mask > 0, r.depth, 0.0)

    def grow(a, radius):  # square (chessboard) dilation / grey maximum, zeros outside
        out = a.copy()
        padded = np.pad(a, radius)
        for dy in range(2 * radius + 1):
            for dx in range(2 * radius + 1):
                out = np.maximum(out, padded[dy : dy + a.shape[0], dx : dx + a.shape[1]])
        return out

    ring = grow(mask, outer) & ~grow(mask, inner)
    rys, rxs = np.nonzero(ring)
    zs = sample_image(depth, np.stack([rxs - p + x0, rys - p + y0], 1))[0] * 1e-3
    zm = grow(z_model, outer)[rys, rxs]
    known = zs > 0
    ns = float((known & (zs > zm + tol)).sum())
    nc = float((known & (np.abs(zs - zm) <= tol)).sum())
    silhouette = ns / max(ns + nc, MIN_VISIBLE_SHARE * len(rxs), 1.0)
    return (d.share, edges, color, float(d.seen.mean()), silhouette)


def test_the_cpp_agreements_match_the_numpy_statement(cat):
    det, mesh, views = cat
    est = pm.PoseEstimator(det, {"cat": mesh})
    T = views[5]
    color, depth, mask = _frame(mesh, T)
    rng = np.random.default_rng(3)
    hidden = _left_half(mask, 0.4)
    color[hidden] = (40, 160, 40)
    depth[hidden] = int(1000 * T[2, 3] - 150)
    depth[rng.random(depth.shape) < 0.05] = 0  # holes
    scene = Scene(color, depth, K)
    poses = [T]
    for _ in range(11):  # nearby poses: turned, shifted, partly outside the image
        Q = T.copy()
        axis = rng.normal(size=3)
        Q[:3, :3] = rodrigues(axis / np.linalg.norm(axis), np.radians(rng.uniform(0, 25))) @ T[:3, :3]
        Q[:3, 3] += rng.normal(scale=0.02, size=3)
        poses.append(Q)
    edge = T.copy()
    edge[0, 3] += 0.32  # mostly beyond the right border
    poses.append(edge)
    for scale in (1.0, 3.0):
        tol = est.checks.tolerance("cat") * scale
        got = est.verification.agreements("cat", poses, scene, tolerance_scale=scale)
        for Q, a in zip(poses, got):
            want = _reference_agreement(est.checks, "cat", Q, scene, tol)
            np.testing.assert_allclose([a.depth, a.edges, a.color, a.visible, a.silhouette], want, atol=1e-9)


def test_cpp_agreements_reject_bad_input(cat):
    det, mesh, views = cat
    est = pm.PoseEstimator(det, {"cat": mesh})
    color, depth, _ = _frame(mesh, views[5])
    scene = Scene(color, depth, K)
    renderer = est.checks.check_meshes["cat"].renderer
    T = views[5][None]
    call = pm._core.verify_agreements
    with pytest.raises(ValueError, match="tolerance"):
        call(renderer, T, K, color, depth, scene.doubled, 0.0)
    with pytest.raises(ValueError, match="tolerance"):
        call(renderer, T, K, color, depth, scene.doubled, float("nan"))
    with pytest.raises(ValueError, match="depth"):
        call(renderer, T, K, color, depth.astype(np.float32), scene.doubled, 0.01)
    with pytest.raises(ValueError, match="depth"):
        call(renderer, T, K, color, depth[:-1], scene.doubled, 0.01)
    with pytest.raises(ValueError, match="doubled"):
        call(renderer, T, K, color, depth, scene.doubled.astype(np.float64), 0.01)
    with pytest.raises(ValueError, match="ring"):
        call(renderer, T, K, color, depth, scene.doubled, 0.01, ring_inner=5, ring_outer=2)
    with pytest.raises(ValueError, match="min_visible_share"):
        call(renderer, T, K, color, depth, scene.doubled, 0.01, min_visible_share=1.5)
    bad = views[5].copy()
    bad[0, 0] = 2.0
    with pytest.raises(ValueError, match="T_cam_obj"):
        call(renderer, bad[None], K, color, depth, scene.doubled, 0.01)


def test_refinement_threads_do_not_change_the_result(cat):
    det, mesh, views = cat
    T = views[11]
    color, depth, mask = _frame(mesh, T)
    hidden = _left_half(mask, 0.3)
    depth[hidden] = int(1000 * T[2, 3] - 150)
    est = pm.PoseEstimator(det, {"cat": mesh}, threshold=70.0)
    out = {}
    for threads in (1, 2):
        det.num_threads = threads
        out[threads] = est.estimate(color, depth, K, targets={"cat": 2})
    assert len(out[1]) == len(out[2]) >= 1
    for a, b in zip(out[1], out[2]):
        assert a.score == b.score and a.template_id == b.template_id
        np.testing.assert_array_equal(a.T_cam_obj, b.T_cam_obj)
