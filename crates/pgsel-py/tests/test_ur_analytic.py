"""The closed-form UR IK oracle (ur_analytic.py) against Pinocchio's forward kinematics of
example-robot-data's UR URDFs: the URDF -> DH mapping, every solution reaching the
target, the configuration that made the target being among them, the solution counts (and
a multi-start numerical IK finding no solution the oracle misses), the degenerate cases,
and expand_in_limits on the ERD UR5's limits."""

from __future__ import annotations

import itertools
import math
from collections import Counter

import numpy as np
import pytest

from conftest import ERD_UR5, REQUIRE, pin_reduced
from ur_analytic import URDF, expand_in_limits, same_branch, ur_fk, ur_solutions, wrap

MODELS = ["ur5", "ur3", "ur10"]
N_RANDOM = 500
POS_TOL = 1e-9  # m
ROT_TOL = 1e-9  # rad


class Ur:
    def __init__(self, pin, name, urdf):
        self.pin, self.name, self.urdf = pin, name, urdf
        _, self.model = pin_reduced(pin, urdf, "tool0", {})
        assert self.model.nq == 6
        self.data = self.model.createData()
        self.fid = self.model.getFrameId("tool0", pin.FrameType.BODY)
        self.lower = self.model.lowerPositionLimit.copy()
        self.upper = self.model.upperPositionLimit.copy()

    def fk(self, q) -> np.ndarray:
        self.pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        return self.data.oMf[self.fid].homogeneous.copy()

    def errors(self, q, target):
        t = self.fk(q)
        pos = float(np.linalg.norm(t[:3, 3] - target[:3, 3]))
        rot = float(np.linalg.norm(self.pin.log3(t[:3, :3].T @ target[:3, :3])))
        return pos, rot

    def random_q(self, rng, n):
        return [rng.uniform(self.lower, self.upper) for _ in range(n)]


_cache: dict = {}


@pytest.fixture(params=MODELS)
def ur(request, pin, erd) -> Ur:
    name = request.param
    urdf = erd / URDF[name]
    assert URDF["ur5"] == ERD_UR5
    if not urdf.is_file():
        if name == "ur5" and REQUIRE:
            pytest.fail(f"{urdf} is missing")
        pytest.skip(f"{urdf} is not in this example-robot-data")
    if name not in _cache:
        _cache[name] = Ur(pin, name, urdf)
    return _cache[name]


@pytest.fixture
def ur5(pin, erd) -> Ur:
    urdf = erd / ERD_UR5
    if not urdf.is_file():
        if REQUIRE:
            pytest.fail(f"{urdf} is missing")
        pytest.skip(f"{urdf} is not in this example-robot-data")
    if "ur5" not in _cache:
        _cache["ur5"] = Ur(pin, "ur5", urdf)
    return _cache["ur5"]


def test_root_frame_is_base_link(ur):
    """The URDF's root is `world`, fixed to `base_link` at the identity: a pose in the
    root frame is a pose in base_link."""
    m, d = ur.model, ur.data
    ur.pin.framesForwardKinematics(m, d, np.zeros(6))
    for name in ("world", "base_link"):
        fid = m.getFrameId(name)
        assert fid < len(m.frames), name
        np.testing.assert_array_equal(d.oMf[fid].homogeneous, np.eye(4))


def test_dh_mapping_matches_pinocchio(ur):
    """T_base_link_tool0(q) = Rz(pi) . T06_DH(q), q_urdf = q_dh, tool0 = DH flange."""
    rng = np.random.default_rng(7)
    worst = 0.0
    for q in ur.random_q(rng, 200):
        worst = max(worst, float(np.abs(ur_fk(q, ur.name) - ur.fk(q)).max()))
    # the residual is the URDF's rounded angles (1.57079632679 = pi/2 - 5e-12)
    assert worst <= 1e-10, worst


