"""pgsel.Robot against Pinocchio, live: FK and Jacobians of every frame, RNEA, gravity
and the mass matrix with and without a payload, effective mass; all at 1e-9 relative.

Robots: pgsel's bundled Panda, example-robot-data's Panda (fingers locked at 0.02) and
UR5 (TCP ``tool0``). The reference is Pinocchio's own URDF parser and algorithms on the
reduced model (see conftest.py), never pgsel itself.
"""

from __future__ import annotations

import numpy as np
import pytest

import pgsel
from conftest import BUNDLED_PANDA, assert_close, random_rotation, random_states

N_STATES = 40


def pin_payload_model(pin, model, tcp: str, mass: float, inertia, pose):
    """A copy of ``model`` with the payload rigidly added to the body carrying ``tcp``."""
    mp = model.copy()
    fr = mp.frames[mp.getFrameId(tcp, pin.FrameType.BODY)]
    y = pin.Inertia(mass, np.zeros(3), np.asarray(inertia))
    x = fr.placement * pin.SE3(pose[:3, :3], pose[:3, 3])
    mp.inertias[fr.parentJoint] = mp.inertias[fr.parentJoint] + x.act(y)
    return mp


def random_payload(seed: int):
    rng = np.random.default_rng(seed)
    mass = 1.3
    pose = np.eye(4)
    pose[:3, :3] = random_rotation(rng)
    pose[:3, 3] = rng.uniform(-0.1, 0.1, 3)
    sides = rng.uniform(0.04, 0.2, 3)
    principal = mass / 12 * np.array(
        [sides[1] ** 2 + sides[2] ** 2, sides[0] ** 2 + sides[2] ** 2, sides[0] ** 2 + sides[1] ** 2]
    )
    r = random_rotation(rng)
    inertia = r @ np.diag(principal) @ r.T
    inertia = 0.5 * (inertia + inertia.T)
    return mass, inertia, pose


def full_symmetric(m):
    m = np.array(m)
    return np.triu(m) + np.triu(m, 1).T


def test_structure_matches_pinocchio(case, pin):
    r, model = case.robot, case.model
    assert r.dof == model.nv
    assert r.joint_names == [model.names[j] for j in range(1, model.njoints)]
    np.testing.assert_array_equal(r.lower, model.lowerPositionLimit)
    np.testing.assert_array_equal(r.upper, model.upperPositionLimit)
    np.testing.assert_array_equal(r.velocity_limit, model.velocityLimit)
    np.testing.assert_array_equal(r.effort_limit, model.effortLimit)
    body_frames = {f.name for f in model.frames if f.type == pin.FrameType.BODY}
    assert set(r.frames) == body_frames
    assert r.tcp == case.tcp
    for a in (r.lower, r.upper, r.velocity_limit, r.effort_limit):
        assert a.dtype == np.float64 and a.flags.c_contiguous and a.shape == (r.dof,)


def test_fk_and_jacobian_every_frame(case, pin):
    r, model = case.robot, case.model
    data = model.createData()
    frames = [(f, model.getFrameId(f, pin.FrameType.BODY)) for f in r.frames]
    for q, _, _ in random_states(model, N_STATES, 11):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        for name, fid in frames:
            t = r.fk(q, frame=name)
            assert t.shape == (4, 4) and t.dtype == np.float64 and t.flags.c_contiguous
            assert_close(t, data.oMf[fid].homogeneous, f"{case.name} fk {name}")
            j = r.jacobian(q, frame=name)
            assert j.shape == (6, r.dof) and j.flags.c_contiguous
            want = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            assert_close(j, want, f"{case.name} jacobian {name}")
        # default frame is the TCP
        tcp = model.getFrameId(case.tcp, pin.FrameType.BODY)
        assert_close(r.fk(q), data.oMf[tcp].homogeneous, "fk default frame")
        assert_close(r.jacobian(q), pin.getFrameJacobian(model, data, tcp, pin.LOCAL_WORLD_ALIGNED), "jacobian default")


