#!/usr/bin/env python3
"""The Python peer of `pgsel rank`: a scene ranked as a careful Python user would.

It reads the same scene file (YAML or JSON) and follows docs/method.md step by step:

* the robot from its URDF with Pinocchio (`pin.buildModelFromUrdf`,
  `pin.buildGeomFromUrdf`), reduced to the chain root -> TCP with
  `pin.buildReducedModel` (other joints locked as docs/method.md#robot-model says);
* the object's keyframes resampled on the uniform grid (min-jerk or linear, slerp);
* per grasp the TCP path `T_WG = T_WC T_CG` and a damped-least-squares IK loop in
  Pinocchio (`forwardKinematics`, `computeFrameJacobian` LOCAL_WORLD_ALIGNED), with the
  scene's tolerances, iteration and step limits, Levenberg-Marquardt damping
  `lambda = e'We + damping`, the joint limits clipped into the step, refinement;
* finite differences with numpy, torques by `pin.rnea` on the model with the object
  appended to the TCP body (`appendBodyToJoint`), the mass matrix by `pin.crba`, the
  effective mass at the object's CoM, manipulability by numpy's batched SVD;
* the collision field with coal through Pinocchio's geometry model
  (`pin.computeDistances`; mesh collision elements as coal convex hulls), the collision,
  object and self-collision checks by `pin.computeCollisions`;
* the four costs, feasibility, z-scores, scores and ranks as in docs/method.md.

Usage:
    peer.py SCENE [--json OUT]                  rank the scene (own IK), print a table
    peer.py SCENE --joints PGSEL.json [--json OUT]
        take the joint paths of `pgsel rank SCENE --format json --trajectories` instead
        of its own IK and compute the four raw costs of every grasp pgsel found feasible

IK differs from pgsel's in what the method leaves to the solver: random restarts come
from numpy's generator (not ChaCha8 seeded by the grasp's pose), one IK branch per grasp
(pgsel's auto for a redundant arm; a scene with `params.ik.branches` > 1 is refused), and
limits are clipped into the step rather than solved as a QP. `robot.body_points`,
`halfspaces` shapes and the `preference` settings other than `none` are not supported.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

T_START = time.perf_counter()

import coal  # noqa: E402
import pinocchio as pin  # noqa: E402
import yaml  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
BUNDLED_PANDA = REPO / "assets/robots/panda/panda.urdf"
PANDA_READY = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

IK_DEFAULTS = {
    "position_tolerance": 1e-5,
    "orientation_tolerance": 1e-4,
    "max_joint_step": 0.5,
    "max_prismatic_step": 0.05,
    "restarts": 20,
    "max_iterations": 200,
    "iteration_step": 0.5,
    "iteration_prismatic_step": 0.1,
    "damping": 1e-6,
    "orientation_weight": 1.0,
    "preference": "none",
    "branches": 0,
    "refine_position_tolerance": 1e-10,
    "refine_orientation_tolerance": 1e-9,
    "refine_iterations": 6,
}
OBJECTIVES = ("collision", "torque", "safety", "manipulability")


# ---------------------------------------------------------------- scene


def se3(pose: dict | None) -> pin.SE3:
    """`{position, quaternion [x, y, z, w]}` -> pin.SE3 (normalised quaternion)."""
    pose = pose or {}
    p = np.array(pose.get("position", [0.0, 0.0, 0.0]), dtype=float)
    x, y, z, w = pose.get("quaternion", [0.0, 0.0, 0.0, 1.0])
    q = pin.Quaternion(w, x, y, z)
    q.normalize()
    return pin.SE3(q.toRotationMatrix(), p)


def resample(traj: dict) -> tuple[np.ndarray, list[pin.SE3], float]:
    """docs/method.md#trajectory-resampling: t_k, T_WC(t_k), dt'."""
    kfs = traj["keyframes"]
    ts = [float(k["t"]) for k in kfs]
    ps = [np.array(k.get("position", [0, 0, 0]), dtype=float) for k in kfs]
    qs = []
    for k in kfs:
        q = np.array(k.get("quaternion", [0, 0, 0, 1]), dtype=float)
        qs.append(q / np.linalg.norm(q))
    t0, t1, dt = ts[0], ts[-1], float(traj["dt"])
    n = int(math.floor((t1 - t0) / dt + 0.5)) + 1
    dte = (t1 - t0) / (n - 1)
    min_jerk = traj.get("profile", "linear") == "min_jerk"
    t_out, poses, seg = [], [], 0
    for k in range(n):
        tk = t1 if k == n - 1 else t0 + k * dte
        while seg + 2 < len(kfs) and tk > ts[seg + 1]:
            seg += 1
        s = min(max((tk - ts[seg]) / (ts[seg + 1] - ts[seg]), 0.0), 1.0)
        if min_jerk:
            s = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
        p = ps[seg] * (1.0 - s) + ps[seg + 1] * s
        qa, qb = qs[seg], qs[seg + 1].copy()
        d = float(qa @ qb)
        if d < 0.0:
            qb, d = -qb, -d
        if d > 1.0 - 1e-12:
            v = qa * (1.0 - s) + qb * s
        else:
            th = math.acos(min(d, 1.0))
            v = qa * (math.sin((1.0 - s) * th) / math.sin(th)) + qb * (math.sin(s * th) / math.sin(th))
        v = v / np.linalg.norm(v)
        t_out.append(tk)
        poses.append(pin.SE3(pin.Quaternion(v[3], v[0], v[1], v[2]).toRotationMatrix(), p))
    return np.array(t_out), poses, dte


