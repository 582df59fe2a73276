"""`Arm.ik`: random reachable poses are solved to 1e-6 m / 1e-6 rad; failures are results."""

import numpy as np
import pytest


def test_random_reachable_poses_are_solved_within_the_limits(panda):
    rng = np.random.default_rng(7)
    q_true = panda.random_q(rng, 300)
    results = [panda.ik(panda.fk(q)) for q in q_true]
    solved = [r for r in results if r.success]
    assert len(solved) >= 299, [r.reason for r in results if not r.success]  # >= 99.5 %
    assert max(r.position_error for r in solved) <= 1e-6
    assert max(r.rotation_error for r in solved) <= 1e-6
    for r in solved:
        assert np.all(r.q >= panda.limits.lower) and np.all(r.q <= panda.limits.upper)
    # the reported errors are the true ones
    r = solved[0]
    H = panda.fk(r.q)
    target = panda.fk(q_true[0])
    assert np.linalg.norm(H[:3, 3] - target[:3, 3]) == pytest.approx(r.position_error, abs=1e-12)


def test_a_pose_out_of_reach_is_a_failure_result_not_an_exception(panda):
    H = np.eye(4)
    H[:3, 3] = [2.0, 0.0, 0.5]  # the Panda reaches about 0.85 m
    r = panda.ik(H, restarts=3)
    assert not r.success and not r
    assert "no solution" in r.reason and r.position_error > 1.0 and r.restarts == 3
    assert np.all(r.q >= panda.limits.lower) and np.all(r.q <= panda.limits.upper)


def test_a_seed_near_the_solution_converges_in_few_iterations(panda):
    q = np.array([0.2, 0.3, -0.4, -1.5, 0.5, 1.9, 0.1])
    r = panda.ik(panda.fk(q), q + 0.05)
    assert r.success and r.restarts == 0 and r.iterations <= 8


def test_bad_arguments_are_refused(panda):
    with pytest.raises(ValueError, match="H_world_tool"):
        panda.ik(np.ones((3, 3)))
    with pytest.raises(ValueError, match="q_seed"):
        panda.ik(np.eye(4), np.zeros(3))
    with pytest.raises(ValueError, match="position_tolerance"):
        panda.ik(np.eye(4), position_tolerance=0.0)
    with pytest.raises(ValueError, match="restarts"):
        panda.ik(np.eye(4), restarts=-1)
