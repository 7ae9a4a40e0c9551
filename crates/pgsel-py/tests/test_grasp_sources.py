"""Grasp sources from Python: every upstream fixture through ``pgsel.grasps.load`` against
the TCPs computed from the upstream gripper models (tests/data/grasps/upstream, not
pgsel's code); the restricted ``.npz`` reader against numpy's own (trusted) unpickling;
the sampler; and the paper's second experiment on GPD input from the CLI and from
Python, with the GPD file in the world frame and re-expressed in a camera frame."""

from __future__ import annotations

import json
import math
import shutil
import subprocess

import numpy as np
import pytest

import pgsel
from conftest import REPO
from test_cli_pinocchio import pgsel_bin

UP = REPO / "tests/data/grasps/upstream"
EXPECTED = json.loads((UP / "expected.json").read_text())
MUG = REPO / "assets/scenes/mug_line_obstacle.yaml"


def fmt_of(name: str) -> str:
    if name.startswith("gpd"):
        return "gpd"
    if name.startswith("graspnet"):
        return "graspnet"
    return "contact_graspnet"


CASES = []
for _name, _rows in EXPECTED["files"].items():
    for _key in sorted({r.get("segment") for r in _rows}, key=str):
        CASES.append((_name, _key))


@pytest.mark.parametrize("name,segment", CASES)
def test_upstream_fixture(name, segment):
    rows = [r for r in EXPECTED["files"][name] if r.get("segment") == segment]
    tol = EXPECTED["tolerance"][name]
    select = {} if segment in (None, -1) else {"segment": segment}
    g = pgsel.grasps.load(UP / name, format=fmt_of(name), select=select)
    assert len(g) == len(rows)
    stem = name.rsplit(".", 1)[0]
    for i, r in enumerate(rows):
        assert g.rows[i] == r["row"]
        assert g.ids[i] == f"{stem}-{r['row']}"
        t = g.poses[i]
        np.testing.assert_allclose(t[:3, 3], r["fingertip_midpoint"], atol=tol["position_m"])
        np.testing.assert_allclose(t[:3, 2], r["approach"], atol=tol["direction"])
        y, c = t[:3, 1], np.asarray(r["closing"])
        assert min(np.abs(y - c).max(), np.abs(y + c).max()) <= tol["direction"]
        if r["score"] is None:
            assert math.isnan(g.scores[i])
        else:
            assert g.scores[i] == pytest.approx(r["score"], rel=1e-6)


def test_graspnet_object_id_and_top():
    g = pgsel.grasps.load(UP / "graspnet_f64.npy", format="graspnet", select={"object_id": 7})
    assert list(g.rows) == [r["row"] for r in EXPECTED["files"]["graspnet_f64.npy"] if r["object_id"] == 7]
    top = pgsel.grasps.load(UP / "graspnet_f64.npy", format="graspnet", select={"top": 2})
    scores = [r["score"] for r in EXPECTED["files"]["graspnet_f64.npy"]]
    best2 = sorted(sorted(range(len(scores)), key=lambda i: -scores[i])[:2])
    assert list(top.rows) == best2


def test_hand_to_tcp_override_is_applied():
    ident = pgsel.grasps.load(UP / "gpd_hands.txt", format="gpd", hand_to_tcp=np.eye(4))
    dflt = pgsel.grasps.load(UP / "gpd_hands.txt", format="gpd")
    # Identity T_HG: the hand base, 0.06 m behind the fingertips along the approach.
    np.testing.assert_allclose(ident.poses[:, :3, 3] + 0.06 * ident.poses[:, :3, 0], dflt.poses[:, :3, 3], atol=1e-12)


def test_bad_files_name_file_and_row(tmp_path):
    bad = tmp_path / "bad.txt"
    lines = (UP / "gpd_hands.txt").read_text().splitlines()
    lines[2] = lines[2].replace("0.", "x.", 1)
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(pgsel.GraspFileError, match=r"bad\.txt.*row 2 \(line 3\)"):
        pgsel.grasps.load(bad, format="gpd")
    with pytest.raises(pgsel.PgselIOError):
        pgsel.grasps.load(tmp_path / "missing.npy", format="graspnet")
    with pytest.raises(pgsel.ArgumentError):
        pgsel.grasps.load(bad, format="gdp")


