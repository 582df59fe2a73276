"""pm.Mesh to and from trimesh: geometry, normals and colours survive the round trip."""

import sys
from pathlib import Path

import numpy as np
import pytest

import posemotion as pm

trimesh = pytest.importorskip("trimesh")
ROOT = Path(__file__).resolve().parents[3]
APE = ROOT / "tests/data/lmo_sample/models/obj_000001.ply"


def test_round_trip_keeps_every_vertex_face_normal_and_colour():
    mesh = pm.Mesh.load(APE, scale=0.001)
    tm = mesh.to_trimesh()
    assert isinstance(tm, trimesh.Trimesh) and len(tm.vertices) == len(mesh.vertices)
    np.testing.assert_array_equal(tm.faces, mesh.faces)
    back = pm.Mesh.from_trimesh(tm)
    np.testing.assert_array_equal(back.vertices, mesh.vertices)
    np.testing.assert_array_equal(back.faces, mesh.faces)
    np.testing.assert_allclose(back.normals, mesh.normals, atol=1e-6)
    np.testing.assert_array_equal(back.colors, mesh.colors)


def test_units_and_the_enclosed_volume_agree_with_trimesh():
    tm = trimesh.creation.box(extents=(100.0, 50.0, 20.0))  # millimetres
    mesh = pm.Mesh.from_trimesh(tm, scale=0.001)
    assert mesh.is_closed
    assert mesh.volume == pytest.approx(tm.volume * 1e-9, rel=1e-12)
    assert mesh.diameter == pytest.approx(np.linalg.norm([0.1, 0.05, 0.02]))
    assert mesh.colors is None  # a box has face colours by default, not vertex colours
    np.testing.assert_allclose(mesh.to_trimesh(scale=1000.0).vertices, tm.vertices, atol=1e-9)


def test_vertex_colours_drop_alpha():
    tm = trimesh.creation.icosphere(subdivisions=1)
    rgba = np.tile([10, 20, 30, 128], (len(tm.vertices), 1)).astype(np.uint8)
    tm.visual.vertex_colors = rgba
    mesh = pm.Mesh.from_trimesh(tm)
    np.testing.assert_array_equal(mesh.colors, rgba[:, :3])


@pytest.mark.parametrize("bad, needle", [(np.zeros((3, 3)), "expected a trimesh.Trimesh"), ("ape.ply", "trimesh")])
def test_not_a_trimesh_is_refused(bad, needle):
    with pytest.raises(ValueError, match=needle):
        pm.Mesh.from_trimesh(bad)


def test_bad_scale_is_refused():
    tm = trimesh.creation.box()
    with pytest.raises(ValueError, match="scale"):
        pm.Mesh.from_trimesh(tm, scale=-1.0)
    with pytest.raises(ValueError, match="scale"):
        pm.Mesh.from_trimesh(tm).to_trimesh(scale=float("nan"))


def test_to_trimesh_without_trimesh_says_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "trimesh", None)  # an import of it now fails
    mesh = pm.Mesh.from_trimesh(trimesh.creation.box())
    with pytest.raises(ImportError, match="pip install trimesh"):
        mesh.to_trimesh()