def test_dynamics_without_payload(case, pin):
    r, model = case.robot, case.model
    data = model.createData()
    for q, qd, qdd in random_states(model, N_STATES, 12):
        tau = r.rnea(q, qd, qdd)
        assert tau.shape == (r.dof,) and tau.dtype == np.float64
        assert_close(tau, pin.rnea(model, data, q, qd, qdd), f"{case.name} rnea")
        assert_close(r.gravity(q), pin.computeGeneralizedGravity(model, data, q), f"{case.name} gravity")
        m = r.mass_matrix(q)
        assert m.shape == (r.dof, r.dof) and m.flags.c_contiguous
        assert_close(m, full_symmetric(pin.crba(model, data, q)), f"{case.name} mass matrix")


def test_dynamics_with_payload(case, pin):
    r, model = case.robot, case.model
    mass, inertia, pose = random_payload(5)
    payload = pgsel.Payload(mass, inertia, pose_in_tcp=pose)
    mp = pin_payload_model(pin, model, case.tcp, mass, inertia, pose)
    dp = mp.createData()
    for q, qd, qdd in random_states(model, N_STATES, 13):
        assert_close(r.rnea(q, qd, qdd, payload=payload), pin.rnea(mp, dp, q, qd, qdd), f"{case.name} rnea+payload")
        assert_close(r.gravity(q, payload), pin.computeGeneralizedGravity(mp, dp, q), f"{case.name} gravity+payload")
        assert_close(r.mass_matrix(q, payload), full_symmetric(pin.crba(mp, dp, q)), f"{case.name} M+payload")


def test_effective_mass(case, pin):
    r, model = case.robot, case.model
    mass, inertia, pose = random_payload(6)
    payload = pgsel.Payload(mass, inertia, pose_in_tcp=pose)
    mp = pin_payload_model(pin, model, case.tcp, mass, inertia, pose)
    dp = mp.createData()
    fid = mp.getFrameId(case.tcp, pin.FrameType.BODY)
    rng = np.random.default_rng(7)
    for q, _, _ in random_states(model, N_STATES, 14):
        point = rng.uniform(-0.1, 0.1, 3)
        u = rng.normal(size=3)
        pin.computeJointJacobians(mp, dp, q)
        pin.updateFramePlacements(mp, dp)
        jf = pin.getFrameJacobian(mp, dp, fid, pin.LOCAL_WORLD_ALIGNED)
        rp = dp.oMf[fid].rotation @ point
        jv = jf[:3] - np.cross(rp, jf[3:].T).T  # v_p = v_o + w x r = v_o - r x w
        a = jv.T @ (u / np.linalg.norm(u))
        mm = full_symmetric(pin.crba(mp, dp, q))
        want = 1.0 / float(a @ np.linalg.solve(mm, a))
        got = r.effective_mass(q, u, point_in_tcp=point, payload=payload)
        assert isinstance(got, float)
        assert_close(got, want, f"{case.name} effective mass")


def test_base_placement(pin, bundled_panda):
    """A robot with ``base=T_WB``: FK is ``T_WB @ fk_B``, the Jacobian rotates with R_WB,
    and gravity stays along world -z (so the torques change)."""
    rng = np.random.default_rng(3)
    t_wb = np.eye(4)
    t_wb[:3, :3] = random_rotation(rng)
    t_wb[:3, 3] = [0.3, -0.2, 0.5]
    r = pgsel.Robot.from_urdf(
        BUNDLED_PANDA,
        tcp="panda_hand_tcp",
        locked={"panda_finger_joint1": 0.02},
        base=t_wb,
    )
    model = bundled_panda.model
    data = model.createData()
    rot = np.zeros((6, 6))
    rot[:3, :3] = rot[3:, 3:] = t_wb[:3, :3]
    # Pinocchio with gravity expressed in B (= R_WBᵀ g_W) gives the same torques.
    mg = model.copy()
    mg.gravity = pin.Motion(np.r_[t_wb[:3, :3].T @ np.array([0, 0, -9.81]), np.zeros(3)])
    dg = mg.createData()
    fid = model.getFrameId("panda_link5", pin.FrameType.BODY)
    for q, qd, qdd in random_states(model, 10, 15):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        assert_close(r.fk(q, "panda_link5"), t_wb @ data.oMf[fid].homogeneous, "fk with base")
        want_j = rot @ pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        assert_close(r.jacobian(q, "panda_link5"), want_j, "jacobian with base")
        assert_close(r.rnea(q, qd, qdd), pin.rnea(mg, dg, q, qd, qdd), "rnea with base")
    np.testing.assert_array_equal(r.base, t_wb)