def test_solutions_reach_target_and_contain_the_source(ur):
    rng = np.random.default_rng({"ur5": 1, "ur3": 2, "ur10": 3}[ur.name])
    counts = Counter()
    max_pos = max_rot = max_dq = 0.0
    for k, q in enumerate(ur.random_q(rng, N_RANDOM)):
        target = ur.fk(q)
        sols = ur_solutions(target, ur.name)
        counts[len(sols)] += 1
        # generic pose: 2 elbow solutions per (shoulder, wrist) branch that reaches
        assert len(sols) in (2, 4, 6, 8), (k, q, len(sols))
        for i, s in enumerate(sols):
            assert s.shape == (6,)
            assert np.all(s > -math.pi) and np.all(s <= math.pi)
            pos, rot = ur.errors(s, target)
            max_pos, max_rot = max(max_pos, pos), max(max_rot, rot)
            assert pos <= POS_TOL and rot <= ROT_TOL, (k, i, q, s, pos, rot)
            for j in range(i):
                assert not same_branch(s, sols[j], 1e-6), (k, i, j)
        matches = [s for s in sols if same_branch(s, q)]
        assert len(matches) == 1, (k, q, sols)
        d = np.abs(np.mod(matches[0] - q + math.pi, 2 * math.pi) - math.pi)
        max_dq = max(max_dq, float(d.max()))
    print(f"\n{ur.name}: counts {dict(sorted(counts.items()))}, max |dp| {max_pos:.2e} m, "
          f"max rot {max_rot:.2e} rad, max |q - q_src| {max_dq:.2e} rad")
    # reachable poses near the workspace's edge have fewer than 8 (a (shoulder, wrist)
    # branch's planar target out of the elbow's reach), but most have all 8
    assert counts[8] >= 0.5 * N_RANDOM, counts


def _newton(ur, target, q0, iters=60):
    """Plain Newton on SE(3) with Pinocchio alone (log6 error, local Jacobian)."""
    pin, m, d = ur.pin, ur.model, ur.data
    goal = pin.SE3(target[:3, :3], target[:3, 3])
    q = q0.copy()
    for _ in range(iters):
        pin.framesForwardKinematics(m, d, q)
        err = pin.log6(d.oMf[ur.fid].actInv(goal)).vector
        if np.linalg.norm(err) < 1e-12:
            return q
        j = pin.computeFrameJacobian(m, d, q, ur.fid, pin.LOCAL)
        dq = np.linalg.lstsq(j, err, rcond=None)[0]
        n = np.linalg.norm(dq)
        q = q + (dq if n < 0.5 else dq * (0.5 / n))
    return None


def test_no_solution_missed_by_multistart_newton(ur):
    """Independent count check: Newton from many random seeds converges only to the
    oracle's solutions, on poses with 8 and with fewer solutions."""
    rng = np.random.default_rng(11)
    poses = {8: [], "fewer": []}
    for q in ur.random_q(rng, 400):
        t = ur.fk(q)
        key = 8 if len(ur_solutions(t, ur.name)) == 8 else "fewer"
        if len(poses[key]) < 6:
            poses[key].append(t)
    found_total = oracle_total = 0
    for key, targets in poses.items():
        for t in targets:
            sols = ur_solutions(t, ur.name)
            hit = set()
            for _ in range(24):
                q = _newton(ur, t, rng.uniform(-math.pi, math.pi, 6))
                if q is None:
                    continue
                idx = [i for i, s in enumerate(sols) if same_branch(s, q)]
                assert idx, (key, "Newton found a solution the oracle misses", wrap(q), sols)
                hit.update(idx)
            found_total += len(hit)
            oracle_total += len(sols)
    print(f"\n{ur.name}: multistart Newton found {found_total} of {oracle_total} oracle solutions")
    assert found_total >= 0.75 * oracle_total


def test_wrist_singularity_is_skipped_with_a_warning(ur5):
    q = np.array([0.3, -1.0, 1.2, 0.4, 0.0, 0.5])
    t = ur5.fk(q)
    with pytest.warns(RuntimeWarning, match="wrist singularity"):
        sols = ur_solutions(t, "ur5")
    assert len(sols) == 4  # the other shoulder branch is not singular here
    for s in sols:
        assert abs(math.sin(s[4])) > 1e-3
        pos, rot = ur5.errors(s, t)
        assert pos <= POS_TOL and rot <= ROT_TOL


