"""Robot.suggested_seed (docs/method.md, "Default seed of a robot other than the bundled
Panda"): a configuration within the limits whose TCP points down in front of the robot,
every link origin above the base plane (checked with Pinocchio's forward kinematics on
example-robot-data's UR5, elbow up), the same on every call and after pickling; ``None``
or an error where there is none."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import pgsel
from conftest import ERD_UR5


def check_common(robot: pgsel.Robot) -> np.ndarray:
    q = robot.suggested_seed()
    assert isinstance(q, np.ndarray) and q.dtype == np.float64 and q.shape == (robot.dof,)
    assert np.all(q >= robot.lower) and np.all(q <= robot.upper)
    t = robot.fk(q)
    # The TCP points down (its z axis is -z of the base) and is above the base plane.
    assert t[:3, 2] @ robot.base[:3, 2] < -1 + 1e-8
    assert (np.linalg.inv(robot.base) @ t)[2, 3] > 0
    # Deterministic, and rebuilt the same from a pickle.
    np.testing.assert_array_equal(q, robot.suggested_seed())
    np.testing.assert_array_equal(q, pickle.loads(pickle.dumps(robot)).suggested_seed())
    return q


def test_bundled_panda():
    r = pgsel.Robot.panda()
    q = check_common(r)
    # A seed IK can start from: solving for the pose it reaches gives it back.
    res = r.ik(r.fk(q), seed=q)
    assert res.success and np.allclose(res.q, q, atol=1e-6)


def test_base_and_tcp_offset_are_honoured():
    base = np.eye(4)
    base[:3, 3] = [1.0, -2.0, 0.5]
    c, s = np.cos(0.7), np.sin(0.7)
    base[:2, :2] = [[c, -s], [s, c]]
    offset = np.eye(4)
    offset[2, 3] = 0.05
    plain = pgsel.Robot.panda().suggested_seed()
    moved = check_common(pgsel.Robot.panda(base=base))
    # The base is rigid motion of everything: the same seed.
    np.testing.assert_allclose(moved, plain, atol=1e-9)
    assert not np.allclose(check_common(pgsel.Robot.panda(tcp_offset=offset)), plain)


def test_erd_ur5_elbow_up(erd, pin):
    r = pgsel.Robot.from_urdf(erd / ERD_UR5, tcp="tool0", package_dirs={"example-robot-data": erd})
    np.testing.assert_array_equal(r.default_seed, np.zeros(6))
    q = check_common(r)
    model = pin.buildModelFromUrdf(str(erd / ERD_UR5))
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    p = {f.name: data.oMf[i].translation for i, f in enumerate(model.frames)}
    moving = ["upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link", "wrist_3_link", "tool0"]
    assert all(p[n][2] > 0 for n in moving), {n: p[n] for n in moving}
    s, e, w = p["upper_arm_link"], p["forearm_link"], p["wrist_1_link"]
    u = (w - s) / np.linalg.norm(w - s)
    off_line = (e - s) - u * ((e - s) @ u)
    assert off_line[2] > 0, "elbow down"
    np.testing.assert_allclose(p["tool0"], r.fk(q)[:3, 3], atol=1e-9)


def test_missing_mesh_raises():
    text = """<robot name="m">
  <link name="base"/>
  <link name="l1">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><mesh filename="package://nopkg/gone.stl"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="100" velocity="10"/></joint>
</robot>"""
    r = pgsel.Robot.from_urdf_string(text, tcp="l1")
    with pytest.raises(pgsel.ArgumentError, match="nopkg"):
        r.suggested_seed()


def test_none_when_nothing_is_acceptable():
    # A one-joint arm turning about z cannot point its TCP down in front of itself.
    text = """<robot name="m">
  <link name="base"/>
  <link name="l1">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.2 0 0.1"/><geometry><box size="0.4 0.05 0.05"/></geometry></collision>
  </link>
  <link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="100" velocity="10"/></joint>
  <joint name="f" type="fixed"><parent link="l1"/><child link="tip"/><origin xyz="0.4 0 0.1"/></joint>
</robot>"""
    r = pgsel.Robot.from_urdf_string(text, tcp="tip")
    assert r.suggested_seed() is None
