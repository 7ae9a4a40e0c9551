"""The Python peer (benches/peer/peer.py) computes pgsel's four costs (issue 17).

`pgsel rank SCENE --format json --trajectories` writes every grasp's joint path; the
peer takes those paths instead of its own IK and recomputes the four raw costs of every
grasp pgsel found feasible with Pinocchio (RNEA with the object appended to the TCP
body, CRBA, frame Jacobians) and coal (convex hulls of the meshes, primitives for the
bundled Panda and the obstacles, `pin.computeDistances`), from the scene file alone: its
own YAML reading, resampling, grasp import (GPD for scene (b)) and robot model. They
must agree to 1e-6 relative on every grasp of every scene: the bundled three and the
example-robot-data Panda door and pick-and-place with meshes (`PGSEL_ERD_DIR`).

This is what makes the peer's timings (benches/peer/compare.py) a fair comparison: it
computes the same numbers. The costs of pgsel's own paths are checked against Pinocchio
more tightly in test_cli_pinocchio.py; here the point is the peer's whole pipeline,
collision field included.
"""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

from conftest import REPO, REQUIRE, erd_dir
from test_rank import run_cli

REL = 1e-6
OBJECTIVES = ("collision", "torque", "safety", "manipulability")
BUNDLED = ["cylinder_pick_place.yaml", "mug_line_obstacle.yaml", "sliding_door.yaml"]
ERD = ["erd/panda_door.yaml", "erd/panda_pick_place.yaml"]


def _peer():
    for name in ("pinocchio", "coal", "yaml"):
        try:
            __import__(name)
        except ImportError:
            if REQUIRE:
                raise
            pytest.skip(f"{name} is not installed (the peer needs it)")
    spec = importlib.util.spec_from_file_location("pgsel_peer", REPO / "benches/peer/peer.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules["pgsel_peer"] = mod
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def peer():
    return _peer()


@pytest.fixture(params=BUNDLED + ERD)
def scene(request, monkeypatch) -> Path:
    if request.param.startswith("erd/"):
        d = erd_dir()
        if d is None:
            if REQUIRE:
                raise RuntimeError("example-robot-data not found (set PGSEL_ERD_DIR)")
            pytest.skip("example-robot-data is not installed")
        # package://example-robot-data/... for pgsel and for Pinocchio
        monkeypatch.setenv("ROS_PACKAGE_PATH", str(d.parent))
    return REPO / "assets/scenes" / request.param


def test_peer_costs_match_pgsel(peer, scene, tmp_path):
    res = run_cli(scene, "--trajectories")
    joints = tmp_path / "pgsel.json"
    joints.write_text(json.dumps(res))
    out = tmp_path / "peer.json"
    assert peer.main([str(scene), "--joints", str(joints), "--json", str(out), "--quiet"]) == 0
    got = json.loads(out.read_text())["grasps"]
    assert len(got) == len(res["grasps"])
    feasible = [g for g in res["grasps"] if g["feasible"]]
    assert len(feasible) >= 5, f"{scene.name}: only {len(feasible)} feasible grasps to compare"
    worst = 0.0
    for mine, theirs in zip(got, res["grasps"]):
        assert mine["id"] == theirs["id"]
        if not theirs["feasible"]:
            continue
        assert mine["costs"] is not None, f"{theirs['id']}: peer gave {mine['reason']}"
        for o in OBJECTIVES:
            a, b = mine["costs"][o], theirs["costs"][o]
            rel = abs(a - b) / max(abs(a), abs(b), 1e-300)
            worst = max(worst, rel)
            assert rel <= REL, f"{scene.name} {theirs['id']} {o}: peer {a!r}, pgsel {b!r} (rel {rel:.2e})"
    # the same ranking follows from the same costs
    for mine, theirs in zip(got, res["grasps"]):
        assert mine["rank"] == theirs["rank"], f"{theirs['id']}: rank {mine['rank']} != {theirs['rank']}"
    print(f"{scene.name}: {len(feasible)} grasps, worst relative difference {worst:.1e}")


def test_peer_refuses_what_it_does_not_do(peer, tmp_path):
    """A scene feature the peer does not implement is refused, never silently ignored."""
    text = (REPO / "assets/scenes/erd/ur5_table.yaml").read_text()
    p = tmp_path / "ur5.yaml"
    p.write_text(text)
    with pytest.raises(SystemExit, match="grasps_sample"):
        peer.main([str(p), "--quiet"])
