"""Many scenes (docs/batch.md): ``threads=``, scenes that carry their files when pickled
(the in-memory overlay: ranked where the files are gone, equal to the local ranking bit
for bit), and ``pgsel.distributed.rank_many`` on a local Ray cluster (2 CPUs), run in an
interpreter of its own (``ray_driver.py``) so that Ray never starts in the pytest process."""

from __future__ import annotations

import json
import os
import pickle
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import pgsel
from conftest import REPO, REQUIRE, erd_dir

SCENE_A = REPO / "assets/scenes/cylinder_pick_place.yaml"
SCENE_GPD = REPO / "assets/scenes/mug_line_obstacle.yaml"


def timeless(doc: dict) -> dict:
    """A rank document or row without what depends on the clock."""
    return {k: v for k, v in doc.items() if k not in ("timings", "seconds")}


def as_row(scene: pgsel.Scene, result: pgsel.RankResult) -> dict:
    """The row ``rank-many`` / ``rank_many`` gives for a local ranking."""
    row = {"scene": scene.file, "status": "ok", "warnings": scene.warnings}
    row.update(result.to_dict(trajectories=False))
    return timeless(row)


def test_threads_do_not_change_the_result():
    s = pgsel.Scene.load(SCENE_A)
    one = pgsel.rank(s, threads=1).to_dict(trajectories=True)
    two = pgsel.rank(s, threads=2).to_dict(trajectories=True)
    assert json.dumps(timeless(one)) == json.dumps(timeless(two))
    with pytest.raises(pgsel.ArgumentError, match="threads"):
        pgsel.rank(s, threads=0)


def _erd_copy(tmp: Path) -> Path:
    """A scene on example-robot-data's Panda (URDF and STL meshes) copied under ``tmp``,
    with a grasp file, all reached through relative paths."""
    erd = erd_dir()
    if erd is None:
        if REQUIRE:
            raise AssertionError("example-robot-data not found (PGSEL_ERD_DIR)")
        pytest.skip("example-robot-data is not installed")
    pkg = tmp / "erd"
    src = erd / "robots/panda_description"
    shutil.copytree(src / "urdf", pkg / "robots/panda_description/urdf")
    shutil.copytree(src / "meshes/collision", pkg / "robots/panda_description/meshes/collision")
    text = (REPO / "assets/scenes/erd/panda_pick_place.yaml").read_text()
    text = text.replace(
        "  tcp: panda_hand_tcp\n",
        "  tcp: panda_hand_tcp\n  package_dirs: {example-robot-data: erd}\n",
        1,
    )
    scene = tmp / "scene.yaml"
    scene.write_text(text)
    return scene


