"""Pose sensitivity (docs/method.md#pose-sensitivity): the Python result is the CLI's
document; each perturbed copy is the grasp pose T_CG · ΔT, with ΔT rebuilt here from the
reported offset by Rodrigues' formula, and ranking a scene that lists those poses gives
the copies' costs; bad settings are refused with the field named."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml

import pgsel
from test_rank import cli

REPO = Path(__file__).resolve().parents[3]
SCENE_A = REPO / "assets/scenes/cylinder_pick_place.yaml"


def run(*args: str) -> subprocess.CompletedProcess:
    exe = cli()
    if exe is None:
        pytest.skip("the pgsel CLI binary was not found")
    return subprocess.run([exe, *args], capture_output=True, text=True)


def rank_json(scene: Path, *args: str) -> dict:
    out = run("rank", str(scene), "--format", "json", *args)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def test_python_matches_the_cli():
    scene = pgsel.Scene.load(SCENE_A)
    assert pgsel.rank(scene).pose_sensitivity is None
    got = pgsel.rank(scene, pose_sensitivity=True).pose_sensitivity
    want = rank_json(SCENE_A, "--pose-sensitivity")["pose_sensitivity"]
    assert got == want
    assert [g["rank"] for g in got["grasps"]] == [1, 2, 3]
    assert len(got["offsets"]) == got["copies"] == 32
    for g in got["grasps"]:
        assert len(g["copies"]) == 32
        assert g["feasible"] == sum(c["feasible"] for c in g["copies"])
        assert g["feasible_share"] == g["feasible"] / 32


def rotation(q) -> np.ndarray:
    """The rotation of a unit quaternion [x, y, z, w]."""
    x, y, z, w = np.asarray(q, float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def rodrigues(r) -> np.ndarray:
    r = np.asarray(r, float)
    th = np.linalg.norm(r)
    if th == 0.0:
        return np.eye(3)
    k = r / th
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K


def quaternion(R: np.ndarray) -> list[float]:
    """[x, y, z, w] of a rotation matrix (Shepperd's method)."""
    t = np.trace(R)
    if t > 0:
        s = 2 * np.sqrt(1 + t)
        return [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, s / 4]
    i = int(np.argmax(np.diag(R)))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2 * np.sqrt(1 + R[i, i] - R[j, j] - R[k, k])
    q = [0.0, 0.0, 0.0, 0.0]
    q[i] = s / 4
    q[j] = (R[j, i] + R[i, j]) / s
    q[k] = (R[k, i] + R[i, k]) / s
    q[3] = (R[k, j] - R[j, k]) / s
    return q


def test_copies_are_the_perturbed_poses(tmp_path):
    doc = yaml.safe_load(SCENE_A.read_text())
    doc["params"] = {"pose_sensitivity": {"enabled": True, "grasps": 2, "copies": 8}}
    scene = tmp_path / "scene.yaml"
    scene.write_text(yaml.safe_dump(doc))
    report = rank_json(scene)
    p = report["pose_sensitivity"]
    assert (p["position"], p["angle"], p["distribution"]) == (0.005, 5.0, "uniform_box")
    for o in p["offsets"]:
        assert np.all(np.abs(o["translation"]) <= 0.005)
        assert np.all(np.abs(o["rotation"]) <= np.radians(5.0))
    by_id = {g["id"]: g for g in doc["grasps"]}
    for g in p["grasps"]:
        listed = by_id[g["id"]]
        R, t = rotation(listed["quaternion"]), np.asarray(listed["position"], float)
        copies = []
        for i, o in enumerate(p["offsets"]):
            dR, dt = rodrigues(o["rotation"]), np.asarray(o["translation"], float)
            copies.append(
                {
                    "id": f"copy{i}",
                    "position": (t + R @ dt).tolist(),
                    "quaternion": [float(x) for x in quaternion(R @ dR)],
                }
            )
        alone = dict(doc, grasps=copies)
        alone.pop("params")
        path = tmp_path / f"{g['id']}.yaml"
        path.write_text(yaml.safe_dump(alone))
        ranked = rank_json(path)["grasps"]
        for c, r in zip(g["copies"], ranked):
            assert c["feasible"] == r["feasible"], (g["id"], r["id"], r["reason"])
            if not c["feasible"]:
                assert c["reason"] == r["reason"]["code"]
                continue
            for k, v in c["costs"].items():
                # The poses agree to roundoff; the IK solves them to its tolerance.
                assert v == pytest.approx(r["costs"][k], rel=1e-6, abs=1e-9), (g["id"], r["id"], k)


@pytest.mark.parametrize(
    "setting, field",
    [
        ({"angle": 200}, "params.pose_sensitivity.angle"),
        ({"position": -0.001}, "params.pose_sensitivity.position"),
        ({"copies": 10_001}, "params.pose_sensitivity.copies"),
        ({"copies": "many"}, "params.pose_sensitivity.copies"),
        ({"spread": 1}, "params.pose_sensitivity"),
    ],
)
def test_bad_settings_name_the_field(tmp_path, setting, field):
    doc = yaml.safe_load(SCENE_A.read_text())
    doc["params"] = {"pose_sensitivity": setting}
    scene = tmp_path / "scene.yaml"
    scene.write_text(yaml.safe_dump(doc))
    out = run("rank", str(scene))
    assert out.returncode == 2, out.stderr
    assert field in out.stderr, out.stderr
    assert "Traceback" not in out.stderr and "panicked" not in out.stderr
