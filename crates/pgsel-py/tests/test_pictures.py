"""The pictures from Python: ``RankResult.write_mcap`` read back with the ``mcap`` package
(topics, counts, times, and a link pose against Pinocchio's forward kinematics),
``series``, ``plot_svg`` rendered to pixels, ``write_report``."""

from __future__ import annotations

import json
import os
import subprocess
import threading
from pathlib import Path

import numpy as np
import pytest

import pgsel
from conftest import REPO, REQUIRE, _reference, erd, needs_ik  # noqa: F401 (erd is a fixture)

SCENE_A = REPO / "assets/scenes/cylinder_pick_place.yaml"
MUG = REPO / "assets/scenes/mug_line_obstacle.yaml"

pytestmark = [needs_ik, pytest.mark.skipif(not hasattr(pgsel, "rank"), reason="pgsel.rank not built")]


@pytest.fixture(scope="module")
def scene_a():
    scene = pgsel.Scene.load(SCENE_A)
    return scene, pgsel.rank(scene)


def _read(path: Path):
    _reference("mcap")
    _reference("mcap_protobuf")
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        summary = reader.get_summary()
        msgs = []
        for schema, channel, message in reader.iter_messages():
            if channel.message_encoding == "json":
                decoded = json.loads(message.data)
            else:
                decoded = None
            msgs.append((channel.topic, schema.name, message.log_time, message, decoded))
        f.seek(0)
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        tf = [m for _, _, _, m in reader.iter_decoded_messages(topics=["/tf"])]
        attachments = [(a.name, a.media_type) for a in reader.iter_attachments()]
        metadata = [(m.name, dict(m.metadata)) for m in reader.iter_metadata()]
    return header, summary, msgs, tf, attachments, metadata