def gpd_grasps(entry: dict, base: Path, first: pin.SE3) -> list[dict]:
    """GPD 2.x text rows (position, axis, approach, binormal, width), hand frame
    [approach, binormal, axis] projected onto the nearest rotation; docs/grasp-sources.md."""
    if entry.get("format") != "gpd":
        raise SystemExit(f"peer: grasps_file format {entry.get('format')!r} is not supported")
    hand_to_tcp = se3(entry["hand_to_tcp"]) if "hand_to_tcp" in entry else pin.SE3(
        np.array([[0.0, 0, 1], [0, 1, 0], [-1, 0, 0]]), np.array([0.06, 0, 0])
    )
    frame = entry["frame"]
    cam = se3(entry.get("camera_pose"))
    out = []
    path = base / entry["path"]
    for row, line in enumerate(l for l in path.read_text().splitlines() if l.strip()):
        v = [float(x) for x in line.split(",") if x.strip()]
        if len(v) == 16:
            v = v[0:3] + v[6:]
        pos, axis, appr, binorm, width = v[0:3], v[3:6], v[6:9], v[9:12], v[12]
        m = np.column_stack([appr, binorm, axis])
        u, _, vt = np.linalg.svd(m)
        t_fh = pin.SE3(u @ vt, np.array(pos))
        t_fg = t_fh * hand_to_tcp
        if frame == "object":
            t_cg = t_fg
        elif frame == "world":
            t_cg = first.inverse() * t_fg
        else:
            t_cg = first.inverse() * cam * t_fg
        out.append({"id": f"{path.stem}-{row}", "pose": t_cg, "width": width})
    return out


def scene_grasps(scene: dict, base: Path, first: pin.SE3) -> list[dict]:
    grasps = []
    for i, g in enumerate(scene.get("grasps", []) or []):
        grasps.append({"id": g.get("id", f"g{i}"), "pose": se3(g), "width": g.get("width")})
    files = scene.get("grasps_file")
    if files is not None:
        for entry in files if isinstance(files, list) else [files]:
            grasps += gpd_grasps(entry, base, first)
    if scene.get("grasps_sample"):
        raise SystemExit("peer: grasps_sample is not supported; write the grasps out")
    return grasps


def resolve_urdf(robot: dict, base: Path) -> tuple[Path, list[str]]:
    """The URDF file and the directories Pinocchio looks `package://` meshes up in."""
    urdf = robot["urdf"]
    dirs = [str((base / d).parent) for d in (robot.get("package_dirs") or {}).values()]
    dirs += [d for d in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if d]
    if urdf == "builtin:panda":
        return BUNDLED_PANDA, dirs
    if urdf.startswith("package://"):
        pkg, rest = urdf[len("package://"):].split("/", 1)
        for name, d in (robot.get("package_dirs") or {}).items():
            if name == pkg and (base / d / rest).is_file():
                return base / d / rest, dirs
        for d in dirs:
            if (Path(d) / pkg / rest).is_file():
                return Path(d) / pkg / rest, dirs
        raise SystemExit(f"peer: {urdf} not found (set ROS_PACKAGE_PATH)")
    return base / urdf, dirs


# ---------------------------------------------------------------- robot