def test_elbow_and_shoulder_degenerate_cases(ur5):
    from ur_analytic import DH

    _, a2, a3, _, d5, _ = DH["ur5"]
    q_elbow = np.array([0.3, -1.0, 0.0, 0.4, 0.7, 0.5])  # arm stretched: elbow roots coincide
    q2, q3 = -math.pi / 2, 0.1  # wrist centre above the shoulder: shoulder roots coincide
    q234 = math.asin(-(a2 * math.cos(q2) + a3 * math.cos(q2 + q3)) / d5)
    q_shoulder = np.array([0.3, q2, q3, q234 - q2 - q3, 0.7, 0.5])
    for q, n in ((q_elbow, 5), (q_shoulder, 4)):
        t = ur5.fk(q)
        sols = ur_solutions(t, "ur5")
        assert len(sols) == n, (q, sols)
        assert sum(same_branch(s, q) for s in sols) == 1
        for i, s in enumerate(sols):
            pos, rot = ur5.errors(s, t)
            assert pos <= POS_TOL and rot <= ROT_TOL
            assert not any(same_branch(s, o, 1e-6) for o in sols[:i])


def test_unreachable_is_empty(ur5):
    t = np.eye(4)
    t[:3, 3] = [2.0, 0.0, 0.3]
    assert ur_solutions(t, "ur5") == []
    t[:3, 3] = [0.0, 0.0, 0.3]  # wrist centre inside the d4 cylinder about the base axis
    assert ur_solutions(t, "ur5") == []


def _brute_copies(q, lo, hi):
    return [[qi + 2 * math.pi * k for k in range(-4, 5) if l <= qi + 2 * math.pi * k <= h]
            for qi, l, h in zip(q, lo, hi)]


def test_expand_in_limits_on_erd_ur5_limits(ur5):
    lo, hi = ur5.lower, ur5.upper
    assert np.allclose(hi, [2 * math.pi] * 2 + [math.pi] + [2 * math.pi] * 3, atol=1e-10)
    assert np.allclose(lo, -hi)
    rng = np.random.default_rng(5)
    total = 0
    for q in ur5.random_q(rng, N_RANDOM):
        t = ur5.fk(q)
        sols = ur_solutions(t, "ur5")
        src_seen = 0
        for s in sols:
            copies = np.array(expand_in_limits(s, lo, hi))
            # the same set as a brute force over k in [-4, 4] per joint
            want = np.array(list(itertools.product(*_brute_copies(s, lo, hi))))
            assert copies.shape == want.shape, (s, copies.shape, want.shape)
            np.testing.assert_allclose(copies[np.lexsort(copies.T)], want[np.lexsort(want.T)], atol=1e-12)
            total += len(copies)
            assert np.all(copies >= lo) and np.all(copies <= hi)
            d = np.abs(np.mod(copies - s + math.pi, 2 * math.pi) - math.pi)
            assert np.all(d <= 1e-9)
            assert len({tuple(np.round(c, 6)) for c in copies}) == len(copies)
            # all of them: the in-limit configuration that made the pose is one
            src_seen += int(np.sum(np.all(np.abs(copies - q) <= 1e-6, axis=1)))
        assert src_seen == 1, (q, sols)
    assert total > 0
    print(f"\nur5: {total} in-limit copies of the solutions of {N_RANDOM} poses")


def test_expand_in_limits_edges():
    lo = np.array([-2 * math.pi, -math.pi, -1.0, 0.0, -6.28318530718, 0.0])
    hi = -lo.copy()
    hi[3], hi[5] = 2 * math.pi, 0.5
    q = np.array([0.0, 0.0, 0.5, 0.0, 0.0, 3.0])
    # joint 5: 3 - 2 pi < 0 and 3 > 0.5: no copy at all
    assert expand_in_limits(q, lo, hi) == []
    q[5] = 0.25
    copies = expand_in_limits(q, lo, hi)
    # -2pi, 0, 2pi | -pi..pi: 0 only | 0.5 only | 0, 2pi | the ERD limit 6.28318530718 > 2pi: 3 | 0.25
    assert len(copies) == 3 * 1 * 1 * 2 * 3 * 1


def test_same_branch_and_wrap():
    a = np.array([math.pi, -math.pi + 1e-12, 0.1, -0.1, 3.0, -3.0])
    assert same_branch(a, a + 2 * math.pi * np.array([1, -1, 2, 0, -3, 1]))
    assert same_branch(a, wrap(a), 1e-9)
    assert not same_branch(a, a + np.array([0, 0, 0, 0, 0, 1e-5]))
    w = wrap([math.pi, -math.pi, 3 * math.pi, 0.0])
    assert np.all(w > -math.pi) and np.all(w <= math.pi)
    assert w[0] == math.pi and w[1] == math.pi
