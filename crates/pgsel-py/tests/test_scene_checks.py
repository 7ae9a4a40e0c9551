"""Scene-level checks of issue 15 through Python: what would allocate without bound,
overflow to NaN or fail later in ``rank`` is a SceneError from ``Scene.from_text``."""

from __future__ import annotations

import time

import pytest

import pgsel

BASE = """robot:
  urdf: builtin:panda
object:
  mass: 0.4
  inertia: {ixx: 1e-3, iyy: 1e-3, izz: 5e-4}
trajectory:
  dt: 0.02
  keyframes:
    - {t: 0.0, position: [0.5, 0.0, 0.3]}
    - {t: 1.0, position: [0.5, 0.2, 0.3]}
grasps:
  - {id: a, position: [0, 0, 0], quaternion: [1, 0, 0, 0]}
"""


def test_tiny_dt_is_refused_by_the_samples_limit():
    t0 = time.monotonic()
    # Only a limit is exceeded: LimitError (a ValueError like SceneError).
    with pytest.raises(pgsel.LimitError, match=r"trajectory\.dt: .*exceeds the limit.*--limit samples"):
        pgsel.Scene.from_text(BASE.replace("dt: 0.02", "dt: 3e-9"))
    assert time.monotonic() - t0 < 5


@pytest.mark.parametrize(
    "old,new,match",
    [
        ("mass: 0.4", "mass: 1e308", r"object\.mass"),
        ("[0.5, 0.2, 0.3]", "[1e200, 0.2, 0.3]", r"trajectory\.keyframes\[1\]\.position"),
        ("  dt: 0.02\n", "", r"trajectory: missing field 'dt'"),
    ],
)
def test_bad_scene_values_name_their_field(old, new, match):
    with pytest.raises(pgsel.SceneError, match=match):
        pgsel.Scene.from_text(BASE.replace(old, new))


def test_degenerate_obstacle_fails_at_load_not_in_rank():
    text = BASE + "obstacles:\n  - {id: flat, convex: {points: [[0,0,0],[1,0,0],[0,1,0],[1,1,0]]}}\n"
    with pytest.raises(pgsel.SceneError, match=r"obstacles\[0\]\.convex\.points: .*coplanar"):
        pgsel.Scene.from_text(text)


def test_huge_weights_are_refused():
    scene = pgsel.Scene.from_text(BASE)
    with pytest.raises(pgsel.ArgumentError, match="1e12"):
        pgsel.rank(scene, weights=[1e308, 1, 1, 1])
    with pytest.raises(pgsel.SceneError, match=r"weights\.collision"):
        pgsel.Scene.from_text(BASE + "weights: {collision: 1e308}\n")


def test_object_path_through_an_obstacle_is_a_warning():
    text = BASE.replace(
        "  inertia: {ixx: 1e-3, iyy: 1e-3, izz: 5e-4}\n",
        "  inertia: {ixx: 1e-3, iyy: 1e-3, izz: 5e-4}\n  shape: {sphere: {radius: 0.03}}\n",
    ) + "obstacles:\n  - {id: wall, box: {size: [0.2, 0.02, 0.2]}, pose: {position: [0.5, 0.1, 0.3]}}\n"
    scene = pgsel.Scene.from_text(text)
    assert len(scene.warnings) == 1, scene.warnings
    assert "obstacle 'wall'" in scene.warnings[0], scene.warnings
    assert pgsel.Scene.from_text(BASE).warnings == []
