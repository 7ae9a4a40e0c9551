"""Shared fixtures: the robots under test and their Pinocchio twins (the reference).

Pinocchio builds every robot from the same URDF and is reduced to the chain from the
root to the TCP with ``pin.buildReducedModel``, every other joint locked as pgsel locks
it (docs/method.md#robot-model): at the given value, a mimic follower at
``multiplier * leader + offset``, any other at 0 clamped into its limits.

example-robot-data is found through ``EXAMPLE_ROBOT_DATA_DIR`` or ``PGSEL_ERD_DIR``, its
Python module (versions < 6), or the installed distribution's files (version 6 ships the
robots only). Without Pinocchio (or example-robot-data) the cross-checks are skipped, unless
``PGSEL_REQUIRE_REFERENCES=1`` (as ``scripts/test`` sets), which turns a missing
reference into a failure.
"""

from __future__ import annotations

import importlib.metadata as md
import os
import sys
import threading
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

import pgsel

REPO = Path(__file__).resolve().parents[3]
BUNDLED_PANDA = REPO / "assets/robots/panda/panda.urdf"
ERD_PANDA = "robots/panda_description/urdf/panda.urdf"
ERD_UR5 = "robots/ur_description/urdf/ur5_robot.urdf"
REQUIRE = os.environ.get("PGSEL_REQUIRE_REFERENCES") == "1"

REL = 1e-9
ABS = 1e-12


def assert_close(got, want, what: str = "") -> None:
    """Elementwise ``|got - want| <= 1e-9 max(|got|, |want|) + 1e-12`` (as the Rust
    fixture tests)."""
    got = np.asarray(got, dtype=float)
    want = np.asarray(want, dtype=float)
    assert got.shape == want.shape, f"{what}: shape {got.shape} != {want.shape}"
    tol = REL * np.maximum(np.abs(got), np.abs(want)) + ABS
    bad = np.abs(got - want) > tol
    if bad.any():
        i = np.unravel_index(np.argmax(np.abs(got - want) - tol), got.shape)
        raise AssertionError(f"{what}: at {i}: pgsel {got[i]!r}, Pinocchio {want[i]!r}")


def _reference(name: str):
    try:
        return __import__(name)
    except ImportError:
        if REQUIRE:
            raise
        pytest.skip(f"{name} is not installed (the independent reference)")


@pytest.fixture(scope="session")
def pin():
    return _reference("pinocchio")


def erd_dir() -> Path | None:
    """The directory that ``package://example-robot-data/`` resolves to (holds robots/)."""
    env = os.environ.get("EXAMPLE_ROBOT_DATA_DIR")
    if env:
        return Path(env).resolve()
    env = os.environ.get("PGSEL_ERD_DIR")  # scripts/test: that directory or its robots/
    if env:
        for cand in (Path(env), Path(env).parent):
            if (cand / ERD_PANDA).is_file():
                return cand.resolve()
    try:  # example-robot-data < 6 has a Python module
        import example_robot_data  # type: ignore

        p = Path(example_robot_data.getModelPath("panda_description/urdf/panda.urdf"))
        for cand in (p, p.parent, p / "example-robot-data"):
            if (cand / ERD_PANDA).is_file():
                return cand.resolve()
    except Exception:
        pass
    try:
        dist = md.distribution("example-robot-data")
    except md.PackageNotFoundError:
        return None
    cand = Path(dist.locate_file("cmeel.prefix/share/example-robot-data"))
    if (cand / ERD_PANDA).is_file():
        return cand.resolve()
    for f in dist.files or []:
        if str(f).endswith(ERD_PANDA):
            return Path(dist.locate_file(f)).parents[len(Path(ERD_PANDA).parts) - 1].resolve()
    return None


@pytest.fixture(scope="session")
def erd() -> Path:
    d = erd_dir()
    if d is None:
        if REQUIRE:
            raise RuntimeError("example-robot-data not found (set EXAMPLE_ROBOT_DATA_DIR)")
        pytest.skip("example-robot-data is not installed")
    return d


def _mimics(urdf: Path) -> dict:
    out = {}
    for j in ET.parse(urdf).getroot().iter("joint"):
        m = j.find("mimic")
        if m is not None:
            out[j.get("name")] = (m.get("joint"), float(m.get("multiplier", 1.0)), float(m.get("offset", 0.0)))
    return out


