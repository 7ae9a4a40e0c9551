"""Issue 15: ``RankResult.write_mcap``, ``write_report`` and ``plot_svg(path=...)`` refuse a
path that is one of the files the ranking read (the scene, its grasp file, also through a
symbolic link), as ``pgsel rank --out`` does, and write atomically (no temporary file
left behind)."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

import pgsel

REPO = Path(__file__).resolve().parents[3]
SCENES = REPO / "assets/scenes"


@pytest.fixture(scope="module")
def copied(tmp_path_factory):
    """The mug scene and its GPD grasp file copied to a directory of their own, ranked."""
    d = tmp_path_factory.mktemp("outputs")
    for name in ["mug_line_obstacle.yaml", "mug_line_obstacle_gpd.txt"]:
        shutil.copy(SCENES / name, d / name)
    scene = pgsel.Scene.load(d / "mug_line_obstacle.yaml")
    return d, scene, pgsel.rank(scene)


WRITERS = {
    "write_report": lambda r, p: r.write_report(p),
    "write_mcap": lambda r, p: r.write_mcap(p, grasps="best:1"),
    "plot_svg": lambda r, p: r.plot_svg(path=p),
}


@pytest.mark.parametrize("method", sorted(WRITERS))
@pytest.mark.parametrize(
    "target, role",
    [("mug_line_obstacle.yaml", "the scene file"), ("mug_line_obstacle_gpd.txt", "grasps")],
)
def test_writing_over_an_input_is_refused(copied, method, target, role):
    d, _, result = copied
    path = d / target
    before = path.read_bytes()
    with pytest.raises(pgsel.ArgumentError, match="it would be overwritten") as e:
        WRITERS[method](result, path)
    assert method in str(e.value) and str(path) in str(e.value)
    assert role in str(e.value), str(e.value)
    assert path.read_bytes() == before
    # Through a link and another spelling of the same path.
    link = d / f"link-{method}.yaml"
    link.symlink_to(path)
    try:
        with pytest.raises(pgsel.ArgumentError, match="it would be overwritten"):
            WRITERS[method](result, link)
        with pytest.raises(pgsel.ArgumentError, match="it would be overwritten"):
            WRITERS[method](result, d / "." / target)
    finally:
        link.unlink()
    assert path.read_bytes() == before


@pytest.mark.parametrize("method", sorted(WRITERS))
def test_other_paths_are_written_atomically(copied, method, tmp_path):
    _, _, result = copied
    out = tmp_path / f"out-{method}"
    out.write_text("old")
    WRITERS[method](result, out)
    assert out.read_bytes() != b"old" and out.stat().st_size > 100
    assert sorted(os.listdir(tmp_path)) == [out.name]


def test_the_check_also_holds_for_an_unpickled_result(copied):
    import pickle

    d, scene, result = copied
    again = pickle.loads(pickle.dumps(result))
    path = d / "mug_line_obstacle.yaml"
    with pytest.raises(pgsel.ArgumentError, match="it would be overwritten"):
        again.write_report(path, scene=scene)