class Robot:
    """The reduced model root -> TCP, its collision geometry, and the obstacles."""

    def __init__(self, scene: dict, base: Path):
        robot = scene["robot"]
        self.urdf, self.package_dirs = resolve_urdf(robot, base)
        builtin = robot["urdf"] == "builtin:panda"
        self.tcp = robot.get("tcp", "panda_hand_tcp" if builtin else None)
        if self.tcp is None:
            raise SystemExit("peer: give robot.tcp")
        if robot.get("body_points"):
            raise SystemExit("peer: robot.body_points is not supported")
        self.full = pin.buildModelFromUrdf(str(self.urdf))
        self.full_geom = pin.buildGeomFromUrdf(
            self.full, str(self.urdf), pin.GeometryType.COLLISION, package_dirs=self.package_dirs
        )
        self.locked = dict(robot.get("locked") or {})
        self.mimics = {}
        for j in ET.parse(self.urdf).getroot().iter("joint"):
            m = j.find("mimic")
            if m is not None:
                self.mimics[j.get("name")] = (
                    m.get("joint"), float(m.get("multiplier", 1.0)), float(m.get("offset", 0.0))
                )
        gripper = scene.get("gripper")
        if gripper is None and builtin:
            gripper = {"max_width": 0.08, "finger_joints": {"panda_finger_joint1": 0.5}}
        self.gripper = gripper or {}
        self.t_wb = se3(robot.get("base"))
        self.t_lg = se3(robot.get("tcp_offset"))
        self.params = scene.get("params") or {}
        self.scene_object = scene["object"]
        self.obstacles = scene.get("obstacles") or []
        self.model, self.geom = self.reduced({})
        m = self.model
        self.n = m.nq
        self.lo = m.lowerPositionLimit.copy()
        self.hi = m.upperPositionLimit.copy()
        self.revolute = np.array(
            [not m.joints[j].shortname().startswith("JointModelP") for j in range(1, m.njoints)]
        )
        self.vel_limit = np.where(m.velocityLimit > 0, m.velocityLimit, np.inf)
        self.eff_limit = np.where(m.effortLimit > 0, m.effortLimit, np.inf)
        g = np.array(scene.get("gravity", [0, 0, -9.81]), dtype=float)
        self.gravity_b = self.t_wb.rotation.T @ g  # the model's frame is B
        m.gravity = pin.Motion(self.gravity_b, np.zeros(3))
        self.tcp_frame = m.frames[m.getFrameId(self.tcp)]
        self.tcp_joint = self.tcp_frame.parentJoint
        self.t_jg = self.tcp_frame.placement * self.t_lg  # TCP in its joint's frame
        m.addFrame(pin.Frame("peer_tcp", self.tcp_joint, m.getFrameId(self.tcp), self.t_jg, pin.FrameType.OP_FRAME))
        self.fid = m.getFrameId("peer_tcp")
        self.data = m.createData()
        seed = robot.get("seed", PANDA_READY if builtin else None)
        if seed is None:  # pgsel's suggested seed is not reproduced; the middle of the ranges
            seed = [0.5 * (a + b) if np.isfinite(a + b) else 0.0 for a, b in zip(self.lo, self.hi)]
        self.seeds = [np.array(s, float) for s in (seed if isinstance(seed[0], list) else [seed])]
        self._world, self._placed, self._placements = None, None, {}

    def lock_values(self, extra: dict) -> tuple[list[int], np.ndarray]:
        full = self.full
        chain, j = set(), full.frames[full.getFrameId(self.tcp)].parentJoint
        while j != 0:
            chain.add(j)
            j = full.parents[j]
        values = dict(self.locked)
        values.update(extra)

        def value(name: str) -> float:
            jid = full.getJointId(name)
            lo, hi = full.lowerPositionLimit[full.idx_qs[jid]], full.upperPositionLimit[full.idx_qs[jid]]
            if name in values:
                return float(values[name])
            if name in self.mimics and self.mimics[name][0] not in [full.names[c] for c in chain]:
                leader, mult, off = self.mimics[name]
                return mult * value(leader) + off
            return float(min(max(0.0, lo), hi))

        q_ref, ids = pin.neutral(full), []
        for jid in range(1, full.njoints):
            if jid not in chain:
                q_ref[full.idx_qs[jid]] = value(full.names[jid])
                ids.append(jid)
        return ids, q_ref

    def reduced(self, extra: dict):
        ids, q_ref = self.lock_values(extra)
        model, geom = pin.buildReducedModel(self.full, self.full_geom, ids, q_ref)
        for go in geom.geometryObjects:  # meshes as their convex hulls, as pgsel
            if isinstance(go.geometry, coal.BVHModelBase):
                go.geometry.buildConvexHull(True, "Qt")
                go.geometry = go.geometry.convex
        return model, geom

    def world(self, width):
        """The collision world, its finger bodies placed for a grasp width (the fingers
        at `k * width`, docs/grasp-sources.md#the-gripper)."""
        if self._world is None:
            self._world = World(self, self.geom)
            self._placed = None
        fingers = self.gripper.get("finger_joints") or {}
        key = width if (width is not None and fingers) else None
        if key != self._placed:
            extra = {} if key is None else {j: k * width for j, k in fingers.items()}
            for i, x in self.locked_placements(extra).items():
                self._world.geom.geometryObjects[i].placement = x
                self._world.checks.geometryObjects[i].placement = x
            self._placed = key
        return self._world

    def locked_placements(self, extra: dict) -> dict:
        """Placements in their reduced joint of the bodies on locked joints, with the
        locked joints at their values plus `extra`."""
        key = tuple(sorted(extra.items()))
        if key in self._placements:
            return self._placements[key]
        full, fg = self.full, self.full_geom
        _, q_ref = self.lock_values(extra)
        fd, gd = full.createData(), fg.createData()
        pin.updateGeometryPlacements(full, fd, fg, gd, q_ref)
        chain = {full.getJointId(self.model.names[j]) for j in range(1, self.model.njoints)}
        out = {}
        for i, go in enumerate(fg.geometryObjects):
            if go.parentJoint != 0 and go.parentJoint not in chain:
                jr = self.geom.geometryObjects[i].parentJoint
                assert self.geom.geometryObjects[i].name == go.name
                jf = full.getJointId(self.model.names[jr]) if jr != 0 else 0
                out[i] = fd.oMi[jf].inverse() * gd.oMg[i]
        self._placements[key] = out
        return out


