"""The motion between samples (issue 20, docs/method.md#between-samples), through the CLI.

A 2 mm plate is placed across the hand's path halfway between two samples of a coarse
trajectory. coal (3.x, through Pinocchio's geometry of the same URDF) checks the geometry
independently: every collision element is clear of the plate at every sample of the
joint path pgsel reports, and the hand overlaps it at the middle of the interval and at
the point pgsel names. The grasp must then be `collision_between` at that interval with
the plate named; the same plate lifted out of the way (coal: clear at 200 points of every
interval) leaves the grasp feasible.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from test_approach_retreat import rank as rank_file

pin = pytest.importorskip("pinocchio")
coal = pytest.importorskip("coal")

REPO = Path(__file__).resolve().parents[3]
URDF = REPO / "assets/robots/panda/panda.urdf"
TCP = "panda_hand_tcp"
PLATE = [0.002, 0.03, 0.03]
SEED = [0, -0.785, 0, -2.356, 0, 1.571, 0.785]
SIDE_A180 = [0.0, 0.7071067811865475, 0.0, 0.7071067811865476]


def scene(obstacles, between=True):
    # Scene (a)'s side grasp side-h2-a180 (approach along +x), the object carried 0.5 m
    # across in three steps (4 samples).
    return {
        "robot": {"urdf": "builtin:panda", "tcp": TCP, "seed": SEED},
        "object": {"mass": 0.2, "inertia": {"ixx": 1e-4, "iyy": 1e-4, "izz": 1e-4}},
        "trajectory": {
            "dt": 1.0,
            "keyframes": [
                {"t": 0.0, "position": [0.5, -0.25, 0.25]},
                {"t": 3.0, "position": [0.5, 0.25, 0.25]},
            ],
        },
        "grasps": [{"id": "g", "position": [-0.035, 0.0, 0.0], "quaternion": SIDE_A180}],
        "obstacles": obstacles,
        "params": {
            "ik": {"max_joint_step": 1.0},
            # As in the bundled scenes: the capsule model's links 5 and 7 overlap in
            # reachable poses.
            "allowed_self_contacts": [["panda_link5", "panda_link7"]],
            "checks": {"between_samples": between},
            # The transport's intervals are under test here (the paths' own
            # certification: tests/approach_retreat.rs); off, so they do not block first.
            "approach": {"distance": 0},
            "retreat": {"distance": 0},
        },
    }


def rank(tmp_path: Path, doc, name: str):
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(doc))
    return rank_file(path)


def reduced_panda():
    full = pin.buildModelFromUrdf(str(URDF))
    geom = pin.buildGeomFromUrdf(full, str(URDF), pin.COLLISION, package_dirs=[str(URDF.parent)])
    lock = [full.getJointId(n) for n in ("panda_finger_joint1", "panda_finger_joint2")]
    model, geom = pin.buildReducedModel(full, geom, lock, pin.neutral(full))
    return model, geom


def plate_obstacle(center, normal, name="plate"):
    x = normal / np.linalg.norm(normal)
    y = np.cross([0.0, 0.0, 1.0], x)
    y /= np.linalg.norm(y)
    R = np.column_stack([x, y, np.cross(x, y)])
    q = pin.Quaternion(R)
    pose = {"position": [float(v) for v in center], "quaternion": [q.x, q.y, q.z, q.w]}
    return {"id": name, "box": {"size": PLATE}, "pose": pose}, pin.SE3(R, np.asarray(center))


class Geometry:
    """The arm's collision elements (coal, placed by Pinocchio) against one box."""

    def __init__(self, placement: pin.SE3):
        self.model, self.geom = reduced_panda()
        self.data = self.model.createData()
        self.gdata = pin.GeometryData(self.geom)
        self.box = coal.Box(*PLATE)
        self.tf = coal.Transform3s(placement.rotation, placement.translation)

    def distances(self, q):
        """Per link, the smallest signed distance of its elements to the box at `q`."""
        pin.updateGeometryPlacements(self.model, self.data, self.geom, self.gdata, np.asarray(q))
        out = {}
        for i, obj in enumerate(self.geom.geometryObjects):
            M = self.gdata.oMg[i]
            tf = coal.Transform3s(M.rotation, M.translation)
            req, res = coal.DistanceRequest(), coal.DistanceResult()
            req.enable_signed_distance = True
            d = coal.distance(obj.geometry, tf, self.box, self.tf, req, res)
            link = self.model.frames[obj.parentFrame].name
            out[link] = min(out.get(link, np.inf), d)
        return out


def test_thin_plate_between_samples_is_caught(tmp_path):
    free = rank(tmp_path, scene([]), "free")
    g = free["grasps"][0]
    assert g["feasible"], g["reason"]
    q = np.array(g["trajectory"]["q"])
    assert len(q) == 4
    model, _ = reduced_panda()
    data = model.createData()
    tcp = model.getFrameId(TCP)

    def tcp_at(qq):
        pin.framesForwardKinematics(model, data, np.asarray(qq))
        return data.oMf[tcp].translation.copy()

    # Across the hand's path at the middle of interval 1 (samples 1 and 2), the joints
    # interpolated linearly.
    mid = 0.5 * (q[1] + q[2])
    normal = tcp_at(q[2]) - tcp_at(q[1])
    plate, placement = plate_obstacle(tcp_at(mid), normal)
    geo = Geometry(placement)
    for k, row in enumerate(q):
        d = geo.distances(row)
        assert min(d.values()) > 0.005, f"sample {k} touches the plate: {d}"
    d = geo.distances(mid)
    assert min(d.values()) < -0.001, f"the hand should be deep in the plate at mid-interval: {d}"

    res = rank(tmp_path, scene([plate]), "plate")
    g = res["grasps"][0]
    assert np.array_equal(np.array(g["trajectory"]["q"]), q)  # IK does not see obstacles
    r = g["reason"]
    assert not g["feasible"] and r["code"] == "collision_between", r
    assert (r["sample"], r["obstacle"]) == (1, "plate"), r
    assert 0.0 < r["s"] < 1.0
    # pgsel declares contact once a distance is within 0.1 mm (docs/method.md#between-samples):
    # coal finds the link it names at most that far from the plate at the point it names.
    d = geo.distances(q[1] + r["s"] * (q[2] - q[1]))
    assert d[r["link"]] <= 1e-4 + 1e-9, (r, d)

    # Without the check the samples alone pass it.
    off = rank(tmp_path, scene([plate], between=False), "off")
    assert off["grasps"][0]["feasible"], off["grasps"][0]["reason"]

    # The same plate 0.25 m higher: clear along the whole interpolated path (coal at 200
    # points of every interval), and the grasp is feasible.
    lifted, placement = plate_obstacle(tcp_at(mid) + [0.0, 0.0, 0.25], normal)
    geo = Geometry(placement)
    for k in range(len(q) - 1):
        for s in np.linspace(0.0, 1.0, 200):
            d = geo.distances(q[k] + s * (q[k + 1] - q[k]))
            assert min(d.values()) > 0, (k, s, d)
    res = rank(tmp_path, scene([lifted]), "lifted")
    g = res["grasps"][0]
    assert g["feasible"], g["reason"]