def pin_reduced(pin, urdf: Path, tcp: str, locked: dict):
    """Pinocchio's model of the chain root -> tcp, others locked as pgsel locks them."""
    full = pin.buildModelFromUrdf(str(urdf))
    chain = set()
    j = full.frames[full.getFrameId(tcp)].parentJoint
    while j != 0:
        chain.add(j)
        j = full.parents[j]
    mimics = _mimics(urdf)
    q_ref = pin.neutral(full)

    def value_of(name: str) -> float:
        jid = full.getJointId(name)
        lo = full.lowerPositionLimit[full.idx_qs[jid]]
        hi = full.upperPositionLimit[full.idx_qs[jid]]
        if name in locked:
            return float(locked[name])
        if name in mimics and mimics[name][0] in locked:
            leader, mult, off = mimics[name]
            return mult * value_of(leader) + off
        return float(min(max(0.0, lo), hi))

    lock_ids = []
    for jid in range(1, full.njoints):
        if jid in chain:
            continue
        q_ref[full.idx_qs[jid]] = value_of(full.names[jid])
        lock_ids.append(jid)
    return full, pin.buildReducedModel(full, lock_ids, q_ref)


@dataclass
class Case:
    """One robot under test: pgsel's and Pinocchio's."""

    name: str
    robot: pgsel.Robot
    model: object  # pin.Model
    tcp: str
    urdf: Path
    locked: dict
    package_dirs: dict | None = None


def _case(pin, name, urdf: Path, tcp: str, locked: dict, package_dirs=None) -> Case:
    robot = pgsel.Robot.from_urdf(urdf, tcp=tcp, locked=locked, package_dirs=package_dirs)
    _, model = pin_reduced(pin, urdf, tcp, locked)
    return Case(name, robot, model, tcp, urdf, locked, package_dirs)


@pytest.fixture(scope="session")
def bundled_panda(pin) -> Case:
    return _case(pin, "bundled_panda", BUNDLED_PANDA, "panda_hand_tcp", {"panda_finger_joint1": 0.02})


@pytest.fixture(scope="session")
def erd_panda(pin, erd) -> Case:
    return _case(
        pin, "erd_panda", erd / ERD_PANDA, "panda_hand_tcp", {"panda_finger_joint1": 0.02},
        {"example-robot-data": erd},
    )


@pytest.fixture(scope="session")
def erd_ur5(pin, erd) -> Case:
    return _case(pin, "erd_ur5", erd / ERD_UR5, "tool0", {}, {"example-robot-data": erd})


@pytest.fixture(params=["bundled_panda", "erd_panda", "erd_ur5"])
def case(request) -> Case:
    return request.getfixturevalue(request.param)


def random_states(model, n: int, seed: int):
    """``n`` random (q, qd, qdd) within the limits of a pin model."""
    rng = np.random.default_rng(seed)
    lo = np.maximum(model.lowerPositionLimit, -np.pi)
    hi = np.minimum(model.upperPositionLimit, np.pi)
    for _ in range(n):
        yield rng.uniform(lo, hi), rng.uniform(-2, 2, model.nv), rng.uniform(-2, 2, model.nv)


def random_rotation(rng) -> np.ndarray:
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def ik_available() -> bool:
    """True once inverse kinematics (issue 3) is in the core; until then the IK and
    ranking tests skip (the binding itself is tested by the bad-input tests)."""
    r = pgsel.Robot.panda()
    q = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    try:
        r.ik(r.fk(q), seed=q)
    except pgsel.InternalError as e:
        if "not yet implemented" in str(e):
            return False
        raise
    return True


needs_ik = pytest.mark.skipif(not ik_available(), reason="inverse kinematics (issue 3) is not in the core yet")


def count_while(call) -> int:
    """How far a pure-Python counter thread gets while ``call()`` runs in this thread.

    The switch interval is set so long that this thread is never preempted: the counter
    can only advance while ``call`` has released the GIL (a call that holds it gives
    exactly 0). The counter yields (``time.sleep(0)``) so that this thread gets the GIL
    back as soon as it asks."""
    import time

    state = {"n": 0, "stop": False}

    def counter():
        while not state["stop"]:
            state["n"] += 1
            if state["n"] % 64 == 0:
                time.sleep(0)

    old = sys.getswitchinterval()
    t = threading.Thread(target=counter, daemon=True)
    t.start()
    try:
        sys.setswitchinterval(100.0)
        before = state["n"]
        call()
        after = state["n"]
    finally:
        sys.setswitchinterval(old)
        state["stop"] = True
        t.join()
    return after - before