def shape(spec: dict):
    if "box" in spec:
        return coal.Box(*[float(x) for x in spec["box"]["size"]])
    if "sphere" in spec:
        return coal.Sphere(float(spec["sphere"]["radius"]))
    if "cylinder" in spec:
        return coal.Cylinder(float(spec["cylinder"]["radius"]), float(spec["cylinder"]["height"]))
    if "capsule" in spec:
        return coal.Capsule(float(spec["capsule"]["radius"]), float(spec["capsule"]["length"]))
    if "convex" in spec:
        pts = np.array(spec["convex"]["points"], dtype=float)
        return coal.Convex.convexHull(pts, False, "Qt")
    raise SystemExit(f"peer: shape {sorted(spec)} is not supported")


class World:
    """One geometry model: arm bodies, obstacles (on the universe) and the held object."""

    def __init__(self, r: Robot, geom: pin.GeometryModel):
        m = r.model
        self.geom = pin.GeometryModel()
        self.bodies, self.link = [], []
        for go in geom.geometryObjects:
            idx = self.geom.addGeometryObject(go)
            self.link.append(m.frames[go.parentFrame].name)
            if go.parentJoint != 0:
                self.bodies.append(idx)
        self.obst, self.obst_id = [], []
        for i, o in enumerate(r.obstacles):
            oid = o.get("id", f"obstacle{i}")
            placement = r.t_wb.inverse() * se3(o.get("pose"))
            go = pin.GeometryObject(f"obstacle:{oid}", 0, 0, placement, shape(o))
            self.obst.append(self.geom.addGeometryObject(go))
            self.obst_id.append(oid)
            self.link.append(None)
        allowed = {(c["link"], c["obstacle"]) for c in r.params.get("allowed_contacts", []) or []}
        # the field: every moving arm body against every obstacle; pair_body[p] is the
        # body (column of the field) of pair p, the field takes the nearest obstacle
        self.pair_body, field_bodies = [], {}
        for b in self.bodies:
            for h, oid in zip(self.obst, self.obst_id):
                if (self.link[b], oid) not in allowed:
                    self.geom.addCollisionPair(pin.CollisionPair(b, h))
                    self.pair_body.append(field_bodies.setdefault(b, len(field_bodies)))
        self.n_field = len(self.geom.collisionPairs)
        self.n_field_bodies = len(field_bodies)
        self.pair_body = np.array(self.pair_body, dtype=int)
        self.field_data = self.geom.createData()
        for req in self.field_data.distanceRequests:
            req.gjk_tolerance = 1e-12
            req.gjk_max_iterations = 1000
        # the object (its placement set per grasp) and the overlap checks
        self.checks = pin.GeometryModel()
        for go in self.geom.geometryObjects:
            self.checks.addGeometryObject(go)
        self.object = None
        obj = r.scene_object
        chk = {"object_collision": True, "self_collision": True}
        chk.update(r.params.get("checks") or {})
        if obj.get("shape") and chk["object_collision"]:
            go = pin.GeometryObject("object", r.tcp_joint, pin.SE3.Identity(), shape(obj["shape"]))
            self.object = self.checks.addGeometryObject(go)
            below = set(j for j in range(1, m.njoints) if self._below(m, j, r.tcp_joint))
            for b in self.bodies:
                if self.geom.geometryObjects[b].parentJoint not in below:
                    self.checks.addCollisionPair(pin.CollisionPair(b, self.object))
        self.n_object = len(self.checks.collisionPairs)
        if chk["self_collision"]:
            ok = {frozenset(p) for p in r.params.get("allowed_self_contacts", []) or []}
            arm = [i for i, l in enumerate(self.link) if l is not None]
            for x in range(len(arm)):
                for y in range(x + 1, len(arm)):
                    a, b = arm[x], arm[y]
                    ja = self.geom.geometryObjects[a].parentJoint
                    jb = self.geom.geometryObjects[b].parentJoint
                    if ja == jb or m.parents[ja] == jb or m.parents[jb] == ja:
                        continue
                    if frozenset((self.link[a], self.link[b])) in ok:
                        continue
                    self.checks.addCollisionPair(pin.CollisionPair(a, b))
        self.check_data = self.checks.createData()
        self.data = m.createData()
        # pairs overlapping at the first seed are allowed
        if len(self.checks.collisionPairs) > self.n_object:
            pin.computeCollisions(m, self.data, self.checks, self.check_data, r.seeds[0], False)
            for p, res in enumerate(self.check_data.collisionResults):
                if p >= self.n_object and res.isCollision():
                    self.check_data.deactivateCollisionPair(p)

    @staticmethod
    def _below(m, j, root) -> bool:
        while j != 0:
            if j == root:
                return True
            j = m.parents[j]
        return False


