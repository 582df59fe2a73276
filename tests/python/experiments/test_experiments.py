"""posemotion.experiments: the noise model, the turntable similarity curve (report 3.5),
the 3.6.2 experiments and the measured orientation error, at small sizes."""

from pathlib import Path

import numpy as np
import pytest

import posemotion as pm
from posemotion import experiments as ex

ROOT = Path(__file__).resolve().parents[3]
APE = ROOT / "tests/data/lmo_sample/models/obj_000001.ply"
DRILLER = ROOT / "tests/data/lmo_sample/models/obj_000008.ply"


@pytest.fixture(scope="module")
def driller():
    return pm.Mesh.load(DRILLER, scale=0.001)


@pytest.fixture(scope="module")
def ape():
    return pm.Mesh.load(APE, scale=0.001)


# ----------------------------------------------------------------------------- noise model


def test_depth_noise_statistics_match_the_documented_model():
    noise = ex.NoiseModel(edge_dropout=0.0)
    rng = np.random.default_rng(1)
    for z in (0.6, 1.0, 1.6):
        out = noise.depth(np.full((50, 50), z, np.float32), 40, rng).astype(np.float64) / 1000.0
        sigma = 0.0012 + 0.0019 * (z - 0.4) ** 2  # Nguyen et al. 2012
        assert noise.sigma_z(z) == pytest.approx(sigma)
        # Rounding to whole millimetres adds (1 mm)^2 / 12 of variance.
        assert out.std() == pytest.approx(np.sqrt(sigma**2 + 1e-6 / 12), rel=0.03)
        assert out.mean() == pytest.approx(z, abs=2e-4)


def test_depth_noise_keeps_holes_and_drops_edges_at_the_documented_rate():
    d = np.zeros((40, 40), np.float32)
    d[10:30, 10:30] = 1.0
    noise = ex.NoiseModel(edge_dropout=0.5)
    edge = noise.edge_pixels(d)
    assert edge.sum() == 4 * 20 - 4  # the square's border ring
    out = noise.depth(d, 200, np.random.default_rng(2))
    assert np.all(out[:, d == 0] == 0)
    dropped = out == 0
    assert dropped[:, edge].mean() == pytest.approx(0.5, abs=0.03)
    assert dropped[:, (d > 0) & ~edge].mean() == 0.0


def test_colour_noise_has_the_documented_gain_and_pixel_noise():
    noise = ex.NoiseModel(color_sigma=2.5, gain_sigma=0.05)
    img = np.full((40, 40, 3), 120, np.uint8)
    out = noise.color(img, 400, np.random.default_rng(3)).astype(np.float64)
    gains = out.mean(axis=(1, 2, 3)) / 120.0
    assert gains.mean() == pytest.approx(1.0, abs=0.01)
    assert gains.std() == pytest.approx(0.05, rel=0.12)
    residual = out - out.mean(axis=(1, 2, 3), keepdims=True)
    assert residual.std() == pytest.approx(np.sqrt(2.5**2 + 1 / 12), rel=0.03)


def test_colour_noise_mean_gain():
    out = ex.NoiseModel(color_sigma=0.0, gain_sigma=0.0, gain=0.5).color(
        np.full((4, 4, 3), 200, np.uint8), 2, np.random.default_rng(0)
    )
    assert np.all(out == 100)


def test_noise_model_rejects_bad_parameters():
    with pytest.raises(ValueError, match="color_sigma"):
        ex.NoiseModel(color_sigma=-1.0)
    with pytest.raises(ValueError, match="edge_dropout"):
        ex.NoiseModel(edge_dropout=1.5)
    with pytest.raises(ValueError, match="color"):
        ex.NoiseModel().color(np.zeros((4, 4), np.uint8), 1, np.random.default_rng())


# ----------------------------------------------------------------------------- turntable


