"""IK branches on a 6-DOF arm, against the closed-form UR inverse kinematics
(ur_analytic.py) as the oracle (issue 16), on the committed scene
``assets/scenes/erd/ur5_table.yaml`` (example-robot-data's UR5 on a table, 10 grasps, no
seed given):

* the branches found at the first sample are analytic solutions, distinct modulo 2*pi,
  and cover every analytic solution (up to ``params.ik.branches``);
* with the default settings every grasp that some analytic branch can execute is found
  feasible (each analytic branch is tried alone, as the scene's only seed, with one
  branch);
* one seed and one branch, from the middle of the joint ranges, folds the arm into the
  table (the problem the branches solve);
* a grasp whose first branch collides and whose second does not is found through the
  second, and reported with the branch kept.
"""

from __future__ import annotations

import copy
import os
from pathlib import Path

import numpy as np
import pytest

import pgsel
from conftest import REPO, pin_reduced
from ur_analytic import same_branch, ur_solutions

SCENE = REPO / "assets/scenes/erd/ur5_table.yaml"


@pytest.fixture(scope="module")
def ur5(pin, erd):
    # The scene names its URDF as package://example-robot-data/...: ROS_PACKAGE_PATH
    # holds the directory that contains example-robot-data, as its README says.
    old = os.environ.get("ROS_PACKAGE_PATH")
    os.environ["ROS_PACKAGE_PATH"] = str(erd.parent)
    try:
        scene = pgsel.Scene.load(SCENE)
    finally:
        if old is None:
            os.environ.pop("ROS_PACKAGE_PATH", None)
        else:
            os.environ["ROS_PACKAGE_PATH"] = old
    _, model = pin_reduced(pin, erd / "robots/ur_description/urdf/ur5_robot.urdf", "tool0", {})
    data = model.createData()
    fid = model.getFrameId("tool0", pin.FrameType.BODY)

    def fk(q):
        pin.framesForwardKinematics(model, data, np.asarray(q, dtype=float))
        return data.oMf[fid].homogeneous.copy()

    return scene, fk, erd


def with_changes(scene: pgsel.Scene, erd: Path, **ik) -> dict:
    d = copy.deepcopy(scene.to_dict())
    d["robot"]["package_dirs"] = {"example-robot-data": str(erd)}
    d.setdefault("params", {}).setdefault("ik", {}).update(ik)
    return d


def ranked(d: dict) -> pgsel.RankResult:
    return pgsel.rank(pgsel.Scene.from_dict(d, base_dir=SCENE.parent))


def first_pose(fk, branches: dict) -> np.ndarray:
    """The flange's pose at the first sample, the same from every branch."""
    poses = [fk(b["q0"]) for b in branches["list"]]
    for p in poses[1:]:
        assert np.abs(p - poses[0]).max() < 1e-9
    return poses[0]


def test_branches_are_the_analytic_solutions_and_cover_them(ur5):
    scene, fk, _ = ur5
    res = pgsel.rank(scene)
    # branches: 0 (auto) is 8 for a 6-joint arm.
    k = scene.to_dict().get("params", {}).get("ik", {}).get("branches", 0) or 8
    assert all(br["tried"] <= k for br in res.branches)
    assert max(br["tried"] for br in res.branches) == 8
    covered_all = 0
    for g, br in enumerate(res.branches):
        assert br["tried"] >= 1, res.ids[g]
        analytic = ur_solutions(first_pose(fk, br))
        assert analytic, res.ids[g]
        q0s = [np.asarray(b["q0"]) for b in br["list"]]
        # Every branch is an analytic solution, and no two are the same modulo 2 pi.
        for i, q in enumerate(q0s):
            assert any(same_branch(q, s) for s in analytic), (res.ids[g], q)
            for p in q0s[:i]:
                assert not same_branch(q, p, tol=1e-3), (res.ids[g], q, p)
        covered = sum(any(same_branch(s, q) for q in q0s) for s in analytic)
        assert covered == min(len(analytic), k), (res.ids[g], covered, len(analytic))
        covered_all += covered == len(analytic)
    assert covered_all == len(res.ids)