# ---------------------------------------------------------------- IK


class Ik:
    def __init__(self, r: Robot):
        self.r = r
        p = dict(IK_DEFAULTS)
        p.update((r.params.get("ik") or {}))
        if p["branches"] not in (0, 1) or p["preference"] != "none":
            raise SystemExit("peer: one IK branch and preference none only")
        self.p = p
        wo = p["orientation_weight"]
        self.w = np.array([1.0, 1, 1, wo, wo, wo])
        self.it_step = np.where(r.revolute, p["iteration_step"], p["iteration_prismatic_step"])
        self.max_step = np.where(r.revolute, p["max_joint_step"], p["max_prismatic_step"])
        self.rng = np.random.default_rng(0)
        self.reach = None

    def error(self, q, target):
        r = self.r
        pin.forwardKinematics(r.model, r.data, q)
        x = pin.updateFramePlacement(r.model, r.data, r.fid)
        e = np.concatenate([target.translation - x.translation, pin.log3(target.rotation @ x.rotation.T)])
        return e

    def box_qp(self, H, g, lb, ub):
        """min ½ xᵀHx − gᵀx subject to lb ≤ x ≤ ub: the unconstrained minimiser when it
        is inside the box, else a primal active set (fix violated bounds, solve the free
        block, release bounds whose multiplier has the wrong sign)."""
        x = np.linalg.solve(H, g)
        if np.all((x >= lb) & (x <= ub)):
            return x
        state = np.where(x < lb, -1, np.where(x > ub, 1, 0))
        for _ in range(2 * len(x) + 2):
            x = np.where(state < 0, lb, np.where(state > 0, ub, 0.0))
            free = state == 0
            if free.any():
                rhs = g[free] - H[np.ix_(free, ~free)] @ x[~free]
                x[free] = np.linalg.solve(H[np.ix_(free, free)], rhs)
            lo_v, hi_v = free & (x < lb), free & (x > ub)
            if lo_v.any() or hi_v.any():
                state[lo_v], state[hi_v] = -1, 1
                continue
            grad = H @ x - g  # multipliers of the fixed bounds
            release = ((state < 0) & (grad < 0)) | ((state > 0) & (grad > 0))
            if not release.any():
                return x
            state[release] = 0
        return np.clip(x, lb, ub)

    def attempt(self, q, target, tol_p, tol_o, iters, stall):
        """Damped least squares from q with Levenberg-Marquardt trust control (a step
        that does not reduce the weighted error is undone and retried with the damping
        raised); (best q, converged, |e_p|, |e_o|)."""
        r, p, w = self.r, self.p, self.w
        q = q.copy()
        best = (np.inf, np.inf, np.inf)
        best_q = q.copy()
        nu, it, checkpoint = 1.0, 0, np.inf
        while True:
            e = self.error(q, target)
            err2 = float(e @ (w * e))
            ep, eo = float(np.linalg.norm(e[:3])), float(np.linalg.norm(e[3:]))
            if ep <= tol_p and eo <= tol_o:
                return q, True, ep, eo
            if err2 < best[0]:
                best, best_q = (err2, ep, eo), q.copy()
                nu = max(nu * 0.25, 1.0)
            else:
                if it == 0 or nu >= 1e12:
                    break
                q = best_q.copy()
                e = self.error(q, target)
                nu *= 4.0
            if it >= iters:
                break
            if stall and it % 10 == 0:
                if it > 0 and best[0] > 0.97 * checkpoint:
                    break
                checkpoint = best[0]
            J = pin.computeFrameJacobian(r.model, r.data, q, r.fid, LWA)
            lam = nu * (float(e @ (w * e)) + p["damping"])
            JW = J.T * w
            H = JW @ J + lam * np.eye(r.n)
            lb = np.minimum(np.maximum(r.lo - q, -self.it_step), 0.0)
            ub = np.maximum(np.minimum(r.hi - q, self.it_step), 0.0)
            q = np.clip(q + self.box_qp(H, JW @ e, lb, ub), r.lo, r.hi)
            it += 1
        return best_q, False, best[1], best[2]

    def point(self, q0, target):
        """One solve from q0, refined toward the refinement tolerances (kept only when
        it still meets the feasibility tolerances)."""
        p = self.p
        q, ok, _, _ = self.attempt(q0, target, p["position_tolerance"], p["orientation_tolerance"], p["max_iterations"], True)
        if not ok:
            return q, False
        q2, _, ep2, eo2 = self.attempt(
            q, target, p["refine_position_tolerance"], p["refine_orientation_tolerance"], p["refine_iterations"], False
        )
        if ep2 <= p["position_tolerance"] and eo2 <= p["orientation_tolerance"]:
            q = q2
        return q, True

    def reachable(self, target) -> bool:
        """The chain's reach bound (docs/method.md#ik-tracking): the TCP stays within
        sum of the placement translations after the first joint, the prismatic strokes
        and the TCP's offset in its body, of the first joint's origin."""
        if self.reach is None:
            m = self.r.model
            reach = float(np.linalg.norm(self.r.t_jg.translation))
            for j in range(1, self.r.tcp_joint + 1):
                if not self.r.revolute[j - 1]:
                    reach += max(abs(self.r.lo[j - 1]), abs(self.r.hi[j - 1]))
                if j > 1:
                    reach += float(np.linalg.norm(m.jointPlacements[j].translation))
            self.reach = (reach, m.jointPlacements[1].translation.copy())
        reach, origin = self.reach
        return np.linalg.norm(target.translation - origin) <= reach + self.p["position_tolerance"]

    def draws(self, k):
        r = self.r
        lo = np.where(np.isfinite(r.lo), r.lo, -np.pi)
        hi = np.where(np.isfinite(r.hi), r.hi, np.pi)
        return [self.rng.uniform(lo, hi) for _ in range(k)]

    def track(self, targets):
        """Joint path along the targets; (q array, None) or (q so far, reason)."""
        p, r = self.p, self.r
        q = None
        if not self.reachable(targets[0]):
            return np.zeros((0, r.n)), ("ik_failed", 0)
        for s in self.r.seeds + self.draws(p["restarts"]):
            q, ok = self.point(s, targets[0])
            if ok:
                break
        else:
            return np.zeros((0, r.n)), ("ik_failed", 0)
        path = [q]
        for k in range(1, len(targets)):
            prev = path[-1]
            q, ok = self.point(prev, targets[k])
            if ok and np.all(np.abs(q - prev) <= self.max_step):
                path.append(q)
                continue
            converged_far = ok
            starts = [np.clip(prev + self.rng.uniform(-1, 1, r.n) * self.max_step, r.lo, r.hi) for _ in range(8)]
            for s in starts + r.seeds + self.draws(p["restarts"]):
                q2, ok2 = self.point(s, targets[k])
                if ok2 and np.all(np.abs(q2 - prev) <= self.max_step):
                    path.append(q2)
                    break
            else:
                return np.array(path), ("joint_step" if converged_far else "ik_failed", k)
        return np.array(path), None