def test_turntable_pose_matches_the_report_setup(ape):
    T, T_cam_table = ex.turntable_pose(ape, 0.0, camera_distance=1.0, camera_height=0.4)
    centre = 0.5 * (ape.bounds[0] + ape.bounds[1])
    assert np.allclose(T[:3, :3] @ centre + T[:3, 3], [0, 0, 1.0], atol=1e-9)  # centre on the axis, 1 m
    cam_in_table = -T_cam_table[:3, :3].T @ T_cam_table[:3, 3]
    assert cam_in_table[2] == pytest.approx(0.4)
    T10, _ = ex.turntable_pose(ape, 10.0)
    R = T[:3, :3].T @ T10[:3, :3]  # object rotation between the two, object frame
    assert np.degrees(np.arccos((np.trace(R) - 1) / 2)) == pytest.approx(10.0)
    assert np.allclose(R[:, 2], [0, 0, 1])  # about the object's z axis


@pytest.fixture(scope="module")
def driller_curve(driller):
    angles = (-20, -15, -10, -8, -6, -4, -2, 0, 2, 5, 10, 15, 20)
    return ex.similarity_curve(None, driller, registered_deg=(0.0, -10.0), observed_deg=angles, observations=6, seed=0)


def test_similarity_peaks_at_the_registered_angle_and_falls_off(driller_curve):
    c = driller_curve
    assert c.mean.shape == (2, len(c.x)) and c.samples.shape == (2, len(c.x), 6)
    for k, reg in enumerate(c.registered):
        i = int(np.argmin(np.abs(c.x - reg)))
        peak = c.mean[k].max()
        assert c.mean[k, i] >= peak - 2 * c.std[k].max() - 1e-9  # the maximum, within noise
        assert c.mean[k, i] > 90.0  # an observation like the training view

    def m0(a):
        return c.at(a, 0)[0]

    assert m0(-20) < m0(-10) < m0(0) and m0(20) < m0(10) < m0(0)
    assert m0(0) - max(m0(-20), m0(20)) > 10.0
    assert np.all(c.std > 0)  # the noise does reach the similarity


def test_recognised_set_switches_between_the_registered_angles(driller_curve):
    c = driller_curve
    assert c.recognised[c.x == 0][0] == 0 and c.recognised[c.x == -10][0] == 1
    assert c.recognised[c.x == 10][0] == 0 and c.recognised[c.x == -20][0] == 1
    assert len(c.switch_angles_deg) == 1
    assert -8.0 <= c.switch_angles_deg[0] <= -2.0


def test_similarity_curve_is_seeded(ape):
    kw = dict(registered_deg=(0.0,), observed_deg=(0, 10), observations=3, modalities=("color_gradient",))
    a = ex.similarity_curve(None, ape, seed=5, **kw)
    b = ex.similarity_curve(None, ape, seed=5, **kw)
    assert np.array_equal(a.samples, b.samples)
    assert a.modalities == ("color_gradient",)


def test_background_frame_is_used(ape):
    frame = pm.imageio.read_color(ROOT / "tests/data/lmo_sample/rgb/000003.png")
    kw = dict(registered_deg=(0.0,), observed_deg=(0, 10), observations=2, modalities=("color_gradient",), seed=1)
    plain = ex.similarity_curve(None, ape, **kw)
    clutter = ex.similarity_curve(None, ape, background=frame, **kw)
    assert not np.array_equal(plain.samples, clutter.samples)
    assert clutter.mean[0, 0] > 90.0  # still recognised on the real frame


def test_detector_settings_are_copied_not_mutated(ape):
    det = pm.linemod.Detector(modalities=("color_gradient",), T=(4, 8))
    c = ex.similarity_curve(det, ape, registered_deg=(0.0,), observed_deg=(0,), observations=2)
    assert len(det) == 0 and c.modalities == ("color_gradient",)


def test_distance_and_roll_fall_off_from_the_registered_value(driller):
    d = ex.similarity_vs_distance(None, driller, registered_m=(1.0,), observed_m=(0.7, 1.0, 1.4), observations=3)
    assert d.x_label == "camera distance [m]"
    assert d.mean[0, 1] > d.mean[0, 0] and d.mean[0, 1] > d.mean[0, 2]
    r = ex.similarity_vs_roll(None, driller, registered_deg=(0.0,), observed_deg=(-30, 0, 30), observations=3)
    assert r.mean[0, 1] > r.mean[0, 0] + 5 and r.mean[0, 1] > r.mean[0, 2] + 5


