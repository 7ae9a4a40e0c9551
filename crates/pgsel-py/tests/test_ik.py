"""Robot.ik: the solution is checked with Pinocchio's forward kinematics (independent of
pgsel), limits are respected, results are deterministic, and the GIL is released."""

from __future__ import annotations

import numpy as np
import pytest

import pgsel
from conftest import count_while, needs_ik, random_states

pytestmark = needs_ik


def test_ik_reaches_poses_from_pinocchio_fk(case, pin):
    r, model = case.robot, case.model
    data = model.createData()
    fid = model.getFrameId(case.tcp, pin.FrameType.BODY)
    solved = 0
    for k, (q_true, _, _) in enumerate(random_states(model, 12, 21)):
        pin.framesForwardKinematics(model, data, q_true)
        target = data.oMf[fid].homogeneous.copy()
        # seed near the answer: a local solver must get there
        seed = np.clip(q_true + 0.2, r.lower, r.upper)
        res = r.ik(target, seed=seed)
        assert res.q.shape == (r.dof,) and res.q.dtype == np.float64
        assert np.all(res.q >= r.lower - 1e-12) and np.all(res.q <= r.upper + 1e-12)
        assert res.success, (case.name, k, res)
        assert res.reason is None and bool(res)
        pin.framesForwardKinematics(model, data, res.q)
        got = data.oMf[fid]
        assert np.linalg.norm(got.translation - target[:3, 3]) <= 1e-5
        rot_err = np.linalg.norm(pin.log3(got.rotation.T @ target[:3, :3]))
        assert rot_err <= 1e-4
        assert res.position_error <= 1e-5 and res.orientation_error <= 1e-4
        solved += 1
    assert solved == 12


def test_ik_unreachable_is_not_an_exception():
    r = pgsel.Robot.panda()
    t = np.eye(4)
    t[:3, 3] = [3.0, 0.0, 0.5]  # 3 m away: out of reach
    res = r.ik(t, restarts=2, max_iterations=50)
    assert not res.success and res.reason in ("unreachable", "singular")
    assert res.position_error > 1.0
    assert np.all(res.q >= r.lower) and np.all(res.q <= r.upper)
    assert "success=False" in repr(res)


def test_ik_is_deterministic():
    r = pgsel.Robot.panda()
    q = np.array([0.3, -0.4, 0.2, -2.1, 0.1, 1.8, 0.4])
    t = r.fk(q)
    a = r.ik(t, rng_seed=3)
    b = r.ik(t, rng_seed=3)
    np.testing.assert_array_equal(a.q, b.q)
    assert a.iterations == b.iterations


def test_ik_releases_the_gil():
    r = pgsel.Robot.panda()
    t = np.eye(4)
    # 1.02 m above the shoulder: inside the chain's reach bound (so the solver searches)
    # but beyond the Panda's real reach (~0.86 m), so every restart runs until it stalls.
    t[:3, 3] = [0.0, 0.0, 1.35]
    # One solve gives up within ~1 ms, shorter than the time the OS may take to wake the
    # counter thread on a loaded machine; 100 of them leave it ample chances (a call that
    # held the GIL would still give exactly 0).
    assert count_while(lambda: [r.ik(t, restarts=30, max_iterations=200) for _ in range(100)]) > 0