# ---------------------------------------------------------------- costs


def differences(x: np.ndarray, dt: float):
    v = np.empty_like(x)
    v[1:-1] = (x[2:] - x[:-2]) / (2 * dt)
    v[0] = (x[1] - x[0]) / dt
    v[-1] = (x[-1] - x[-2]) / dt
    a = np.empty_like(x)
    a[1:-1] = (x[2:] - 2 * x[1:-1] + x[:-2]) / dt**2
    a[0], a[-1] = a[1], a[-2]
    return v, a


class Evaluator:
    def __init__(self, scene: dict, base: Path):
        self.scene = scene
        self.t, self.poses, self.dt = resample(scene["trajectory"])
        self.grasps = scene_grasps(scene, base, self.poses[0])
        obj = scene["object"]
        self.robot = r = Robot(scene, base)
        self.mass = float(obj["mass"])
        i = obj["inertia"]
        self.inertia = np.array(
            [
                [i["ixx"], i.get("ixy", 0.0), i.get("ixz", 0.0)],
                [i.get("ixy", 0.0), i["iyy"], i.get("iyz", 0.0)],
                [i.get("ixz", 0.0), i.get("iyz", 0.0), i["izz"]],
            ],
            dtype=float,
        )
        params = scene.get("params") or {}
        self.delta = float(params.get("delta", 0.01))
        self.full_jac = params.get("manipulability_jacobian", "linear") == "full"
        self.checks = {"velocity_limit": True, "effort_limit": True}
        self.checks.update(params.get("checks") or {})
        self.allow_collision = bool(params.get("allow_collision", False))
        # object CoM velocities (W), as qd's rule
        pc = np.array([x.translation for x in self.poses])
        self.pd, _ = differences(pc, self.dt)
        self.t_bw = r.t_wb.inverse()
        self.ik = Ik(r)

    def payload_model(self, t_cg: pin.SE3):
        """The robot plus the object at T_LC = T_LG T_CG^-1, and a frame at its CoM."""
        r = self.robot
        m = pin.Model(r.model)
        t_jc = r.t_jg * t_cg.inverse()
        m.appendBodyToJoint(r.tcp_joint, pin.Inertia(self.mass, np.zeros(3), self.inertia), t_jc)
        m.addFrame(pin.Frame("peer_object", r.tcp_joint, r.fid, t_jc, pin.FrameType.OP_FRAME))
        return m, m.createData(), m.getFrameId("peer_object"), t_jc

    def costs(self, g: dict, q: np.ndarray, check: bool):
        """The four raw costs of a joint path, or (None, reason) when a check fails."""
        r, dt, n_s = self.robot, self.dt, len(q)
        qd, qdd = differences(q, dt)
        if check and self.checks["velocity_limit"]:
            bad = np.argwhere(~(np.abs(qd) <= r.vel_limit))
            if len(bad):
                return None, ("velocity_limit", int(bad[0][0]))
        m, d, fobj, t_jc = self.payload_model(g["pose"])
        tau = np.empty_like(q)
        jv = np.empty((n_s, 3, r.n))
        jtcp = np.empty((n_s, 6, r.n))
        minv = np.empty((n_s, r.n, r.n))
        for k in range(n_s):
            tau[k] = pin.rnea(m, d, q[k], qd[k], qdd[k])
            M = pin.crba(m, d, q[k])
            M = np.triu(M) + np.triu(M, 1).T
            minv[k] = np.linalg.inv(M)
            pin.computeJointJacobians(m, d, q[k])
            pin.updateFramePlacements(m, d)
            jv[k] = pin.getFrameJacobian(m, d, fobj, LWA)[:3]
            jtcp[k] = pin.getFrameJacobian(m, d, r.fid, LWA)
        if check and self.checks["effort_limit"]:
            bad = np.argwhere(~(np.abs(tau) <= r.eff_limit))
            if len(bad):
                return None, ("effort_limit", int(bad[0][0]))
        # collision field
        w = r.world(g.get("width"))
        dist = np.empty((n_s, w.n_field))
        for k in range(n_s):
            pin.computeDistances(r.model, w.data, w.geom, w.field_data, q[k])
            dist[k] = [res.min_distance for res in w.field_data.distanceResults]
        dist = np.maximum(dist, 0.0)
        nearest = np.full((n_s, w.n_field_bodies), np.inf)  # C_jk = min_h distance
        np.minimum.at(nearest, (slice(None), w.pair_body), dist)
        j_c = float(np.sum(1.0 / (nearest + self.delta)))
        if check and not self.allow_collision and w.n_field:
            hit = np.argwhere(dist <= 0.0)
            if len(hit):
                return None, ("collision", int(hit[0][0]))
        if check and len(w.checks.collisionPairs):
            if w.object is not None:
                w.checks.geometryObjects[w.object].placement = t_jc
            for k in range(n_s):
                if pin.computeCollisions(r.model, w.data, w.checks, w.check_data, q[k], True):
                    active = w.check_data.activeCollisionPairs
                    p = next(
                        i for i, res in enumerate(w.check_data.collisionResults) if active[i] and res.isCollision()
                    )
                    return None, ("object_collision" if p < w.n_object else "self_collision", k)
        # torque, eq. (3)
        imp = 0.5 * (tau[:-1] + tau[1:]) * dt
        j_t = float(np.mean(np.sum(imp * imp, axis=1)))
        # manipulability, eqs. (6)-(7)
        jm = jtcp if self.full_jac else jtcp[:, :3]
        sv = np.linalg.svd(jm, compute_uv=False)
        a = np.mean(sv[:, : min(jm.shape[1], r.n)], axis=1)
        if check and np.any(~(a >= 1e-12)):
            return None, ("degenerate", int(np.argmax(~(a >= 1e-12))))
        inv_a2 = 1.0 / (a * a)
        j_m = float(np.sum(0.5 * (inv_a2[:-1] + inv_a2[1:]) * dt))
        # safety, eqs. (4)-(5): the object's velocity in B's axes
        u = self.pd @ r.t_wb.rotation
        speed = np.linalg.norm(u, axis=1)
        keep = speed > 1e-6
        u = u[keep] / speed[keep, None]
        jvk = jv[keep]
        lam = np.einsum("ki,kij,klj,kml,km->k", u, jvk, minv[keep], jvk, u)
        j_s = float(np.mean(1.0 / lam)) if len(lam) else 0.0
        out = {"collision": j_c, "torque": j_t, "safety": j_s, "manipulability": j_m}
        if not all(math.isfinite(v) for v in out.values()):
            return None, ("non_finite", None)
        return out, None

    def targets(self, g):
        return [self.t_bw * x * g["pose"] for x in self.poses]