def test_illumination_leaves_gradients_alone_but_moves_colour_names(driller):
    kw = dict(gains=(0.5, 1.0, 2.0), observations=3)
    grad = ex.similarity_vs_illumination(None, driller, modalities=("color_gradient",), **kw)
    assert grad.x_label == "illumination gain [-]" and np.all(grad.mean[0] > 97.0)  # orientations: gain-free
    names = ex.similarity_vs_illumination(None, driller, modalities=("color_names",), **kw)
    assert names.mean[0, 2] < names.mean[0, 1] - 2.0  # saturated colours change their names
    with pytest.raises(ValueError, match="gains"):
        ex.similarity_vs_illumination(None, driller, gains=(0.0,))


def test_modality_combinations_cover_every_subset(ape):
    combos = ex.modality_combinations(
        None,
        ape,
        modalities=("color_gradient", "color_names"),
        registered_deg=(0.0,),
        observed_deg=(0, 15),
        observations=2,
    )
    assert set(combos) == {("color_gradient",), ("color_names",), ("color_gradient", "color_names")}
    for subset, c in combos.items():
        assert c.modalities == subset and c.mean[0, 0] > 95.0
        if "color_gradient" in subset:  # gradients see the turn; the ape's one colour name does not
            assert c.mean[0, 0] > c.mean[0, 1] + 3.0


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(observed_deg=()), "observed_deg"),
        (dict(registered_deg=[]), "registered_deg"),
        (dict(observations=-1), "observations"),
        (dict(observations=0), "observations"),
        (dict(modalities=("color_gradient", "sonar")), "modalities"),
        (dict(modalities=()), "modalities"),
        (dict(observed_deg=(0, float("nan"))), "observed_deg"),
        (dict(camera_height=2.0), "camera_height"),
        (dict(K=np.eye(2)), "K"),
        (dict(background=np.zeros((10, 10, 3), np.uint8)), "background"),
        (dict(noise="kinect"), "noise"),
    ],
)
def test_bad_input_raises_value_error(ape, kwargs, match):
    args = dict(registered_deg=(0.0,), observed_deg=(0,), observations=1)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        ex.similarity_curve(None, ape, **args)


def test_bad_mesh_and_detector_raise_value_error(ape):
    with pytest.raises(ValueError, match="mesh"):
        ex.similarity_curve(None, "ape.ply")
    with pytest.raises(ValueError, match="det_or_settings"):
        ex.similarity_curve(42, ape)
    with pytest.raises(ValueError, match="det_or_settings"):
        ex.similarity_curve({"modalities": ("color_gradient",), "colour": 3}, ape)
    with pytest.raises(ValueError, match="observed_m"):
        ex.similarity_vs_distance(None, ape, observed_m=(-1.0,))


def test_plot_has_labelled_axes(driller_curve):
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ex.plot_similarity_curve(driller_curve, ax)
    assert ax.get_xlabel() == "turntable angle [deg]" and "[%]" in ax.get_ylabel()
    assert len(ax.get_legend().get_texts()) == 3  # two sets and the switch marker
    plt.close(fig)


# ----------------------------------------------------------------------------- accuracy


def test_measured_orientation_error_against_the_model(ape):
    r = ex.measured_orientation_error(ape, 30, n_test=12, seed=1)
    assert r.predicted == pytest.approx(pm.accuracy.accuracy_for_templates(30))
    assert r.matched.shape == r.nearest.shape == (12,)
    assert np.all(r.matched >= r.nearest - 1e-12)  # no template is nearer than the nearest
    # The nearest template of a Fibonacci set lies within ~1.6x the model's bound.
    assert r.nearest.max() <= 1.7 * r.predicted
    assert np.median(r.matched) < 2.0 * r.predicted  # LINEMOD mostly picks a close view
    assert r.found.all()
    s = r.summary()
    assert s["n"] == 30 and s["matched_max_deg"] >= s["matched_median_deg"]


def test_measured_orientation_error_rejects_bad_input(ape):
    with pytest.raises(ValueError, match="n_templates"):
        ex.measured_orientation_error(ape, 0)
    with pytest.raises(ValueError, match="n_test"):
        ex.measured_orientation_error(ape, 10, n_test=-3)
    with pytest.raises(ValueError, match="modalities"):
        ex.measured_orientation_error(ape, 10, modalities=("x",))