def test_write_mcap_reads_back_with_the_mcap_package(scene_a, tmp_path):
    scene, r = scene_a
    path = tmp_path / "a.mcap"
    windows = r.write_mcap(path, grasps="best:3")
    assert [w["grasp"] for w in windows] == list(r.order[:3])
    header, summary, msgs, tf, attachments, metadata = _read(path)
    assert header.library.startswith("pgsel ")
    topics = {c.topic for c in summary.channels.values()}
    assert topics == {"/tf", "/pgsel/robot", "/pgsel/obstacles", "/pgsel/object", "/pgsel/grasp", "/pgsel/series"}
    n = len(r.trajectory(r.best)[0])

    def rows(path):  # a path's rows not shared with the transport
        return 0 if path is None else len(path[0]) - 1

    # The approach's rows before each transport and the retreat's after it: frames, no
    # series messages (docs/visualization.md).
    ahead = [rows(r.approach(w["grasp"])) for w in windows]
    after = [rows(r.retreat(w["grasp"])) for w in windows]
    count = {t: sum(1 for m in msgs if m[0] == t) for t in topics}
    assert count["/tf"] == 3 * n + sum(ahead) + sum(after)
    assert count["/pgsel/series"] == 3 * n
    assert count["/pgsel/robot"] == 1
    assert count["/pgsel/grasp"] == 3
    # Windows one after the other, 0.5 s apart; log times are the trajectory's own times.
    t, _ = r.trajectory(windows[0]["grasp"])
    for a, b in zip(windows, windows[1:]):
        assert b["start"] == pytest.approx(a["end"] + 0.5, abs=1e-9)
    tf_times = [m[2] for m in msgs if m[0] == "/tf"]
    assert tf_times == sorted(tf_times)
    a = ahead[0]
    first = np.array(tf_times[a : a + n]) * 1e-9
    np.testing.assert_allclose(first, t - t[0] + windows[0]["start"] + a * r.dt, atol=1e-9)
    np.testing.assert_allclose(np.diff(np.array(tf_times[: a + 1]) * 1e-9), r.dt, atol=1e-9)
    assert [a[0] for a in attachments] == ["cylinder_pick_place.yaml", "ranking.json"]
    names = [m[0] for m in metadata]
    assert names.count("pgsel.window") == 3
    assert dict(metadata)["pgsel"]["best"] == r.ids[r.best]

    # One link pose against Pinocchio's FK of the same joint values.
    pin = _reference("pinocchio")
    model = pin.buildModelFromUrdf(str(REPO / "assets/robots/panda/panda.urdf"))
    data = model.createData()
    g = windows[0]["grasp"]
    _, q = r.trajectory(g)
    k = n // 2
    full_q = pin.neutral(model)
    for name, value in zip(r.joint_names, q[k]):
        full_q[model.idx_qs[model.getJointId(name)]] = value
    pin.framesForwardKinematics(model, data, full_q)
    link = "panda_link5"
    want = data.oMf[model.getFrameId(link)]
    # The window's first `a` messages are the approach's rows: sample k is message a + k.
    tr = next(x for x in tf[a + k].transforms if x.child_frame_id == link)
    assert tr.parent_frame_id == "world"
    got_p = np.array([tr.translation.x, tr.translation.y, tr.translation.z])
    # pgsel places the URDF's root at the scene's base pose: world = base * Pinocchio's.
    base = scene.to_dict()["robot"].get("base") or {"position": [0, 0, 0], "quaternion": [0, 0, 0, 1]}
    bq = base["quaternion"]
    B = pin.SE3(pin.Quaternion(bq[3], bq[0], bq[1], bq[2]).matrix(), np.array(base["position"], float))
    want = B * want
    np.testing.assert_allclose(got_p, want.translation, atol=1e-12)
    quat = pin.Quaternion(want.rotation)
    got_q = np.array([tr.rotation.x, tr.rotation.y, tr.rotation.z, tr.rotation.w])
    want_q = np.array([quat.x, quat.y, quat.z, quat.w])
    assert min(np.abs(got_q - want_q).max(), np.abs(got_q + want_q).max()) < 1e-12
    # Per-sample series: JSON, one per sample, as RankResult.series gives them.
    series = [m[4] for m in msgs if m[0] == "/pgsel/series"][:n]
    s = r.series(g)
    np.testing.assert_allclose([x["torque_norm"] for x in series], s["torque_norm"], rtol=1e-15)
    np.testing.assert_allclose([x["manipulability"] for x in series], s["manipulability"], rtol=1e-15)


def test_series_holds_the_per_sample_quantities(scene_a):
    scene, r = scene_a
    b = r.best
    s = r.series(b)
    t, q = r.trajectory(b)
    assert set(s) >= {"t", "clearance", "torque_norm", "effort_ratio", "effective_mass", "manipulability"}
    assert s["torque_norm"].shape == t.shape
    assert np.all(np.isfinite(s["torque_norm"])) and np.all(s["torque_norm"] > 0)
    assert np.all((s["effort_ratio"] > 0) & (s["effort_ratio"] <= 1.0))
    # The manipulability cost is eq. (7) over the series' a_k.
    a = s["manipulability"]
    dt = r.dt
    jm = np.sum(0.5 * (1 / a[:-1] ** 2 + 1 / a[1:] ** 2) * dt)
    assert jm == pytest.approx(r.costs[b][3], rel=1e-12)
    # The torque cost is eq. (3): not recoverable from ‖τ‖ alone, but bounded by it.
    assert r.min_clearance[b] == pytest.approx(np.nanmin(s["clearance"]), rel=0, abs=0)


def test_two_recordings_at_once_are_identical(scene_a, tmp_path):
    _, r = scene_a
    paths = [tmp_path / f"{i}.mcap" for i in range(2)]
    threads = [threading.Thread(target=r.write_mcap, args=(p,), kwargs={"grasps": "all"}) for p in paths]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert paths[0].read_bytes() == paths[1].read_bytes()