def rank(rows: list[dict], weights: dict) -> None:
    """z-scores (population sigma, sums in ascending order), scores, ordinal ranks."""
    feas = [r for r in rows if r["costs"] is not None]
    for o in OBJECTIVES:
        vals = [r["costs"][o] for r in feas]
        if not vals:
            break
        mu = math.fsum(sorted(vals)) / len(vals)
        sigma = math.sqrt(math.fsum(sorted((v - mu) ** 2 for v in vals)) / len(vals))
        for r in feas:
            z = 0.0 if sigma <= 1e-12 * max(1.0, abs(mu)) else (r["costs"][o] - mu) / sigma
            r.setdefault("zscores", {})[o] = z
    for r in feas:
        r["score"] = sum(weights[o] * r["zscores"][o] for o in OBJECTIVES)
    for i, r in enumerate(sorted(feas, key=lambda r: (r["score"], r["index"]))):
        r["rank"] = i + 1


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene", type=Path)
    ap.add_argument("--joints", type=Path, help="pgsel rank --format json --trajectories output")
    ap.add_argument("--json", type=Path, help="write the peer's result as JSON")
    ap.add_argument("--quiet", action="store_true", help="no table")
    args = ap.parse_args(argv)
    text = args.scene.read_text()
    scene = json.loads(text) if args.scene.suffix == ".json" else yaml.safe_load(text)
    ev = Evaluator(scene, args.scene.resolve().parent)
    gripper_max = ev.robot.gripper.get("max_width")
    rows = []
    given = None
    if args.joints:
        given = json.loads(args.joints.read_text())
        assert len(given["grasps"]) == len(ev.grasps), "grasp count differs from pgsel's"
    for i, g in enumerate(ev.grasps):
        row = {"index": i, "id": g["id"], "costs": None, "reason": None, "score": None, "rank": None}
        rows.append(row)
        if given is not None:
            pg = given["grasps"][i]
            assert pg["id"] == g["id"], (pg["id"], g["id"])
            if not pg["feasible"]:
                row["reason"] = {"code": "pgsel_infeasible", "sample": None}
                continue
            q = np.array(pg["trajectory"]["q"], dtype=float)
            costs, reason = ev.costs(g, q, check=False)
        else:
            if gripper_max is not None and g.get("width") is not None and g["width"] > gripper_max:
                row["reason"] = {"code": "gripper_width", "sample": None}
                continue
            q, reason = ev.ik.track(ev.targets(g))
            costs = None
            if reason is None:
                costs, reason = ev.costs(g, q, check=True)
        row["costs"] = costs
        if reason is not None:
            row["reason"] = {"code": reason[0], "sample": reason[1]}
    weights = {o: 1.0 for o in OBJECTIVES}
    weights.update(scene.get("weights") or {})
    rank(rows, weights)
    wall = time.perf_counter() - T_START
    doc = {"scene": str(args.scene), "dt": ev.dt, "samples": len(ev.t), "grasps": rows, "wall_s": wall}
    if args.json:
        args.json.write_text(json.dumps(doc))
    if not args.quiet:
        print(f"{'rank':>4}  {'id':<16} {'status':<20} {'J_C':>11} {'J_T':>11} {'J_S':>11} {'J_M':>11} {'score':>7}")
        for r in sorted(rows, key=lambda r: (r["rank"] is None, r["rank"] or 0, r["index"])):
            c = r["costs"]
            status = "ok" if c else f"{r['reason']['code']} @{r['reason']['sample']}"
            nums = " ".join(f"{c[o]:11.4e}" for o in OBJECTIVES) if c else " ".join(f"{'-':>11}" for _ in OBJECTIVES)
            score = f"{r['score']:+7.3f}" if r["score"] is not None else f"{'-':>7}"
            print(f"{r['rank'] or '-':>4}  {r['id']:<16} {status:<20} {nums} {score}")
        feas = sum(r["costs"] is not None for r in rows)
        print(f"{feas} of {len(rows)} feasible, {len(ev.t)} samples, dt {ev.dt:g}; {wall * 1e3:.0f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
