"""The approach and retreat around the transport (docs/method.md#approach-and-retreat),
checked against independent references: Pinocchio for the kinematics, coal for the
geometry.

The gantry of tests/data/gantry.urdf (three prismatic joints and a spherical wrist; the
tool is a sphere of radius 0.03 m) carries the object along x at height 0.5 above a table
whose top is at 0.445. With the identity grasp the approach axis (the grasp frame's z) is
the world's z: the hand comes in from below, through the table. At the grasp the tool
clears the table by 2.5 cm; 0.03 m back along the approach axis it is inside. The place
pose is over the same table, so the retreat is blocked the same way.

`pgsel rank --trajectories` must call the grasp `approach_blocked` (with the approach off:
`retreat_blocked`) and feasible with both off. From its output, Pinocchio (forward
kinematics of the same URDF) checks that every row's TCP pose lies on the approach line
at the stated distance with the grasp's orientation, ending at the grasp, and coal (the
URDF's collision primitives placed by Pinocchio) that the row named by the reason really
overlaps the table, with the named link, while the rows nearer the grasp do not. The
approach's last row is the transport's first, bit for bit; the retreat's first its last.

Scene (a) (the bundled Panda): every grasp the default paths block names two links that
coal sees overlapping at the row named.
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from test_rank import cli

pin = pytest.importorskip("pinocchio")
coal = pytest.importorskip("coal")

REPO = Path(__file__).resolve().parents[3]
GANTRY = REPO / "tests/data/gantry.urdf"
PANDA = REPO / "assets/robots/panda/panda.urdf"
TABLE = {"size": [1.2, 0.4, 0.04], "position": [0.5, 0.0, 0.425]}  # top at z = 0.445
TABLE_A = {"size": [0.6, 1.2, 0.04], "position": [0.55, 0.0, -0.02]}  # scene (a)'s


def pgsel_bin() -> Path:
    """The CLI under test, found as every CLI test finds it (``test_rank.cli``)."""
    exe = cli()
    if exe is None:
        pytest.skip("the pgsel CLI binary was not found")
    return Path(exe)


def scene(tmp_path: Path, params: dict) -> Path:
    doc = {
        "robot": {"urdf": str(GANTRY), "tcp": "tool", "seed": [0.3, 0, 0.5, 0, 0, 0]},
        "object": {"mass": 0.5, "inertia": {"ixx": 1e-3, "iyy": 2e-3, "izz": 3e-3}},
        "trajectory": {
            "dt": 0.02,
            "profile": "min_jerk",
            "keyframes": [{"t": 0.0, "position": [0.3, 0, 0.5]}, {"t": 1.0, "position": [0.7, 0, 0.5]}],
        },
        "grasps": [{"id": "from-below"}],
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


class Robot:
    """Pinocchio's model of a URDF (`lock`: joints held at a value), its collision
    primitives, and coal's table."""

    def __init__(self, urdf: Path, tcp: str, table: dict, lock: dict | None = None):
        full = pin.buildModelFromUrdf(str(urdf))
        geom = pin.buildGeomFromUrdf(full, str(urdf), pin.GeometryType.COLLISION)
        if lock:
            q = pin.neutral(full)
            ids = []
            for name, value in lock.items():
                j = full.getJointId(name)
                ids.append(j)
                q[full.joints[j].idx_q] = value
            self.model, self.geom = pin.buildReducedModel(full, geom, ids, q)
        else:
            self.model, self.geom = full, geom
        self.data = self.model.createData()
        self.gdata = pin.GeometryData(self.geom)
        self.tcp = self.model.getFrameId(tcp)
        self.table = coal.Box(*table["size"])
        self.table_tf = coal.Transform3s(np.eye(3), np.array(table["position"]))

    def tcp_pose(self, q) -> pin.SE3:
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q))
        return self.data.oMf[self.tcp]

    def place(self, q):
        pin.updateGeometryPlacements(self.model, self.data, self.geom, self.gdata, np.asarray(q))
        return [
            (self.model.frames[go.parentFrame].name, go.geometry, self.gdata.oMg[k])
            for k, go in enumerate(self.geom.geometryObjects)
        ]

    def overlapping_links(self, q) -> set[str]:
        """The links any of whose collision primitives overlaps the table (coal)."""
        hit = set()
        for link, shape, m in self.place(q):
            req, res = coal.CollisionRequest(), coal.CollisionResult()
            if coal.collide(shape, coal.Transform3s(m.rotation, m.translation), self.table, self.table_tf, req, res):
                hit.add(link)
        return hit

    def self_overlaps(self, q) -> set[frozenset]:
        """The pairs of links with collision primitives that overlap (coal)."""
        placed = self.place(q)
        out = set()
        for a, (la, sa, ma) in enumerate(placed):
            for lb, sb, mb in placed[a + 1 :]:
                if la == lb:
                    continue
                req, res = coal.CollisionRequest(), coal.CollisionResult()
                ta = coal.Transform3s(ma.rotation, ma.translation)
                tb = coal.Transform3s(mb.rotation, mb.translation)
                if coal.collide(sa, ta, sb, tb, req, res):
                    out.add(frozenset((la, lb)))
        return out