def test_panda_builtin_equals_bundled_file(bundled_panda):
    """``Robot.panda()`` is the bundled URDF (fingers at 0 instead of 0.02 here)."""
    p = pgsel.Robot.panda(locked={"panda_finger_joint1": 0.02})
    r = bundled_panda.robot
    assert p.joint_names == r.joint_names and p.frames == r.frames and p.tcp == "panda_hand_tcp"
    q = np.array([0.1, -0.7, 0.2, -2.0, 0.3, 1.5, 0.6])
    np.testing.assert_array_equal(p.rnea(q, q, q), r.rnea(q, q, q))
    np.testing.assert_array_equal(p.fk(q), r.fk(q))
    assert pgsel.Robot.panda().locked == {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}


def test_inputs_lists_ints_and_views(bundled_panda):
    r = bundled_panda.robot
    q = np.array([0.1, -0.7, 0.2, -2.0, 0.3, 1.5, 0.6])
    ref = r.rnea(q, q, q)
    np.testing.assert_array_equal(r.rnea(list(q), tuple(q), q.tolist()), ref)
    wide = np.zeros((7, 2))
    wide[:, 0] = q
    assert not wide[:, 0].flags.c_contiguous
    np.testing.assert_array_equal(r.rnea(wide[:, 0], q, q), ref)
    np.testing.assert_array_equal(r.fk(np.zeros(7, dtype=np.int64)), r.fk(np.zeros(7)))
    np.testing.assert_array_equal(r.fk(np.zeros(7, dtype=np.float32)), r.fk(np.zeros(7)))
    # outputs are fresh arrays, never views of each other
    a, b = r.fk(q), r.fk(q)
    a[0, 0] = 42.0
    assert b[0, 0] != 42.0


def test_reprs(bundled_panda):
    r = bundled_panda.robot
    s = repr(r)
    assert s.startswith("Robot(") and "dof=7" in s and "panda_hand_tcp" in s and "panda.urdf" in s
    assert "builtin:panda" in repr(pgsel.Robot.panda())
    p = pgsel.Payload(0.5, np.eye(3) * 1e-3, pose_in_tcp=np.eye(4))
    assert repr(p).startswith("Payload(mass=0.5")
    assert pgsel.__version__


def test_payload_accessors():
    pose = np.eye(4)
    pose[:3, 3] = [0.0, 0.0, 0.05]
    p = pgsel.Payload(0.4, [[1e-3, 0, 0], [0, 1e-3, 0], [0, 0, 5e-4]], pose_in_tcp=pose)
    assert p.mass == 0.4
    np.testing.assert_array_equal(p.inertia, np.diag([1e-3, 1e-3, 5e-4]))
    np.testing.assert_array_equal(p.pose_in_tcp, pose)
    np.testing.assert_array_equal(pgsel.Payload(1.0, np.zeros((3, 3))).pose_in_tcp, np.eye(4))


def test_concurrent_threads_agree(bundled_panda):
    """Many threads on one Robot (pooled scratch): every result equals the serial one."""
    from concurrent.futures import ThreadPoolExecutor

    r = bundled_panda.robot
    rng = np.random.default_rng(1)
    qs = [rng.uniform(r.lower, r.upper) for _ in range(200)]
    serial = [(r.rnea(q, q, q), r.mass_matrix(q), r.jacobian(q)) for q in qs]
    with ThreadPoolExecutor(8) as ex:
        par = list(ex.map(lambda q: (r.rnea(q, q, q), r.mass_matrix(q), r.jacobian(q)), qs))
    for s, p in zip(serial, par):
        for a, b in zip(s, p):
            np.testing.assert_array_equal(a, b)