def test_read_npz_matches_numpy():
    # The fixture is ours, so numpy's full unpickler may open it as the reference.
    for name in ["contact_graspnet.npz", "contact_graspnet_inference_segments.npz"]:
        got = pgsel.grasps.read_npz(UP / name)
        ref = np.load(UP / name, allow_pickle=True)
        for k in ref.files:
            want = ref[k].item()
            assert {float(x) for x in got[k]} == {float(x) for x in want}
            for key in want:
                np.testing.assert_array_equal(got[k][key], want[key])


def test_sample_reproduces_the_cylinder_scene():
    spec = {
        "shape": {"cylinder": {"radius": 0.035, "height": 0.12}},
        "side": {"heights": [-0.03, -0.015, 0.0, 0.015, 0.03], "angles": [120, 150, 180, 210, 240]},
    }
    s = pgsel.grasps.sample(spec)
    scene = pgsel.Scene.load(REPO / "assets/scenes/cylinder_pick_place.yaml")
    assert s.ids == scene.ids
    ranked = pgsel.rank(scene)
    assert len(s) == 25 == len(ranked.ids)


def cli_json(scene):
    out = subprocess.run([str(pgsel_bin()), "rank", str(scene), "--format", "json"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def to_camera(src, dst, t_w_cam):
    """Re-express a world-frame GPD file in a camera frame, written as GPD writes it."""
    t_cam_w = np.linalg.inv(t_w_cam)
    r, p = t_cam_w[:3, :3], t_cam_w[:3, 3]
    out = []
    for line in src.read_text().splitlines():
        v = [float(x) for x in line.split(",") if x]
        pos, axis, appr, binorm, width = v[0:3], v[3:6], v[6:9], v[9:12], v[12]
        vecs = [r @ pos + p, r @ axis, r @ appr, r @ binorm]
        out.append("".join(f"{x:f}," for vec in vecs for x in vec) + f"{width:f}")
    dst.write_text("\n".join(out) + "\n")


def test_second_experiment_cli_and_python_world_and_camera(tmp_path):
    """The mug scene on GPD input: CLI and Python agree, and the same detections in a
    camera frame (with camera_pose) rank the same."""
    cli = cli_json(MUG)
    py = pgsel.rank(pgsel.Scene.load(MUG))
    assert py.best == cli["best"]
    assert py.ids == [g["id"] for g in cli["grasps"]]
    assert len(py.ids) == 43
    for g in cli["grasps"]:
        assert g["source"]["file"] == "mug_line_obstacle_gpd.txt" and g["source"]["format"] == "gpd"
    assert any(g["reason"] and g["reason"]["code"] == "gripper_width" for g in cli["grasps"])
    roles = [i["role"] for i in cli["inputs"]]
    assert roles == ["scene", "grasps"]

    cam = EXPECTED["T_W_cam"]
    t_w_cam = np.asarray(cam["matrix"])
    to_camera(REPO / "assets/scenes/mug_line_obstacle_gpd.txt", tmp_path / "mug_cam.txt", t_w_cam)
    text = MUG.read_text().replace(
        "grasps_file: {format: gpd, path: mug_line_obstacle_gpd.txt, frame: world}",
        "grasps_file: {format: gpd, path: mug_cam.txt, frame: camera, camera_pose: "
        f"{{position: {cam['position']}, quaternion: {cam['quaternion_xyzw']}}}}}",
    )
    assert "mug_cam.txt" in text
    scene = tmp_path / "mug_camera.yaml"
    scene.write_text(text)
    cli_cam = cli_json(scene)
    py_cam = pgsel.rank(pgsel.Scene.load(scene))
    feasible = lambda d: [g["feasible"] for g in d["grasps"]]  # noqa: E731
    assert feasible(cli_cam) == feasible(cli)
    assert cli_cam["best"] == cli["best"] == py_cam.best
    # Six decimals in another frame move each pose by < 1e-6: the scores barely move.
    for a, b in zip(cli["grasps"], cli_cam["grasps"]):
        if a["score"] is not None:
            assert b["score"] == pytest.approx(a["score"], abs=1e-3)
    shutil.rmtree(tmp_path, ignore_errors=True)
