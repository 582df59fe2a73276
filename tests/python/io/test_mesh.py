"""pm.Mesh: loading PLY/OBJ with units, validation, diameter and bounds against BOP's models_info."""

import json
from pathlib import Path

import numpy as np
import pytest

import posemotion as pm

ROOT = Path(__file__).resolve().parents[3]
MODELS = ROOT / "tests/data/lmo_sample/models"
BEARING = ROOT / "python/posemotion/data/bearing_rgbd/lagergehaeuse.ply"


def square(**kw):
    v = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    return pm.Mesh(np.array(v, float), np.array([[0, 1, 2], [0, 2, 3]]), **kw)


def test_bop_models_in_metres_match_models_info():
    info = json.loads((MODELS / "models_info.json").read_text())
    for path in sorted(MODELS.glob("obj_*.ply")):
        obj = info[str(int(path.stem.split("_")[1]))]
        mesh = pm.Mesh.load(path, scale=0.001)
        assert mesh.vertices.dtype == np.float64 and mesh.faces.dtype == np.int32
        assert mesh.normals is not None and mesh.colors is not None and mesh.colors.dtype == np.uint8
        assert mesh.diameter == pytest.approx(obj["diameter"] * 1e-3, rel=0.01)
        lo, hi = mesh.bounds
        np.testing.assert_allclose(lo, [obj["min_x"] * 1e-3, obj["min_y"] * 1e-3, obj["min_z"] * 1e-3], atol=1e-6)
        np.testing.assert_allclose(
            hi - lo, [obj["size_x"] * 1e-3, obj["size_y"] * 1e-3, obj["size_z"] * 1e-3], atol=1e-6
        )
        # computed once and shared, so read-only: a caller cannot move another's box
        assert mesh.bounds[0] is lo and not lo.flags.writeable and not hi.flags.writeable


def test_scale_is_explicit_and_normals_are_unit():
    mm = pm.Mesh.load(BEARING)
    m = pm.Mesh.load(BEARING, scale=0.001)
    np.testing.assert_allclose(m.vertices * 1000, mm.vertices, rtol=1e-12)
    assert m.colors is None
    np.testing.assert_allclose(np.linalg.norm(m.normals, axis=1), 1.0, atol=1e-12)


def test_arrays_are_read_only():
    m = square()
    with pytest.raises(ValueError):
        m.vertices[0, 0] = 5.0


@pytest.mark.parametrize("binary", [True, False])
def test_ply_round_trip_in_millimetres(tmp_path, binary):
    m = square(normals=np.tile([0.0, 0.0, 2.0], (4, 1)), colors=np.array([[1, 2, 3]] * 4))
    path = tmp_path / "sq.ply"
    m.save_ply(path, binary=binary, scale=0.001)
    assert b"1000" in path.read_bytes() or binary
    back = pm.Mesh.load(path, scale=0.001)
    np.testing.assert_allclose(back.vertices, m.vertices, atol=1e-9)
    np.testing.assert_array_equal(back.faces, m.faces)
    np.testing.assert_allclose(back.normals, [[0, 0, 1]] * 4)
    np.testing.assert_array_equal(back.colors, m.colors)