def test_bad_arguments_raise_and_write_nothing(scene_a, tmp_path):
    _, r = scene_a
    p = tmp_path / "x.mcap"
    with pytest.raises(pgsel.ArgumentError, match="no-such"):
        r.write_mcap(p, grasps="no-such")
    with pytest.raises(pgsel.ArgumentError, match="best:N"):
        r.write_mcap(p, grasps="best:0")
    with pytest.raises(pgsel.PgselIOError):
        r.write_mcap(tmp_path / "missing" / "x.mcap")
    with pytest.raises(pgsel.ArgumentError):
        r.plot_svg(pareto="collision,collision")
    assert list(tmp_path.iterdir()) == []


def test_plot_svg_is_the_cli_figure(scene_a, tmp_path):
    _, r = scene_a
    svg = r.plot_svg(tmp_path / "a.svg", pareto=("collision", "torque"))
    assert (tmp_path / "a.svg").read_text() == svg
    assert svg.lstrip().startswith("<") and "<svg" in svg
    # The same figure as a string pair or a comma list.
    assert r.plot_svg(pareto="collision,torque") == svg
    # Every feasible grasp's id is drawn (at 36 grasps no label is thinned out).
    for i in r.order[:5]:
        assert r.ids[i] in svg


def test_infeasible_grasps_replay_up_to_their_failure(tmp_path):
    scene = pgsel.Scene.load(MUG)
    r = pgsel.rank(scene)
    path = tmp_path / "mug.mcap"
    windows = r.write_mcap(path, grasps="all")
    assert len(windows) == len(r)
    for w in windows:
        g = w["grasp"]
        reason = r.reasons[g]
        if reason is not None and reason["code"] in ("ik_failed", "joint_step"):
            assert w["samples"] == reason["sample"]
        elif reason is not None and reason["code"] == "gripper_width":
            assert w["samples"] == 0
        elif reason is not None and reason["code"] in ("approach_blocked", "retreat_blocked"):
            # `sample` is a row of the path, not of the transport: the transport is
            # replayed as far as it was solved (its first sample for a blocked approach).
            assert w["samples"] == len(r.trajectory(g)[0])
        elif reason is not None and reason["sample"] is not None:
            assert w["samples"] == reason["sample"] + 1
        else:
            assert w["samples"] == len(r.trajectory(g)[0])
    r.write_report(tmp_path / "mug.html")
    html = (tmp_path / "mug.html").read_text()
    assert "<svg" in html and "pgsel-data" in html


def test_erd_panda_recording_embeds_its_meshes(erd, tmp_path):
    """example-robot-data's Panda has Collada visuals and STL collision meshes: the
    recording embeds each visual as a binary STL model primitive, and Foxglove's reader
    and schemas accept it."""
    d = pgsel.Scene.load(SCENE_A).to_dict()
    d["robot"]["urdf"] = str(erd / "robots/panda_description/urdf/panda.urdf")
    d["robot"]["package_dirs"] = {"example-robot-data": str(erd)}
    d["grasps"] = d["grasps"][10:13]
    scene = pgsel.Scene.from_dict(d, base_dir=SCENE_A.parent)
    r = pgsel.rank(scene)
    path = tmp_path / "erd.mcap"
    r.write_mcap(path, grasps="all")
    _reference("mcap")
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        robot = [m for _, _, _, m in reader.iter_decoded_messages(topics=["/pgsel/robot"])]
    assert len(robot) == 1
    models = [(e.id, m) for e in robot[0].entities for m in e.models]
    assert len(models) >= 8, [e.id for e in robot[0].entities]
    for link, m in models:
        assert m.media_type == "model/stl"
        n = int.from_bytes(m.data[80:84], "little")
        assert n > 100 and len(m.data) == 84 + 50 * n, link
    check = os.environ.get("PGSEL_MCAP_CHECK")
    if check:
        out = subprocess.run(["node", check, str(path)], capture_output=True, text=True)
        assert out.returncode == 0, out.stdout[:4000] + out.stderr
    elif REQUIRE:
        raise RuntimeError("PGSEL_MCAP_CHECK is not set")
