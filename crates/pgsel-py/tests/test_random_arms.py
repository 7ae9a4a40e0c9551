"""pgsel.Robot against Pinocchio on arms other than the Panda: random 6- and 7-joint
arms (benches/random_arm.py: random placements, random and coordinate axes, some
prismatic joints, random inertias) and example-robot-data's arms whose placements are
not right angles (UR10's ``rpy="1.570796327 0 0"``, xArm7's ``-1.5708``) or whose
chains run through a tree (Baxter's left arm, Tiago's arm with its prismatic torso).
FK and the Jacobian of the TCP and every body frame, RNEA (with and without a
payload), gravity and the mass matrix, to the tolerance of the other Pinocchio tests
(``conftest.assert_close``: 1e-9 relative, 1e-12 absolute)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from conftest import Case, _case, assert_close, random_states
from test_robot import full_symmetric, pin_payload_model, random_payload

REPO = Path(__file__).resolve().parents[3]
N_STATES = 25


def _random_arm_module():
    spec = importlib.util.spec_from_file_location("random_arm", REPO / "benches" / "random_arm.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


RANDOM = [  # (joints, seed, prismatic, off-axis)
    (6, 6, False, False),
    (7, 7, False, False),
    (6, 16, True, True),
    (7, 17, True, True),
    (7, 27, True, False),
]
ERD = [  # (name, URDF under robots/, TCP)
    ("ur10", "ur_description/urdf/ur10_robot.urdf", "tool0"),
    ("xarm7", "xarm_description/urdf/xarm7.urdf", "link_eef"),
    ("kinova", "kinova_description/robots/kinova.urdf", "j2s6s200_end_effector"),
    ("z1", "z1_description/urdf/z1.urdf", "gripperMover"),
    ("so101", "so_arm_description/urdf/so101.urdf", "gripper_frame_link"),
    ("baxter_left", "baxter_description/urdf/baxter.urdf", "left_gripper"),
    ("tiago_arm", "tiago_description/robots/tiago.urdf", "arm_tool_link"),
]


@pytest.fixture(
    params=[f"random{n}_{s}" for n, s, _, _ in RANDOM] + [name for name, _, _ in ERD]
)
def arm(request, pin, tmp_path_factory):
    name = request.param
    if name.startswith("random"):
        n, s, prismatic, offaxis = next(r for r in RANDOM if name == f"random{r[0]}_{r[1]}")
        urdf = tmp_path_factory.mktemp(name) / f"{name}.urdf"
        urdf.write_text(_random_arm_module().random_arm(n, s, prismatic, offaxis))
        case = _case(pin, name, urdf, "tcp", {})
        assert case.model.nv == n
        return case
    erd = request.getfixturevalue("erd")
    _, rel, tcp = next(e for e in ERD if e[0] == name)
    urdf = erd / "robots" / rel
    if name == "tiago_arm":
        urdf = tiago_with_psd_antennas(urdf, tmp_path_factory.mktemp(name))
    full = pin.buildModelFromUrdf(str(urdf))
    chain, j = set(), full.frames[full.getFrameId(tcp)].parentJoint
    while j != 0:
        chain.add(j)
        j = full.parents[j]
    if len(chain) == full.njoints - 1:
        # Nothing to lock (and Pinocchio's reduction trips over Z1's duplicate frame
        # names): the full model.
        import pgsel

        robot = pgsel.Robot.from_urdf(urdf, tcp=tcp, package_dirs={"example-robot-data": erd})
        return Case(name, robot, full, tcp, urdf, {}, {"example-robot-data": erd})
    return _case(pin, name, urdf, tcp, {}, {"example-robot-data": erd})


def tiago_with_psd_antennas(urdf: Path, out_dir: Path) -> Path:
    """A copy of Tiago's URDF whose two 1 mg antenna links (fixed to the mobile base,
    off the arm's chain) get a tiny diagonal inertia: the one they have is not positive
    semi-definite, which pgsel refuses. The arm's kinematics and dynamics are those of
    the original file."""
    import xml.etree.ElementTree as ET

    tree = ET.parse(urdf)
    for link in tree.getroot().iter("link"):
        if link.get("name", "").startswith("base_antenna_"):
            i = link.find("inertial/inertia")
            i.attrib.update(ixx="1e-9", iyy="1e-9", izz="1e-9", ixy="0", ixz="0", iyz="0")
    out = out_dir / urdf.name
    tree.write(out)
    return out


def pin_q(model, q):
    """pgsel's q (one angle per joint) as Pinocchio's (cos, sin) for continuous joints."""
    out = []
    for j, x in zip(list(model.joints)[1:], q):
        out.extend([np.cos(x), np.sin(x)] if j.nq == 2 else [x])
    return np.array(out)


def states(model, n, seed):
    """Random (q, qd, qdd) in pgsel's coordinates (continuous joints within ±π)."""
    rng = np.random.default_rng(seed)
    lo, hi = [], []
    for j in list(model.joints)[1:]:
        if j.nq == 2:
            lo.append(-np.pi)
            hi.append(np.pi)
        else:
            lo.append(max(model.lowerPositionLimit[j.idx_q], -np.pi))
            hi.append(min(model.upperPositionLimit[j.idx_q], np.pi))
    for _ in range(n):
        yield rng.uniform(lo, hi), rng.uniform(-2, 2, model.nv), rng.uniform(-2, 2, model.nv)