def test_a_pickled_scene_carries_its_files(tmp_path):
    scene = _erd_copy(tmp_path)
    here = os.getcwd()
    os.chdir(tmp_path)
    try:
        s = pgsel.Scene.load("scene.yaml")  # relative paths, as a user gives them
        want = as_row(s, pgsel.rank(s))
    finally:
        os.chdir(here)
    carried = s.carried_files
    assert any(p.endswith("link3.stl") for p in carried), carried
    assert any(p.endswith("panda.urdf") for p in carried), carried
    assert sum(i["role"] == "mesh" for i in want["inputs"]) >= 8, want["inputs"]
    blob = pickle.dumps(s)
    # The files are gone; a fresh process (no robot cache), another working directory,
    # no ROS_PACKAGE_PATH: the scene ranks from the bytes it carries.
    shutil.rmtree(tmp_path / "erd")
    scene.unlink()
    code = (
        "import json, pickle, sys, pgsel\n"
        "s = pickle.loads(sys.stdin.buffer.read())\n"
        "r = pgsel.rank(s)\n"
        "row = {'scene': s.file, 'status': 'ok', 'warnings': s.warnings}\n"
        "row.update(r.to_dict(trajectories=False))\n"
        "row.pop('timings', None)\n"
        "print(json.dumps(row))\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "ROS_PACKAGE_PATH"}
    out = subprocess.run(
        [sys.executable, "-c", code],
        input=blob,
        capture_output=True,
        cwd="/",
        env=env,
    )
    assert out.returncode == 0, out.stderr.decode()
    got = json.loads(out.stdout)
    assert got["inputs"] == want["inputs"]
    assert json.dumps(got, sort_keys=True) == json.dumps(want, sort_keys=True)


def ray_rank_many(tmp: Path, items: list, **kwargs) -> list:
    """``pgsel.distributed.rank_many(items, **kwargs)`` on a local 2-CPU Ray cluster, run
    by ``ray_driver.py`` in its own interpreter (Ray never starts in this process).
    ``pgsel.Scene`` items travel pickled, as they do to Ray's workers."""
    if not REQUIRE:
        pytest.importorskip("ray")
    spec = []
    for k, item in enumerate(items):
        if isinstance(item, pgsel.Scene):
            blob = tmp / f"scene{k}.pickle"
            blob.write_bytes(pickle.dumps(item))
            spec.append(["pickle", str(blob)])
        else:
            spec.append(["path", str(item)])
    path = tmp / "ray_spec.json"
    path.write_text(json.dumps({"items": spec, "kwargs": kwargs}))
    out = subprocess.run(
        [sys.executable, str(Path(__file__).with_name("ray_driver.py")), str(path)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def test_rank_many_on_ray_equals_local_rank(tmp_path):
    scene = _erd_copy(tmp_path) if erd_dir() is not None else None
    shipped = pgsel.Scene.load(scene) if scene is not None else None
    bad = tmp_path / "bad.yaml"
    bad.write_text("robot: {urdf: builtin:panda}\n")
    items = [str(SCENE_A), str(SCENE_GPD), str(bad), str(tmp_path / "missing.yaml")]
    if shipped is not None:
        items.append(shipped)
        want_shipped = as_row(shipped, pgsel.rank(shipped))
        shutil.rmtree(tmp_path / "erd")  # the worker has only what the scene carries
    rows = ray_rank_many(tmp_path, items, batch_size=2, cpus_per_task=2)
    assert len(rows) == len(items)
    by = {r["scene"]: r for r in rows}
    for path in (SCENE_A, SCENE_GPD):
        s = pgsel.Scene.load(str(path))
        got = timeless(by[str(path)])
        assert json.dumps(got, sort_keys=True) == json.dumps(as_row(s, pgsel.rank(s)), sort_keys=True)
    if shipped is not None:
        got = timeless(by[shipped.file])
        assert json.dumps(got, sort_keys=True) == json.dumps(want_shipped, sort_keys=True)
    e = by[str(bad)]
    assert (e["status"], e["kind"]) == ("error", "scene")
    assert "bad.yaml" in e["error"] and "object" in e["error"]
    m = by[str(tmp_path / "missing.yaml")]
    assert (m["status"], m["kind"]) == ("error", "io")


def test_rank_many_rows_equal_rank_many_lines(tmp_path):
    """The CLI's line for a scene and the Ray row are the same object."""
    cli = os.environ.get("PGSEL_CLI")
    if not cli:
        if REQUIRE:
            raise AssertionError("PGSEL_CLI is not set")
        pytest.skip("PGSEL_CLI is not set")
    out = tmp_path / "out.jsonl"
    subprocess.run([cli, "rank-many", str(SCENE_A), "--out", str(out)], check=True, capture_output=True)
    line = timeless(json.loads(out.read_text()))
    (row,) = ray_rank_many(tmp_path, [str(SCENE_A)], ship_files=False)
    assert json.dumps(timeless(row), sort_keys=True) == json.dumps(line, sort_keys=True)


def test_without_ray_the_import_says_how_to_get_it():
    code = (
        "import sys\n"
        "sys.modules['ray'] = None\n"
        "try:\n"
        "    import pgsel.distributed\n"
        "except ImportError as e:\n"
        "    print(e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert 'pip install "pgsel[ray]"' in out.stdout, out.stdout + out.stderr