def test_obj_with_quads_and_normals(tmp_path):
    path = tmp_path / "q.obj"
    path.write_text("v 0 0 0\nv 10 0 0\nv 10 10 0\nv 0 10 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\n")
    m = pm.Mesh.load(path, scale=0.1)
    assert m.faces.shape == (2, 3)
    assert m.vertices.max() == pytest.approx(1.0)
    np.testing.assert_allclose(m.normals, [[0, 0, 1]] * 4)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(vertices=np.zeros((3, 2)), faces=[[0, 1, 2]]), "vertices: expected an (N, 3)"),
        (dict(vertices=np.zeros((3, 3)), faces=[[0, 1, 3]]), "faces: indices must lie"),
        (dict(vertices=np.zeros((3, 3)), faces=[[0.0, 1, 2]]), "faces: expected a numeric array of kind"),
        (dict(vertices=[[0, 0, np.nan]] * 3, faces=[[0, 1, 2]]), "vertices: contains NaN"),
        (dict(vertices=np.zeros((3, 3)), faces=[[0, 1, 2]], normals=np.ones((2, 3))), "normals: expected 3 rows"),
        (dict(vertices=np.zeros((3, 3)), faces=[[0, 1, 2]], colors=np.full((3, 3), 300)), "colors: values"),
        (dict(vertices=np.zeros((0, 3)), faces=np.zeros((0, 3), int)), "vertices: mesh has no vertices"),
    ],
)
def test_constructor_rejects_bad_arrays(kwargs, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        pm.Mesh(**kwargs)


def test_bad_files_raise_value_error_naming_the_file(tmp_path):
    with pytest.raises(ValueError, match="missing.ply: no such file"):
        pm.Mesh.load(tmp_path / "missing.ply")
    good = (MODELS / "obj_000001.ply").read_bytes()
    cut = tmp_path / "cut.ply"
    cut.write_bytes(good[: len(good) // 2])
    with pytest.raises(ValueError, match="cut.ply: file is truncated"):
        pm.Mesh.load(cut)
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nf 1 2 3\n")
    with pytest.raises(ValueError, match="bad.obj: line 2"):
        pm.Mesh.load(bad)
    with pytest.raises(ValueError, match="unknown mesh format"):
        pm.Mesh.load(tmp_path / "x.stl")
    with pytest.raises(ValueError, match="scale"):
        pm.Mesh.load(MODELS / "obj_000001.ply", scale=0.0)


def test_zero_normals_mean_unknown_and_render_with_the_face_normal():
    m = pm.Mesh([[-1, -1, 0], [1, -1, 0], [1, 1, 0]], [[0, 1, 2]], normals=[[0, 0, 5], [0, 0, 0], [0, 0, 0]])
    np.testing.assert_array_equal(m.normals, [[0, 0, 1], [0, 0, 0], [0, 0, 0]])
    T = np.eye(4)
    T[2, 3] = 2.0
    K = np.array([[100.0, 0, 50], [0, 100, 50], [0, 0, 1]])
    r = pm.render(m, T, K, size=(100, 100))
    inside = r.mask == 255
    # unknown normals add nothing to the interpolation: only vertex 0's (0, 0, 1) counts
    np.testing.assert_allclose(r.normals[inside], np.broadcast_to([0, 0, 1], (inside.sum(), 3)), atol=1e-6)
    none = pm.Mesh(m.vertices, m.faces, normals=np.zeros((3, 3)))
    r = pm.render(none, T, K, size=(100, 100))
    # all unknown: the face normal, turned towards the camera
    np.testing.assert_allclose(r.normals[inside], np.broadcast_to([0, 0, -1], (inside.sum(), 3)), atol=1e-6)


def test_sample_points_lie_on_the_surface_and_are_seeded():
    m = square()
    p = m.sample_points(2000, seed=4)
    assert p.shape == (2000, 3)
    assert np.all(p[:, 2] == 0) and p.min() >= 0 and p.max() <= 1
    # uniform by area: each triangle (half the square) gets about half the points
    assert abs(np.mean(p[:, 0] > p[:, 1]) - 0.5) < 0.05
    np.testing.assert_array_equal(p, m.sample_points(2000, seed=4))


def test_corrupted_files_never_crash(tmp_path):
    """Seeded truncations and bit flips through the binding: a valid Mesh or a ValueError."""
    src = tmp_path / "src.ply"
    pm.Mesh.load(MODELS / "obj_000001.ply", 0.001).save_ply(src, binary=True)
    data = bytearray(src.read_bytes()[:6000])  # header + part of the body: fast to parse
    rng = np.random.default_rng(11)
    outcomes = set()
    for case in range(60):
        b = bytearray(data)
        for _ in range(rng.integers(1, 5)):
            b[rng.integers(len(b))] ^= 1 << int(rng.integers(8))
        path = tmp_path / f"c{case}.ply"
        path.write_bytes(bytes(b[: rng.integers(1, len(b) + 1)]))
        try:
            pm.Mesh.load(path)
            outcomes.add("ok")
        except ValueError as e:
            assert str(path) in str(e)
            outcomes.add("error")
    assert "error" in outcomes


def test_simplified_mesh_clusters_vertices_and_keeps_the_shape_and_colours():
    mesh = pm.Mesh.load(MODELS / "obj_000006.ply", scale=0.001)
    coarse = mesh.simplified(0.004)
    assert 0 < len(coarse.faces) < len(mesh.faces) / 3
    assert coarse.colors is not None and coarse.normals is not None
    assert coarse.diameter == pytest.approx(mesh.diameter, abs=2 * 3**0.5 * 0.004)
    lo, hi = coarse.bounds
    lo0, hi0 = mesh.bounds
    assert np.all(lo >= lo0 - 1e-12) and np.all(hi <= hi0 + 1e-12)  # means of vertices stay inside the box
    # the mean colour of the model is kept to within a few levels
    np.testing.assert_allclose(coarse.colors.mean(0), mesh.colors.mean(0), atol=6)
    # silhouettes of a render barely change
    K = np.array([[572.4, 0, 320], [0, 573.6, 240], [0, 0, 1]])
    T = np.eye(4)
    T[2, 3] = 0.8
    a, b = pm.render(mesh, T, K).mask > 0, pm.render(coarse, T, K).mask > 0
    assert (a & b).sum() / (a | b).sum() > 0.97


@pytest.mark.parametrize("cell", [0, -0.01, float("nan"), float("inf"), "1", True])
def test_simplified_rejects_a_bad_cell_naming_it(cell):
    with pytest.raises(ValueError, match="cell"):
        square().simplified(cell)