def test_fk_and_jacobians(arm, pin):
    r, model = arm.robot, arm.model
    data = model.createData()
    # Frames on the moving bodies (those fixed to the base, such as a mobile base's
    # locked wheels, do not move; conftest locks continuous joints at cos = 0, so
    # Pinocchio's wheel frames are not rotations).
    frames = [
        (f, model.getFrameId(f, pin.FrameType.BODY))
        for f in r.frames
        if model.existFrame(f, pin.FrameType.BODY)
        and model.frames[model.getFrameId(f, pin.FrameType.BODY)].parentJoint > 0
    ]
    assert any(f == arm.tcp for f, _ in frames)
    for q, _, _ in states(model, N_STATES, 21):
        pin.computeJointJacobians(model, data, pin_q(model, q))
        pin.updateFramePlacements(model, data)
        for name, fid in frames:
            assert_close(r.fk(q, frame=name), data.oMf[fid].homogeneous, f"{arm.name} fk {name}")
            want = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            assert_close(r.jacobian(q, frame=name), want, f"{arm.name} jacobian {name}")


def test_dynamics(arm, pin):
    r, model = arm.robot, arm.model
    data = model.createData()
    for q, qd, qdd in states(model, N_STATES, 22):
        qp = pin_q(model, q)
        assert_close(r.rnea(q, qd, qdd), pin.rnea(model, data, qp, qd, qdd), f"{arm.name} rnea")
        assert_close(r.gravity(q), pin.computeGeneralizedGravity(model, data, qp), f"{arm.name} gravity")
        assert_close(r.mass_matrix(q), full_symmetric(pin.crba(model, data, qp)), f"{arm.name} M")


def test_dynamics_with_payload(arm, pin):
    import pgsel

    r, model = arm.robot, arm.model
    mass, inertia, pose = random_payload(23)
    payload = pgsel.Payload(mass, inertia, pose_in_tcp=pose)
    mp = pin_payload_model(pin, model, arm.tcp, mass, inertia, pose)
    dp = mp.createData()
    for q, qd, qdd in states(model, N_STATES, 24):
        qp = pin_q(model, q)
        assert_close(r.rnea(q, qd, qdd, payload=payload), pin.rnea(mp, dp, qp, qd, qdd), f"{arm.name} rnea+payload")
        assert_close(r.mass_matrix(q, payload), full_symmetric(pin.crba(mp, dp, qp)), f"{arm.name} M+payload")


def test_random_states_helper_matches_conftest_for_plain_chains(pin):
    """``states`` is ``conftest.random_states`` when no joint is continuous."""
    model = pin.buildModelFromXML(_random_arm_module().random_arm(6, 6))
    a = list(states(model, 3, 5))
    b = list(random_states(model, 3, 5))
    for x, y in zip(a, b):
        for u, v in zip(x, y):
            np.testing.assert_array_equal(u, v)