@pytest.fixture(scope="module")
def gantry():
    return Robot(GANTRY, "tool", TABLE)


@pytest.fixture(scope="module")
def panda_a():
    # Scene (a)'s Panda; the fingers (not among the links checked here) at 0.
    return Robot(PANDA, "panda_hand_tcp", TABLE_A, {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0})


def grasp_pose(res, k: int) -> pin.SE3:
    """T_WG at sample k: T_WC(t_k) . T_CG with the identity grasp."""
    pos = np.array(res["object_trajectory"]["position"][k])
    x, y, z, w = res["object_trajectory"]["quaternion"][k]
    return pin.SE3(pin.Quaternion(w, x, y, z).toRotationMatrix(), pos)


def check_line(robot: Robot, path: dict, end: pin.SE3, distance: float, steps: int) -> None:
    """Every row's TCP on the approach line of `end`, at its stated distance back."""
    d = np.array(path["distance"])
    assert len(path["q"]) == steps + 1
    assert np.allclose(np.abs(np.diff(d)), distance / steps, atol=1e-15)
    axis = end.rotation[:, 2]
    for s, q in zip(d, path["q"]):
        tcp = robot.tcp_pose(q)
        want = end.translation - s * axis
        assert np.linalg.norm(tcp.translation - want) < 1e-6, (s, tcp.translation, want)
        # The grasp's orientation (within IK's orientation tolerance, 1e-4 rad).
        assert np.linalg.norm(pin.log3(end.rotation.T @ tcp.rotation)) < 1e-4


def test_an_approach_through_the_table_is_blocked(tmp_path, gantry):
    res = rank(scene(tmp_path, {"retreat": {"distance": 0}}))
    g = res["grasps"][0]
    reason = g["reason"]
    assert reason is not None and reason["code"] == "approach_blocked", reason
    assert (reason["link"], reason["obstacle"]) == ("tool", "table"), reason
    path = g["approach"]
    assert path["distance"][0] == pytest.approx(0.1) and path["distance"][-1] == 0.0
    # The approach ends at the transport's first configuration, bit for bit.
    q0 = g["trajectory"]["q"][0]
    assert path["q"][-1] == q0
    check_line(gantry, path, grasp_pose(res, 0), 0.1, 10)
    # Coal: the row at fault overlaps the table with the named link; the rows nearer the
    # grasp, the grasp included, do not.
    row = reason["sample"]
    assert path["distance"][row] == pytest.approx(0.03)
    assert reason["link"] in gantry.overlapping_links(path["q"][row])
    for q in path["q"][row + 1 :]:
        assert gantry.overlapping_links(q) == set()
    # The same grasp without the approach (and the retreat) is feasible, its transport
    # starting at the same configuration.
    off = rank(scene(tmp_path, {"approach": {"distance": 0}, "retreat": {"distance": 0}}))
    assert off["grasps"][0]["feasible"], off["grasps"][0]["reason"]
    assert "approach" not in off["grasps"][0]
    assert off["grasps"][0]["trajectory"]["q"][0] == q0


def test_a_retreat_into_the_table_is_blocked(tmp_path, gantry):
    res = rank(scene(tmp_path, {"approach": {"distance": 0}}))
    g = res["grasps"][0]
    reason = g["reason"]
    assert reason is not None and reason["code"] == "retreat_blocked", reason
    assert (reason["link"], reason["obstacle"]) == ("tool", "table"), reason
    q = g["trajectory"]["q"]
    assert len(q) == len(res["object_trajectory"]["t"])
    path = g["retreat"]
    assert path["q"][0] == q[-1]
    assert path["distance"][0] == 0.0 and path["distance"][-1] == pytest.approx(0.1)
    check_line(gantry, path, grasp_pose(res, len(q) - 1), 0.1, 10)
    row = reason["sample"]
    assert path["distance"][row] == pytest.approx(0.03)
    assert reason["link"] in gantry.overlapping_links(path["q"][row])
    for qr in path["q"][:row]:
        assert gantry.overlapping_links(qr) == set()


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