def test_batched_calls(case, pin):
    """``(N, dof)`` inputs: one call for a whole trajectory, each row equal to Pinocchio's."""
    r, model = case.robot, case.model
    data = model.createData()
    states = list(random_states(model, 25, 16))
    q = np.array([s[0] for s in states])
    qd = np.array([s[1] for s in states])
    qdd = np.array([s[2] for s in states])
    tau, m, g = r.rnea(q, qd, qdd), r.mass_matrix(q), r.gravity(q)
    t, j = r.fk(q), r.jacobian(q)
    n = r.dof
    assert tau.shape == (25, n) and m.shape == (25, n, n) and g.shape == (25, n)
    assert t.shape == (25, 4, 4) and j.shape == (25, 6, n)
    for a in (tau, m, g, t, j):
        assert a.dtype == np.float64 and a.flags.c_contiguous
    fid = model.getFrameId(case.tcp, pin.FrameType.BODY)
    for k in range(25):
        assert_close(tau[k], pin.rnea(model, data, q[k], qd[k], qdd[k]), f"batched rnea {k}")
        assert_close(m[k], full_symmetric(pin.crba(model, data, q[k])), f"batched M {k}")
        assert_close(g[k], pin.computeGeneralizedGravity(model, data, q[k]), f"batched gravity {k}")
        pin.computeJointJacobians(model, data, q[k])
        pin.updateFramePlacements(model, data)
        assert_close(t[k], data.oMf[fid].homogeneous, f"batched fk {k}")
        assert_close(j[k], pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED), f"batched J {k}")
        np.testing.assert_array_equal(tau[k], r.rnea(q[k], qd[k], qdd[k]))
    assert r.rnea(q[:0], qd[:0], qdd[:0]).shape == (0, n)


def test_batch_shape_errors(bundled_panda):
    r = bundled_panda.robot
    q = np.zeros((5, 7))
    with pytest.raises(pgsel.ArgumentError, match=r"qd: expected shape \(5, 7\) like q, got \(7,\)"):
        r.rnea(q, np.zeros(7), q)
    with pytest.raises(pgsel.ArgumentError, match=r"qdd: expected shape \(5, 7\) like q, got \(4, 7\)"):
        r.rnea(q, q, np.zeros((4, 7)))
    with pytest.raises(pgsel.ArgumentError, match=r"q: expected shape \(7,\) or \(N, 7\), got \(5, 6\)"):
        r.fk(np.zeros((5, 6)))
    with pytest.raises(pgsel.ArgumentError, match=r"got \(2, 3, 7\)"):
        r.mass_matrix(np.zeros((2, 3, 7)))


def test_fortran_order_inputs_are_read_in_logical_order(bundled_panda):
    """A transposed (Fortran-ordered) matrix is the same matrix: regression test for
    reading the raw buffer, which would transpose it."""
    r = bundled_panda.robot
    rng = np.random.default_rng(4)
    qs = np.array([rng.uniform(r.lower, r.upper) for _ in range(3)])
    qf = np.asfortranarray(qs)
    assert qf.flags.f_contiguous and not qf.flags.c_contiguous
    np.testing.assert_array_equal(r.fk(qf), r.fk(qs))
    np.testing.assert_array_equal(r.rnea(qf, qf, qf), r.rnea(qs, qs, qs))
    t = r.fk(qs[0])
    t[:3, 3] += [0.01, 0.02, 0.03]
    robot_c = pgsel.Robot.panda(base=t)
    robot_f = pgsel.Robot.panda(base=np.asfortranarray(t))
    np.testing.assert_array_equal(robot_c.base, t)
    np.testing.assert_array_equal(robot_f.base, t)
    inertia = np.array([[2e-3, 1e-4, 0.0], [1e-4, 1e-3, 2e-4], [0.0, 2e-4, 5e-4]])
    pose = np.eye(4)
    pose[:3, 3] = [0.0, 0.05, 0.1]
    p = pgsel.Payload(1.0, np.asfortranarray(inertia), pose_in_tcp=np.asfortranarray(pose))
    np.testing.assert_array_equal(p.inertia, inertia)
    np.testing.assert_array_equal(p.pose_in_tcp, pose)


def _offset(rng) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = random_rotation(rng)
    t[:3, 3] = rng.uniform(-0.15, 0.15, 3)
    return t


