"""Closed-form inverse kinematics of the Universal Robots UR3 / UR5 / UR10 (CB series), a
test oracle written independently of pgsel and of any IK library.

It is meant to check that a numerical IK finds *every* IK branch at a pose: for a generic
pose the arm has up to 8 solutions (2 shoulder x 2 wrist x 2 elbow), each unique modulo
2*pi per joint, and ``expand_in_limits`` turns one of them into every 2*pi copy within the
joint limits (the example-robot-data URDFs allow +-2*pi on all joints but the elbow).

Robots and frames
-----------------
The models are example-robot-data's ``robots/ur_description/urdf/ur{3,5,10}_robot.urdf``
(the ROS-Industrial ``ur_description``), TCP ``tool0``. Their root link is ``world``,
joined to ``base_link`` by the fixed ``world_joint`` with the identity placement, so the
pose is the same in ``world`` and in ``base_link`` (and in Pinocchio's ``universe``).

DH parameters
-------------
Universal Robots' published (standard, distal) Denavit-Hartenberg parameters of the CB3
arms ("DH parameters for calculations of kinematics and dynamics", universal-robots.com),
``A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``, ``alpha = (pi/2, 0, 0, pi/2, -pi/2, 0)``,
``a1 = a4 = a5 = a6 = 0``, ``d2 = d3 = 0``; in metres:

======  ========  ========  ========  ========  =======  ======
model   d1        a2        a3        d4        d5       d6
======  ========  ========  ========  ========  =======  ======
UR3     0.1519    -0.24365  -0.21325  0.11235   0.08535  0.0819
UR5     0.089159  -0.425    -0.39225  0.10915   0.09465  0.0823
UR10    0.1273    -0.612    -0.5723   0.163941  0.1157   0.0922
======  ========  ========  ========  ========  =======  ======

(e-series arms have other numbers; example-robot-data's URDFs are the CB ones.)

Mapping from the URDF to the DH chain
-------------------------------------
The URDF's link frames are not the DH frames (e.g. ``shoulder_lift_joint`` sits at
``y = 0.13585`` with ``rpy = (0, pi/2, 0)``, ``elbow_joint`` at ``y = -0.1197``, and d4 is
only the sum 0.13585 - 0.1197 + 0.093 of three URDF offsets), but the chain as a whole is
the DH chain up to one fixed rotation at the base:

    T_base_link_tool0(q) = Rz(pi) . T_06^DH(q),

with the URDF joint values equal to the DH joint angles (no offsets, no sign flips) and
``tool0`` equal to the DH flange frame 6 (identity after). ``Rz(pi)`` is the URDF's own
``base_link -> base`` joint (``rpy = (0, 0, -pi)``): the DH base frame is the ``base`` link
(the controller's base frame). This was checked numerically against Pinocchio's forward
kinematics of the three URDFs (see ``test_ur_analytic.py``): they agree to about 1e-11,
the residual being the URDF's rounded angles (``1.57079632679`` is pi/2 - 5e-12).

Derivation (all angles then wrapped into (-pi, pi])
---------------------------------------------------
Let ``T = Rz(pi)^-1 . T_base_link_tool0`` (the target in the DH base frame), ``p`` its
origin and ``z6`` its z axis. Frame 1's z axis (the common axis direction of joints 2, 3
and 4) is ``z1 = (sin t1, -cos t1, 0)`` in the base frame.

* Shoulder, t1 (2 branches). The origin of frame 5, ``p5 = p - d6 z6``, lies at height
  ``d4`` along ``z1`` (joints 2-4 move in the plane z1 = 0 of frame 1, and the d4 offset is
  the only one along z1 before frame 5): ``p5x sin t1 - p5y cos t1 = d4``, i.e. with
  ``p5x, p5y = r cos(phi), r sin(phi)``: ``sin(t1 - phi) = d4 / r``, so
  ``t1 = phi + asin(d4/r)`` or ``phi + pi - asin(d4/r)``. ``r < d4``: unreachable (no solution).
* Wrist 2, t5 (2 branches). With ``R16 = (A1^-1 T)`` rotation, joints 2-4 being parallel,
  ``R16 = Rz(t234) . Rx(pi/2) Rz(t5) Rx(-pi/2) . Rz(t6) = Rz(t234) Ry(-t5) Rz(t6)``
  (a z-y-z Euler decomposition), whose third row is ``(s5 c6, -s5 s6, c5)``:
  ``t5 = +-atan2(hypot(R16[2,0], R16[2,1]), R16[2,2])`` (``c5 = z6 . z1``).
* Wrist 3, t6: ``t6 = atan2(-R16[2,1] / s5, R16[2,0] / s5)``.
* Sum t234 = t2 + t3 + t4 from the third column ``(-s5 c234, -s5 s234, c5)``:
  ``t234 = atan2(-R16[1,2] / s5, -R16[0,2] / s5)``.
* Elbow, t3 (2 branches), and t2: the origin of frame 4 in frame 1 is
  ``p14 = (a2 c2 + a3 c23, a2 s2 + a3 s23, d4)`` and also
  ``p16 - d5 (s234, -c234, 0) - d6 z6`` (z4 = (s234, -c234, 0) in frame 1); a planar 2R
  arm: ``c3 = (x^2 + y^2 - a2^2 - a3^2) / (2 a2 a3)``, ``t3 = +-acos(c3)``,
  ``t2 = atan2(y, x) - atan2(a3 s3, a2 + a3 c3)``, and ``t4 = t234 - t2 - t3``.
  ``|c3| > 1``: this (shoulder, wrist) branch cannot reach (no solution from it).

So a generic pose has 0, 2, 4, 6 or 8 solutions: each of the 4 (shoulder, wrist) branches
gives its planar 2R arm a different target, which may be out of reach even when the pose
is reachable, so "8 for a generic pose" holds only away from the workspace's boundary
(for uniformly random configurations within the ERD limits, about 3 poses in 4 have 8).
At a degenerate pose coinciding solutions are returned once, so odd counts occur.

Degenerate cases
----------------
* Wrist singularity (``|sin t5| < wrist_tol``, z6 parallel to the joint 2-4 axis): t6 and
  t234 are only determined together (one-parameter family of solutions). Those branches
  are **skipped**, with a ``RuntimeWarning`` ("wrist singularity"); the other branches of
  the pose are still returned.
* Shoulder singularity (``r = d4``: the two shoulder branches coincide) and the elbow's
  (``|c3| = 1``, arm stretched or folded: the two elbow branches coincide): the argument of
  asin / acos is clamped when it exceeds 1 by at most ``edge_tol`` and the coinciding
  solutions are returned once (duplicates modulo 2*pi are removed).
* Further than ``edge_tol`` outside: unreachable, no solution from that branch.
* Both tolerances default to 1e-9: a pose computed from the URDF (whose rounded angles put
  it about 1e-11 off the ideal DH chain) at an exact singularity must still be recognised
  as one (at q5 = 0 the computed ``|sin t5|`` is about 1e-11).
Near (not at) a singularity the solutions lose accuracy as usual (t6 and t234 are
divided by ``s5``; t1 and t3 by the derivative of asin / acos).
"""

