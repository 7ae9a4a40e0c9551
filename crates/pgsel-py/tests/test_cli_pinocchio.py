"""End-to-end check of `pgsel rank` against Pinocchio (issue 5).

The CLI ranks a pick-and-place scene with `--trajectories`; from the joint trajectories
and the resampled `object_trajectory` of its JSON output, Pinocchio recomputes the
torque, safety and manipulability costs (docs/method.md#finite-differences and #objectives: finite differences on the
uniform grid, RNEA of the robot plus the object as a payload at T_LC = T_CG^-1, the
effective mass at the object's CoM along its velocity, the mean singular value of the
TCP's linear Jacobian). They must agree to 1e-8 relative.

The binary is `target/release/pgsel` (or `target/debug/pgsel`), or `PGSEL_BIN`;
without one it is built with `cargo build --release -p pgsel-cli`.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")

REPO = Path(__file__).resolve().parents[3]
URDF = REPO / "assets/robots/panda/panda.urdf"
TCP = "panda_hand_tcp"
MASS = 0.4
INERTIA = np.diag([5.3e-4, 5.3e-4, 2.45e-4])


def pgsel_bin() -> Path:
    env = os.environ.get("PGSEL_BIN")
    if env:
        return Path(env)
    for p in (REPO / "target/release/pgsel", REPO / "target/debug/pgsel"):
        if p.is_file():
            return p
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "pgsel-cli"], cwd=REPO, check=True)
    return REPO / "target/release/pgsel"


def quat_matrix(q):
    """[x, y, z, w] -> rotation matrix."""
    return pin.Quaternion(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix()


def side_grasp(phi: float, h: float, r: float = 0.035):
    c, s = np.cos(phi), np.sin(phi)
    z = np.array([-c, -s, 0.0])
    y = np.array([s, -c, 0.0])
    x = np.cross(y, z)
    R = np.column_stack([x, y, z])
    q = pin.Quaternion(R)
    return [r * c, r * s, h], [q.x, q.y, q.z, q.w]


def scene(tmp_path: Path):
    grasps = []
    for i, (deg, h) in enumerate([(150, 0.0), (210, 0.015), (120, -0.015), (240, 0.03)]):
        p, q = side_grasp(np.radians(deg), h)
        grasps.append({"id": f"g{i}", "position": p, "quaternion": q})
    doc = {
        "robot": {"urdf": "builtin:panda", "tcp": TCP},
        "object": {
            "mass": MASS,
            "inertia": {"ixx": INERTIA[0, 0], "iyy": INERTIA[1, 1], "izz": INERTIA[2, 2]},
        },
        "trajectory": {
            "dt": 0.03,
            "profile": "min_jerk",
            "keyframes": [
                {"t": 0.0, "position": [0.5, -0.2, 0.1]},
                {"t": 1.5, "position": [0.5, 0.0, 0.3], "quaternion": [0, 0, 0.0998334, 0.9950042]},
                {"t": 3.0, "position": [0.5, 0.2, 0.1]},
            ],
        },
        "grasps": grasps,
        "params": {"checks": {"self_collision": False}},
    }
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(doc))
    return path, doc


def reduced_panda():
    full = pin.buildModelFromUrdf(str(URDF))
    lock = [full.getJointId(n) for n in ("panda_finger_joint1", "panda_finger_joint2")]
    return pin.buildReducedModel(full, lock, pin.neutral(full))


def differences(x: np.ndarray, dt: float):
    """docs/method.md#finite-differences: central first/second differences, one-sided / copied ends."""
    v = np.empty_like(x)
    v[1:-1] = (x[2:] - x[:-2]) / (2 * dt)
    v[0] = (x[1] - x[0]) / dt
    v[-1] = (x[-1] - x[-2]) / dt
    a = np.empty_like(x)
    a[1:-1] = (x[2:] - 2 * x[1:-1] + x[:-2]) / dt**2
    a[0] = a[1]
    a[-1] = a[-2]
    return v, a


def test_costs_match_pinocchio(tmp_path):
    path, doc = scene(tmp_path)
    out = subprocess.run(
        [str(pgsel_bin()), "rank", str(path), "--format", "json", "--trajectories"],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    res = json.loads(out.stdout)
    dt = res["dt"]
    model = reduced_panda()
    assert list(model.names)[1:] == res["joint_names"]
    tcp_id = model.getFrameId(TCP)
    fr = model.frames[tcp_id]
    pos = np.array(res["object_trajectory"]["position"])
    pd, _ = differences(pos, dt)
    checked = 0
    for g, spec in zip(res["grasps"], doc["grasps"]):
        if not g["feasible"]:
            continue
        checked += 1
        T_cg = pin.SE3(quat_matrix(spec["quaternion"]), np.array(spec["position"], dtype=float))
        T_lc = T_cg.inverse()  # tcp_offset = identity
        aug = model.copy()
        aug.inertias[fr.parentJoint] = aug.inertias[fr.parentJoint] + (fr.placement * T_lc).act(
            pin.Inertia(MASS, np.zeros(3), INERTIA)
        )
        data = aug.createData()
        q = np.array(g["trajectory"]["q"])
        n = len(q)
        assert n == len(res["object_trajectory"]["t"])
        qd, qdd = differences(q, dt)
        tau = np.array([pin.rnea(aug, data, q[k], qd[k], qdd[k]) for k in range(n)])
        j_t = np.mean([np.sum((0.5 * (tau[k] + tau[k + 1]) * dt) ** 2) for k in range(n - 1)])
        masses, a = [], []
        for k in range(n):
            pin.computeJointJacobians(aug, data, q[k])
            pin.updateFramePlacements(aug, data)
            J = pin.getFrameJacobian(aug, data, tcp_id, pin.LOCAL_WORLD_ALIGNED)
            a.append(np.mean(np.linalg.svd(J[:3], compute_uv=False)))
            if np.linalg.norm(pd[k]) <= 1e-6:
                continue
            o = data.oMf[tcp_id]
            r = o.rotation @ T_lc.translation  # p_C - o_L in W
            Jv = J[:3] - pin.skew(r) @ J[3:]
            M = pin.crba(aug, data, q[k])
            M = np.triu(M) + np.triu(M, 1).T
            u = pd[k] / np.linalg.norm(pd[k])
            w = Jv.T @ u
            masses.append(1.0 / (w @ np.linalg.solve(M, w)))
        a = np.array(a)
        j_s = np.mean(masses) if masses else 0.0
        j_m = np.sum(0.5 * (1 / a[:-1] ** 2 + 1 / a[1:] ** 2) * dt)
        c = g["costs"]
        for name, ref in (("torque", j_t), ("safety", j_s), ("manipulability", j_m)):
            assert abs(c[name] - ref) <= 1e-8 * abs(ref), (g["id"], name, c[name], ref)
    assert checked >= 2, [g["reason"] for g in res["grasps"]]
