"""The approach and retreat around the transport (docs/method.md#approach-and-retreat),
checked against independent references: Pinocchio for the kinematics, coal for the
geometry.

Scene (a)'s cylinder and table, held by one side grasp tilted 20 degrees upward: its
approach axis (the grasp frame's z) rises toward the object, so the hand comes in from
below and behind. At the grasp the arm clears the table; 0.1 m back along the approach
axis it is 3.4 cm lower and the wrist (panda_link7's spheres) sinks into the table. The
place pose is at the same height, so the retreat is blocked the same way.

`pgsel rank --trajectories` must call the grasp `approach_blocked` (with the retreat
off as well: `retreat_blocked`) and feasible with both off. From its output, Pinocchio
(forward kinematics of the same URDF) checks that the approach rows' TCP poses lie on the
approach line at the stated distances with the grasp's orientation, ending at the
grasp, and coal (the URDF's collision primitives placed by Pinocchio) that the row named
by the reason really overlaps the table, with the named link, while the grasp's own
configuration does not. The approach's last row is the transport's first, bit for bit.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")
coal = pytest.importorskip("coal")

REPO = Path(__file__).resolve().parents[3]
URDF = REPO / "assets/robots/panda/panda.urdf"
TCP = "panda_hand_tcp"
WIDTH = 0.07  # the fingers at 0.035 each (gripper.finger_joints of builtin:panda)
TILT = np.radians(20.0)
TABLE = {"size": [0.6, 1.2, 0.04], "position": [0.55, 0.0, -0.02]}


def pgsel_bin() -> Path:
    for var in ("PGSEL_CLI", "PGSEL_BIN"):
        env = os.environ.get(var)
        if env:
            return Path(env)
    for p in (REPO / "target/release/pgsel", REPO / "target/debug/pgsel"):
        if p.is_file():
            return p
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "pgsel-cli"], cwd=REPO, check=True)
    return REPO / "target/release/pgsel"


def tilted_grasp():
    """A side grasp from -x (approach along +x), its approach axis turned up by TILT."""
    c, s = np.cos(TILT), np.sin(TILT)
    z = np.array([c, 0.0, s])
    y = np.array([0.0, 1.0, 0.0])
    x = np.cross(y, z)
    R = np.column_stack([x, y, z])
    q = pin.Quaternion(R)
    return np.array([-0.035, 0.0, 0.03]), R, [q.x, q.y, q.z, q.w]


def scene(tmp_path: Path, params: dict) -> Path:
    p, _, quat = tilted_grasp()
    doc = {
        "robot": {"urdf": "builtin:panda", "tcp": TCP, "seed": [0, -0.785, 0, -2.356, 0, 1.571, 0.785]},
        "object": {
            "mass": 0.4,
            "inertia": {"ixx": 5.3e-4, "iyy": 5.3e-4, "izz": 2.45e-4},
            "shape": {"cylinder": {"radius": 0.035, "height": 0.12}},
        },
        "trajectory": {
            "dt": 0.03,
            "profile": "min_jerk",
            "keyframes": [
                {"t": 0.0, "position": [0.5, -0.2, 0.1]},
                {"t": 1.5, "position": [0.5, 0.0, 0.3]},
                {"t": 3.0, "position": [0.5, 0.2, 0.1]},
            ],
        },
        "grasps": [{"id": "tilted", "position": p.tolist(), "quaternion": quat, "width": WIDTH}],
        "obstacles": [{"id": "table", "box": {"size": TABLE["size"]}, "pose": {"position": TABLE["position"]}}],
        "params": params,
    }
    path = tmp_path / f"scene{len(list(tmp_path.iterdir()))}.json"
    path.write_text(json.dumps(doc))
    return path


def rank(path: Path) -> dict:
    out = subprocess.run(
        [str(pgsel_bin()), "rank", str(path), "--format", "json", "--trajectories"],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


class Panda:
    """Pinocchio's Panda with the fingers locked at the grasp's width, and coal's table."""

    def __init__(self):
        full = pin.buildModelFromUrdf(str(URDF))
        geom = pin.buildGeomFromUrdf(full, str(URDF), pin.GeometryType.COLLISION)
        q_full = pin.neutral(full)
        lock = []
        for name in ("panda_finger_joint1", "panda_finger_joint2"):
            j = full.getJointId(name)
            lock.append(j)
            q_full[full.joints[j].idx_q] = WIDTH / 2
        self.model, self.geom = pin.buildReducedModel(full, geom, lock, q_full)
        self.data = self.model.createData()
        self.gdata = pin.GeometryData(self.geom)
        self.tcp = self.model.getFrameId(TCP)
        self.table = coal.Box(*TABLE["size"])
        self.table_tf = coal.Transform3s(np.eye(3), np.array(TABLE["position"]))

    def tcp_pose(self, q) -> pin.SE3:
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q))
        return self.data.oMf[self.tcp]

    def overlapping_links(self, q) -> set[str]:
        """The links any of whose collision primitives overlaps the table (coal)."""
        pin.updateGeometryPlacements(self.model, self.data, self.geom, self.gdata, np.asarray(q))
        hit = set()
        for k, go in enumerate(self.geom.geometryObjects):
            m = self.gdata.oMg[k]
            req, res = coal.CollisionRequest(), coal.CollisionResult()
            if coal.collide(go.geometry, coal.Transform3s(m.rotation, m.translation), self.table, self.table_tf, req, res):
                hit.add(self.model.frames[go.parentFrame].name)
        return hit


