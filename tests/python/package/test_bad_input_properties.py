"""Random bad input across the public API (hypothesis): arrays of any dtype, shape and memory
layout, with NaN, infinity and huge values, and arbitrary JSON for the command line's input
files. Every call either succeeds or raises ValueError or TypeError (MemoryError for a request
larger than the memory); anything else, a crash or a hang is a failure. Hypothesis shrinks a
failing case to a small one and prints it."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from hypothesis.extra import numpy as hnp  # noqa: E402

import posemotion as pm  # noqa: E402
from posemotion import linemod  # noqa: E402
from posemotion.app.cli import main  # noqa: E402

ALLOWED = (ValueError, TypeError, MemoryError)
SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])

DTYPES = st.sampled_from([np.uint8, np.uint16, np.int32, np.int64, np.float32, np.float64, np.bool_, np.complex64])
SPECIAL = st.sampled_from([0.0, -0.0, 1.0, -1.0, math.nan, math.inf, -math.inf, 1e308, -1e308, 1e-320])


@st.composite
def arrays(draw, max_dims: int = 3, max_side: int = 6):
    """Any small array, sometimes non-contiguous (a transposed or strided view) or with special values."""
    dtype = np.dtype(draw(DTYPES))
    shape = draw(hnp.array_shapes(min_dims=0, max_dims=max_dims, min_side=0, max_side=max_side))
    a = draw(hnp.arrays(dtype, shape))
    if a.dtype.kind == "f" and a.size and draw(st.booleans()):
        flat = a.reshape(-1)
        with np.errstate(over="ignore"):  # 1e308 in a float32 array is infinity, as intended
            flat[draw(st.integers(0, a.size - 1))] = draw(SPECIAL)
    layout = draw(st.sampled_from(["plain", "transposed", "strided", "broadcast"]))
    if layout == "transposed" and a.ndim >= 2:
        a = a.T
    elif layout == "strided" and a.ndim >= 1 and a.shape[0] > 1:
        a = a[::2]
    elif layout == "broadcast" and a.ndim >= 1 and a.shape[0] >= 1:
        a = np.broadcast_to(a[:1], (draw(st.integers(0, 8)),) + a.shape[1:])
    return a


def poses():
    """A 4x4 pose, often broken: a scaled or reflected rotation, NaN, a wrong last row, a wrong shape."""

    @st.composite
    def build(draw):
        H = np.eye(4)
        kind = draw(st.sampled_from(["good", "scaled", "reflected", "special", "last_row", "shape"]))
        H[:3, 3] = draw(st.lists(st.floats(-10, 10), min_size=3, max_size=3))
        if kind == "scaled":
            H[:3, :3] *= draw(st.floats(0.5, 2.0))
        elif kind == "reflected":
            H[0, 0] = -1.0
        elif kind == "special":
            H[draw(st.integers(0, 3)), draw(st.integers(0, 3))] = draw(SPECIAL)
        elif kind == "last_row":
            H[3, draw(st.integers(0, 3))] = draw(st.floats(-2, 2))
        elif kind == "shape":
            return draw(arrays(max_dims=3, max_side=5))
        return H

    return build()


def _calls_only_allowed_errors(fn, *args, **kwargs):
    try:
        fn(*args, **kwargs)
    except ALLOWED:
        pass


@SETTINGS
@given(a=arrays())
def test_geometry_entry_points(a):
    for fn in (pm.se3_exp, pm.se3_log, pm.so3_log, pm.skew, pm.vee, pm.project_to_so3, pm.rigid_inverse):
        _calls_only_allowed_errors(fn, a)
    _calls_only_allowed_errors(pm.rodrigues, a, 0.3)
    _calls_only_allowed_errors(pm.validate_pose, a)


@SETTINGS
@given(start=poses(), end=poses(), v=st.sampled_from([0.1, 0.0, -1.0, math.nan, math.inf, (0.1, 0.2, 0.3), True]))
def test_motion_planning(start, end, v):
    def plan():
        limits = pm.MotionLimits(
            linear_velocity=v,
            linear_acceleration=0.5,
            linear_jerk=2.0,
            angular_velocity=0.5,
            angular_acceleration=1.0,
            angular_jerk=4.0,
        )
        motion = pm.plan_motion(start, end, limits)
        H = motion.pose(np.linspace(0.0, motion.duration, 5))
        assert np.all(np.isfinite(H))

    _calls_only_allowed_errors(plan)


@SETTINGS
@given(points=arrays(max_dims=2), other=arrays(max_dims=2), threads=st.sampled_from([0, 1, 2, -1, 5000]))
def test_point_set_entry_points(points, other, threads):
    _calls_only_allowed_errors(pm.voxel_downsample, points, 0.01)
    _calls_only_allowed_errors(pm.estimate_normals, points, num_threads=threads)
    _calls_only_allowed_errors(pm.estimate_covariances, points, num_threads=threads)
    _calls_only_allowed_errors(pm.icp, points, other, np.eye(4), num_threads=threads)


@SETTINGS
@given(depth=arrays(max_dims=3, max_side=8), K=arrays(max_dims=2, max_side=4))
def test_depth_entry_points(depth, K):
    _calls_only_allowed_errors(pm.depth_to_points, depth, K)
    _calls_only_allowed_errors(pm.depth_to_points, depth, np.array([[50.0, 0, 4], [0, 50.0, 4], [0, 0, 1]]))


@pytest.fixture(scope="module")
def detector():
    rng = np.random.default_rng(2)
    color = (rng.random((32, 40, 3)) * 255).astype(np.uint8)
    mask = np.zeros((32, 40), np.uint8)
    mask[8:24, 10:30] = 1
    det = linemod.Detector(modalities=("color_gradient", "color_names"), T=(2, 4), num_features=12)
    det.add_template("a", color, mask)
    return det


@settings(SETTINGS, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(color=arrays(max_dims=3, max_side=40), mask=arrays(max_dims=3, max_side=40), threshold=SPECIAL)
def test_detector_entry_points(detector, color, mask, threshold):
    _calls_only_allowed_errors(detector.match, color, threshold=threshold)
    _calls_only_allowed_errors(detector.match, color)
    probe = linemod.Detector(modalities=("color_gradient",), T=(2, 4), num_features=12)
    _calls_only_allowed_errors(probe.add_template, "b", color, mask)
    _calls_only_allowed_errors(pm.io.write_png, "/dev/null/never.png", color)


JSON = st.recursive(
    st.none() | st.booleans() | st.floats(allow_nan=False) | st.integers() | st.text(max_size=8),
    lambda children: st.lists(children, max_size=5) | st.dictionaries(st.text(max_size=8), children, max_size=5),
    max_leaves=20,
)


@st.composite
def near_valid_json(draw):
    """Poses, limits and cameras as the CLI reads them, with one value replaced by arbitrary JSON."""
    base = {
        "poses": [np.eye(4).tolist(), [[1, 0, 0, 0.1], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]],
        "limits": {
            "linear_velocity": 0.1,
            "linear_acceleration": 0.2,
            "linear_jerk": 1.0,
            "angular_velocity": 0.3,
            "angular_acceleration": 0.6,
            "angular_jerk": 2.0,
        },
        "camera": {"fx": 500.0, "fy": 500.0, "cx": 320.0, "cy": 240.0, "width": 640, "height": 480},
    }
    which = draw(st.sampled_from(sorted(base)))
    doc = base[which]
    if isinstance(doc, dict):
        key = draw(st.sampled_from(sorted(doc)))
        doc[key] = draw(JSON)
    elif draw(st.booleans()):
        doc[1][draw(st.integers(0, 3))][draw(st.integers(0, 3))] = draw(JSON)
    else:
        doc = draw(JSON)
    base[which] = doc
    return base


@settings(SETTINGS, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(docs=near_valid_json())
def test_cli_json_inputs_never_give_an_internal_error(tmp_path_factory, docs):
    d = tmp_path_factory.mktemp("json")
    for name, doc in docs.items():
        (d / f"{name}.json").write_text(json.dumps(doc))
    code = main(["-q", "plan", str(d / "poses.json"), "--limits", str(d / "limits.json"), "--rate", "50"])
    assert code in (0, 2)
    mesh = d / "tri.obj"
    mesh.write_text("v 0 0 0\nv 0.01 0 0\nv 0 0.01 0\nf 1 2 3\n")
    args = [
        "-q",
        "train",
        str(mesh),
        "--class-id",
        "t",
        "--camera",
        str(d / "camera.json"),
        "--scale",
        "1",
        "--views",
        "1",
        "--output",
        str(d / "d.pmd"),
    ]
    assert main(args) in (0, 2)


@SETTINGS
@given(vertices=arrays(max_dims=2), faces=arrays(max_dims=2), normals=st.none() | arrays(max_dims=2))
def test_mesh_construction(vertices, faces, normals):
    _calls_only_allowed_errors(pm.Mesh, vertices, faces, normals=normals)


@pytest.fixture(scope="module")
def estimator(detector):
    v = np.array([[0, 0, 0], [0.05, 0, 0], [0, 0.05, 0], [0, 0, 0.05]], float)
    mesh = pm.Mesh(v, np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]))
    return pm.PoseEstimator(detector, {"a": mesh}, threshold=50.0)


@settings(SETTINGS, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(color=arrays(max_dims=3, max_side=40), depth=st.none() | arrays(max_dims=3, max_side=40), K=poses())
def test_pose_estimator_entry_point(estimator, color, depth, K):
    K3 = K[:3, :3] if isinstance(K, np.ndarray) and K.shape == (4, 4) else K
    _calls_only_allowed_errors(estimator.estimate, color, depth, K3)
    good = np.zeros((32, 40, 3), np.uint8)
    _calls_only_allowed_errors(estimator.estimate, good, depth, np.array([[50.0, 0, 20], [0, 50.0, 16], [0, 0, 1]]))