def test_default_settings_find_every_grasp_an_analytic_branch_can_execute(ur5):
    scene, fk, erd = ur5
    res = pgsel.rank(scene)
    executable = set()
    for g, br in enumerate(res.branches):
        for s in ur_solutions(first_pose(fk, br)):
            d = with_changes(scene, erd, branches=1)
            d["robot"]["seed"] = [float(x) for x in s]
            alone = ranked(d)
            if alone.feasible[g]:
                executable.add(g)
                break
    found = {g for g in range(len(res.ids)) if res.feasible[g]}
    assert executable, "no grasp of the scene is executable: the scene is broken"
    assert executable <= found, f"missed: {[res.ids[g] for g in executable - found]}"
    # Nothing is found that no analytic branch executes either (each kept branch is one).
    assert found == executable, f"{sorted(found)} vs {sorted(executable)}"
    # The kept branch of each feasible grasp is feasible and best-ranked of its branches.
    for g in found:
        br = res.branches[g]
        kept = br["list"][br["kept"]]
        assert kept["feasible"]
        ranks = [b["candidate_rank"] for b in br["list"] if b["feasible"]]
        assert kept["candidate_rank"] == min(ranks)
        assert res.score[g] == kept["score"]


def in_the_table_at_the_grasp(r, steps: int = 10) -> bool:
    """The first sample's configuration touches the table: `collision` at sample 0 with
    the paths off, `approach_blocked` at the grasp itself (the approach's last row,
    `steps`) with the approach on (docs/method.md#approach-and-retreat: the approach,
    checked first, includes the grasp's own configuration)."""
    if not r or r["obstacle"] != "table":
        return False
    return (r["code"] == "collision" and r["sample"] == 0) or (
        r["code"] == "approach_blocked" and r["sample"] == steps
    )


def test_one_seed_from_mid_range_folds_the_arm_into_the_table(ur5):
    scene, _, erd = ur5
    d = with_changes(scene, erd, branches=1)
    d["robot"]["seed"] = [0.0] * 6
    res = ranked(d)
    hits = [r for r in res.reasons if in_the_table_at_the_grasp(r)]
    assert len(hits) >= 6, res.reasons
    # With the paths off, the same grasps fail the transport's own check at sample 0.
    d["params"]["approach"] = {"distance": 0}
    off = ranked(d)
    assert [in_the_table_at_the_grasp(r) for r in res.reasons] == [
        bool(r) and r["code"] == "collision" and r["sample"] == 0 and r["obstacle"] == "table"
        for r in off.reasons
    ]


def test_only_the_second_branch_is_collision_free(ur5):
    scene, fk, erd = ur5
    res = pgsel.rank(scene)
    g = int(res.best)
    pose = first_pose(fk, res.branches[g])
    kept = np.asarray(res.branches[g]["list"][res.branches[g]["kept"]]["q0"])
    # An analytic branch of the same pose that touches the table at the first sample.
    colliding = None
    for s in ur_solutions(pose):
        if same_branch(s, kept):
            continue
        d = with_changes(scene, erd, branches=1)
        d["robot"]["seed"] = [float(x) for x in s]
        r = ranked(d).reasons[g]
        if in_the_table_at_the_grasp(r):
            colliding = s
            break
    assert colliding is not None
    d = with_changes(scene, erd, branches=1)
    d["robot"]["seed"] = [[float(x) for x in colliding], [float(x) for x in kept]]
    one = ranked(d)
    assert not one.feasible[g] and in_the_table_at_the_grasp(one.reasons[g])
    d = with_changes(scene, erd, branches=2)
    d["robot"]["seed"] = [[float(x) for x in colliding], [float(x) for x in kept]]
    two = ranked(d)
    br = two.branches[g]
    assert two.feasible[g] and br["kept"] == 1 and br["tried"] == 2 and br["feasible"] == 1
    assert in_the_table_at_the_grasp(br["list"][0]["reason"])
    assert br["list"][0]["origin"] == "seed 0" and br["list"][1]["origin"] == "seed 1"