@pytest.fixture(scope="module")
def panda():
    return Panda()


def grasp_pose(res, k: int) -> pin.SE3:
    """T_WG at sample k: T_WC(t_k) . T_CG, from the output's object trajectory."""
    p, R, _ = tilted_grasp()
    pos = np.array(res["object_trajectory"]["position"][k])
    x, y, z, w = res["object_trajectory"]["quaternion"][k]
    t_wc = pin.SE3(pin.Quaternion(w, x, y, z).toRotationMatrix(), pos)
    return t_wc * pin.SE3(R, p)


def check_line(panda: Panda, path: dict, end: pin.SE3, distance: float, steps: int) -> None:
    """Every row's TCP on the approach line of `end`, at its stated distance back."""
    d = np.array(path["distance"])
    assert len(path["q"]) == steps + 1
    assert np.allclose(np.abs(np.diff(d)), distance / steps, atol=1e-15)
    axis = end.rotation[:, 2]
    for s, q in zip(d, path["q"]):
        tcp = panda.tcp_pose(q)
        want = end.translation - s * axis
        assert np.linalg.norm(tcp.translation - want) < 1e-6, (s, tcp.translation, want)
        # Same orientation as the grasp (IK's orientation tolerance, 1e-4 rad).
        assert np.linalg.norm(pin.log3(end.rotation.T @ tcp.rotation)) < 1e-4


def test_an_approach_through_the_table_is_blocked(tmp_path, panda):
    res = rank(scene(tmp_path, {"retreat": {"distance": 0}}))
    g = res["grasps"][0]
    reason = g["reason"]
    assert reason is not None and reason["code"] == "approach_blocked", reason
    assert reason["obstacle"] == "table", reason
    path = g["approach"]
    assert path["distance"][0] == pytest.approx(0.1) and path["distance"][-1] == 0.0
    # The approach ends at the transport's first configuration, bit for bit.
    q0 = g["trajectory"]["q"][0]
    assert path["q"][-1] == q0
    end = grasp_pose(res, 0)
    check_line(panda, path, end, 0.1, 10)
    # Coal: the row at fault overlaps the table with the named link; the grasp does not.
    row = reason["sample"]
    assert 0 <= row < 10
    hit = panda.overlapping_links(path["q"][row])
    assert reason["link"] in hit, (reason, hit)
    assert panda.overlapping_links(q0) == set()
    # It is the nearest blocked row to the grasp: every row after it is clear.
    for q in path["q"][row + 1 :]:
        assert panda.overlapping_links(q) == set()
    # The same grasp without the approach is feasible.
    off = rank(scene(tmp_path, {"approach": {"distance": 0}, "retreat": {"distance": 0}}))
    assert off["grasps"][0]["feasible"], off["grasps"][0]["reason"]
    assert "approach" not in off["grasps"][0]
    # ... and its transport starts at the same configuration (the approach is solved from
    # it, not the other way round).
    assert off["grasps"][0]["trajectory"]["q"][0] == q0


