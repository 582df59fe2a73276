"""`posemotion.setpoints`: sampling at a rate, the CSV format, limits from JSON."""

import numpy as np
import pytest

import posemotion as pm
from posemotion.motion import setpoints
from posemotion.motion.tasks import BOTTLE_LIMITS, BOTTLE_POSES


@pytest.fixture(scope="module")
def seq():
    return pm.MotionSequence(
        [BOTTLE_POSES["H3"], BOTTLE_POSES["H4"], BOTTLE_POSES["H5"]],
        [BOTTLE_LIMITS["lift"], BOTTLE_LIMITS["pour"]],
        rest=0.5,
        start_time=1.0,
    )


def test_sample_covers_the_sequence_at_the_rate_and_ends_on_the_last_pose(seq):
    pts = setpoints.sample(seq, 250.0)
    assert pts.t[0] == seq.start_time and pts.t[-1] == pytest.approx(seq.end_time, abs=1e-12)
    np.testing.assert_allclose(np.diff(pts.t)[:-1], 1 / 250, atol=1e-12)
    np.testing.assert_allclose(pts.H[-1], BOTTLE_POSES["H5"], atol=1e-12)
    H, tw, acc, jerk = seq.sample(pts.t[::97])
    np.testing.assert_array_equal(pts.H[::97], H)
    np.testing.assert_array_equal(pts.jerk[::97], jerk)


@pytest.mark.parametrize("rate", [0, -1, float("nan"), float("inf"), True])
def test_sample_rejects_bad_rates(seq, rate):
    with pytest.raises(ValueError, match="rate"):
        setpoints.sample(seq, rate)


def test_sample_rejects_what_is_not_a_sequence():
    with pytest.raises(ValueError, match="seq"):
        setpoints.sample([np.eye(4)], 100.0)


def test_csv_round_trip_keeps_nanometres(tmp_path, seq):
    pts = setpoints.sample(seq, 100.0)
    path = setpoints.write_csv(tmp_path / "sub" / "sp.csv", pts)
    assert path.read_text().splitlines()[0] == ",".join(setpoints.CSV_COLUMNS)
    t, H, tw = setpoints.read_csv(path)
    np.testing.assert_allclose(t, pts.t, atol=1e-9)
    np.testing.assert_allclose(H, pts.H, atol=1e-9)
    np.testing.assert_allclose(tw, pts.twist, atol=1e-9)


def test_read_csv_rejects_other_files(tmp_path):
    p = tmp_path / "x.csv"
    p.write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match="header"):
        setpoints.read_csv(p)
    with pytest.raises(ValueError, match="no such file"):
        setpoints.read_csv(tmp_path / "none.csv")


def test_limits_round_trip_and_errors():
    d = setpoints.limits_to_dict(BOTTLE_LIMITS["lift"])
    assert d["linear_velocity"] == [0.03, 0.06, 0.02]
    lim = setpoints.limits_from_dict(d)
    np.testing.assert_array_equal(lim.linear_velocity, [0.03, 0.06, 0.02])
    with pytest.raises(ValueError, match="unknown speed"):
        setpoints.limits_from_dict(dict(d, speed=1.0))
    with pytest.raises(ValueError, match="missing linear_jerk"):
        setpoints.limits_from_dict({k: v for k, v in d.items() if k != "linear_jerk"})
    with pytest.raises(ValueError, match="angular_velocity"):
        setpoints.limits_from_dict(dict(d, angular_velocity=-1.0))
    with pytest.raises(ValueError, match="limits"):
        setpoints.limits_from_dict(dict(d, angular_velocity="fast"))


def test_peak_is_relative_to_a_norm_or_per_axis_limit():
    v = np.array([[0.03, 0.0, 0.04], [0.0, 0.01, 0.0]])
    assert setpoints.peak(v, 0.1) == pytest.approx(0.5)
    assert setpoints.peak(v, [0.06, 0.1, 0.02]) == pytest.approx(2.0)