from __future__ import annotations

import itertools
import math
import warnings

import numpy as np

TWO_PI = 2.0 * math.pi

#: Universal Robots' published DH parameters (CB3), metres: d1, a2, a3, d4, d5, d6.
DH = {
    "ur3": (0.1519, -0.24365, -0.21325, 0.11235, 0.08535, 0.0819),
    "ur5": (0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823),
    "ur10": (0.1273, -0.612, -0.5723, 0.163941, 0.1157, 0.0922),
}

#: example-robot-data's URDF (relative to the directory package://example-robot-data/ names).
URDF = {
    "ur3": "robots/ur_description/urdf/ur3_robot.urdf",
    "ur5": "robots/ur_description/urdf/ur5_robot.urdf",
    "ur10": "robots/ur_description/urdf/ur10_robot.urdf",
}

_ALPHA = (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0)

#: T_base_link_base: the URDF root frame from the DH base frame, Rz(pi).
T_URDF_DH = np.diag([-1.0, -1.0, 1.0, 1.0])


def wrap(x):
    """Angle(s) into (-pi, pi]."""
    return math.pi - np.mod(math.pi - np.asarray(x, dtype=float), TWO_PI)


def _dh(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def _params(model: str):
    try:
        return DH[model.lower()]
    except KeyError:
        raise ValueError(f"unknown model {model!r}; one of {sorted(DH)}") from None


def ur_fk(q, model: str = "ur5") -> np.ndarray:
    """T_base_link_tool0(q) from the DH chain and the mapping above (4x4)."""
    d1, a2, a3, d4, d5, d6 = _params(model)
    d = (d1, 0.0, 0.0, d4, d5, d6)
    a = (0.0, a2, a3, 0.0, 0.0, 0.0)
    t = T_URDF_DH.copy()
    for i in range(6):
        t = t @ _dh(float(q[i]), d[i], a[i], _ALPHA[i])
    return t


def _clamped(x: float, edge_tol: float):
    """x clamped into [-1, 1] if within edge_tol of it, else None."""
    if x > 1.0:
        return 1.0 if x <= 1.0 + edge_tol else None
    if x < -1.0:
        return -1.0 if x >= -1.0 - edge_tol else None
    return x


def ur_solutions(
    T_base_tool0: np.ndarray,
    model: str = "ur5",
    *,
    wrist_tol: float = 1e-9,
    edge_tol: float = 1e-9,
) -> list[np.ndarray]:
    """Every real IK solution of ``model`` at the pose of ``tool0`` in the URDF root frame
    (``world`` = ``base_link``), each 6 angles in (-pi, pi], distinct modulo 2*pi; at most
    8, in the order (shoulder, wrist, elbow) branch. See the module docstring."""
    d1, a2, a3, d4, d5, d6 = _params(model)
    t = np.asarray(T_base_tool0, dtype=float)
    if t.shape != (4, 4):
        raise ValueError(f"pose must be 4x4, got {t.shape}")
    t = T_URDF_DH.T @ t  # Rz(pi)^-1: the target in the DH base frame
    p, z6 = t[:3, 3], t[:3, 2]

    p5 = p - d6 * z6
    r = math.hypot(p5[0], p5[1])
    if r == 0.0:
        return []
    s = _clamped(d4 / r, edge_tol)
    if s is None:
        return []
    phi = math.atan2(p5[1], p5[0])
    shoulders = [phi + math.asin(s), phi + math.pi - math.asin(s)]

    out: list[np.ndarray] = []
    singular = False
    for t1 in shoulders:
        a1 = _dh(t1, d1, 0.0, _ALPHA[0])
        t16 = np.linalg.solve(a1, t)  # A1^-1 T
        r16, p16 = t16[:3, :3], t16[:3, 3]
        s5_abs = math.hypot(r16[2, 0], r16[2, 1])
        for sign in (1.0, -1.0):
            s5 = sign * s5_abs
            if abs(s5) < wrist_tol:
                singular = True
                continue
            t5 = math.atan2(s5, r16[2, 2])
            t6 = math.atan2(-r16[2, 1] / s5, r16[2, 0] / s5)
            t234 = math.atan2(-r16[1, 2] / s5, -r16[0, 2] / s5)
            p14 = p16 - d5 * np.array([math.sin(t234), -math.cos(t234), 0.0]) - d6 * r16[:, 2]
            x, y = p14[0], p14[1]
            c3 = _clamped((x * x + y * y - a2 * a2 - a3 * a3) / (2.0 * a2 * a3), edge_tol)
            if c3 is None:
                continue
            for t3 in (math.acos(c3), -math.acos(c3)):
                t2 = math.atan2(y, x) - math.atan2(a3 * math.sin(t3), a2 + a3 * math.cos(t3))
                t4 = t234 - t2 - t3
                q = wrap([t1, t2, t3, t4, t5, t6])
                if not any(same_branch(q, o, 1e-9) for o in out):
                    out.append(q)
    if singular:
        warnings.warn(
            "wrist singularity (sin q5 = 0): q6 and q2+q3+q4 are not determined separately; "
            "those branches are skipped",
            RuntimeWarning,
            stacklevel=2,
        )
    return out


def expand_in_limits(q, lower, upper) -> list[np.ndarray]:
    """Every ``q + 2*pi*k`` (k integer per joint) with ``lower <= . <= upper`` on every joint
    (inclusive, no tolerance). Empty if some joint has no copy within its limits."""
    q = np.asarray(q, dtype=float)
    lower = np.broadcast_to(np.asarray(lower, dtype=float), q.shape)
    upper = np.broadcast_to(np.asarray(upper, dtype=float), q.shape)
    per_joint = []
    for qi, lo, hi in zip(q, lower, upper):
        k0 = math.ceil((lo - qi) / TWO_PI) - 1  # one below, then filter exactly
        k1 = math.floor((hi - qi) / TWO_PI) + 1
        vals = [qi + TWO_PI * k for k in range(k0, k1 + 1) if lo <= qi + TWO_PI * k <= hi]
        if not vals:
            return []
        per_joint.append(vals)
    return [np.array(c) for c in itertools.product(*per_joint)]


def same_branch(a, b, tol: float = 1e-6) -> bool:
    """True if ``a`` and ``b`` are equal modulo 2*pi on every joint, within ``tol`` (rad)."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    d = np.abs(np.mod(d + math.pi, TWO_PI) - math.pi)
    return bool(np.all(d <= tol))