def test_a_retreat_into_the_table_is_blocked(tmp_path, panda):
    res = rank(scene(tmp_path, {"approach": {"distance": 0}}))
    g = res["grasps"][0]
    reason = g["reason"]
    assert reason is not None and reason["code"] == "retreat_blocked", reason
    assert reason["obstacle"] == "table", reason
    q = g["trajectory"]["q"]
    assert len(q) == len(res["object_trajectory"]["t"])
    path = g["retreat"]
    assert path["q"][0] == q[-1]
    assert path["distance"][0] == 0.0 and path["distance"][-1] == pytest.approx(0.1)
    check_line(panda, path, grasp_pose(res, len(q) - 1), 0.1, 10)
    row = reason["sample"]
    assert 0 < row <= 10
    hit = panda.overlapping_links(path["q"][row])
    assert reason["link"] in hit, (reason, hit)
    for qr in path["q"][:row]:
        assert panda.overlapping_links(qr) == set()


def test_scene_a_changes_only_where_coal_sees_the_overlap(panda_a):
    """Scene (a) with the default paths: each grasp a path blocks names a pair that
    really overlaps (coal) at the row named: two links, or a link and the table.
    (tests/approach_retreat.rs checks that these grasps are feasible without the paths
    and that nothing else changes.)"""
    res = rank(REPO / "assets/scenes/cylinder_pick_place.yaml")
    codes = ("approach_blocked", "retreat_blocked")
    blocked = [g for g in res["grasps"] if g["reason"] and g["reason"]["code"] in codes]
    assert blocked, "scene (a) has grasps whose approach or retreat is blocked"
    for g in blocked:
        r = g["reason"]
        path = g["approach"] if r["code"] == "approach_blocked" else g["retreat"]
        q = path["q"][r["sample"]]
        if r["obstacle"] == "table":
            assert r["link"] in panda_a.overlapping_links(q), (g["id"], r)
            continue
        pair = frozenset((r["link"], r["obstacle"]))
        seen = panda_a.self_overlaps(q)
        assert pair in seen, (g["id"], r, seen)


class PandaA(Panda):
    """Scene (a)'s Panda (the fingers are not among the links checked here)."""

    def self_overlaps(self, q) -> set[frozenset]:
        """The pairs of links with collision primitives that overlap (coal)."""
        pin.updateGeometryPlacements(self.model, self.data, self.geom, self.gdata, np.asarray(q))
        gos = self.geom.geometryObjects
        links = [self.model.frames[go.parentFrame].name for go in gos]
        out = set()
        for a in range(len(gos)):
            for b in range(a + 1, len(gos)):
                if links[a] == links[b]:
                    continue
                ma, mb = self.gdata.oMg[a], self.gdata.oMg[b]
                req, res = coal.CollisionRequest(), coal.CollisionResult()
                if coal.collide(
                    gos[a].geometry,
                    coal.Transform3s(ma.rotation, ma.translation),
                    gos[b].geometry,
                    coal.Transform3s(mb.rotation, mb.translation),
                    req,
                    res,
                ):
                    out.add(frozenset((links[a], links[b])))
        return out


@pytest.fixture(scope="module")
def panda_a():
    return PandaA()