def test_tcp_offset_is_the_tcp_everywhere(case, pin):
    """Issue 12: ``tcp_offset`` (``T_LG``) is the TCP of ``fk``, ``jacobian``,
    ``effective_mass``, ``Payload.pose_in_tcp`` and ``ik``. Reference: Pinocchio with a
    frame added at ``T_LG`` on the TCP link, and the payload placed at ``T_LG T_GC``."""
    rng = np.random.default_rng(21)
    t_lg = _offset(rng)
    r = pgsel.Robot.from_urdf(
        case.urdf, tcp=case.tcp, locked=case.locked, package_dirs=case.package_dirs, tcp_offset=t_lg
    )
    assert_close(r.tcp_offset, t_lg, "tcp_offset property")
    model = case.model.copy()
    link = model.frames[model.getFrameId(case.tcp, pin.FrameType.BODY)]
    g_id = model.addFrame(
        pin.Frame("G", link.parentJoint, model.getFrameId(case.tcp, pin.FrameType.BODY),
                  link.placement * pin.SE3(t_lg), pin.FrameType.OP_FRAME)
    )
    data = model.createData()
    mass, inertia, t_gc = random_payload(8)
    payload = pgsel.Payload(mass, inertia, pose_in_tcp=t_gc)
    mp = pin_payload_model(pin, case.model, case.tcp, mass, inertia, t_lg @ t_gc)
    dp = mp.createData()
    for q, qd, qdd in random_states(model, N_STATES // 2, 22):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        assert_close(r.fk(q), data.oMf[g_id].homogeneous, f"{case.name} fk at G")
        assert_close(r.jacobian(q), pin.getFrameJacobian(model, data, g_id, pin.LOCAL_WORLD_ALIGNED),
                     f"{case.name} jacobian at G")
        # A named frame is that link's origin, whatever the offset.
        assert_close(r.fk(q, frame=case.tcp), case.robot.fk(q), f"{case.name} fk of the TCP link")
        assert_close(r.rnea(q, qd, qdd, payload=payload), pin.rnea(mp, dp, q, qd, qdd),
                     f"{case.name} rnea, payload at T_LG T_GC")
        # Effective mass at G's origin along u (no payload): 1 / (u^T J_v M^-1 J_v^T u).
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        jv = pin.getFrameJacobian(model, data, g_id, pin.LOCAL_WORLD_ALIGNED)[:3]
        a = jv.T @ u
        want = 1.0 / float(a @ np.linalg.solve(full_symmetric(pin.crba(model, data, q)), a))
        assert_close(r.effective_mass(q, u), want, f"{case.name} effective mass at G")
    # IK drives G, not the link origin.
    q0 = next(random_states(model, 1, 23))[0]
    target = r.fk(q0)
    res = r.ik(target, seed=np.clip(q0 + 0.05, r.lower, r.upper))
    assert res.success
    np.testing.assert_allclose(r.fk(res.q)[:3, 3], target[:3, 3], rtol=0, atol=1e-5)


def test_default_seed_is_the_scenes():
    """One default seed: the bundled Panda's ready pose, as a scene without robot.seed."""
    import pgsel as pg

    scene = pg.Scene.from_dict(
        {
            "robot": {"urdf": "builtin:panda"},
            "object": {"mass": 0.1, "inertia": {"ixx": 1e-4, "iyy": 1e-4, "izz": 1e-4}},
            "trajectory": {"dt": 0.1, "keyframes": [{"t": 0, "position": [0.4, 0, 0.3]},
                                                    {"t": 1, "position": [0.4, 0.1, 0.3]}]},
            "grasps": [{"id": "top", "quaternion": [1, 0, 0, 0]}],
        }
    )
    res = pg.rank(scene)
    assert res.feasible[0]
    np.testing.assert_allclose(pg.Robot.panda().default_seed, [0, -0.785, 0, -2.356, 0, 1.571, 0.785])
    # The same URDF loaded from a file is not the bundled robot: the middle of its ranges.
    r = pg.Robot.from_urdf(BUNDLED_PANDA, tcp="panda_hand_tcp")
    np.testing.assert_allclose(r.default_seed, 0.5 * (r.lower + r.upper))


def test_from_urdf_loads_without_its_meshes(tmp_path):
    """Issue 12: the kinematic model does not read mesh files."""
    (tmp_path / "m.urdf").write_text(
        """<robot name="m"><link name="base"/>
  <link name="l1"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><mesh filename="meshes/gone.stl"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="100" velocity="10"/></joint></robot>"""
    )
    r = pgsel.Robot.from_urdf(tmp_path / "m.urdf", tcp="l1")
    assert r.dof == 1 and r.fk([0.3]).shape == (4, 4)
