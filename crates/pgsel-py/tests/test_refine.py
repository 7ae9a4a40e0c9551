"""`pgsel.refine` (docs/refine.md): the same document, number for number, as
`pgsel refine --format json`; never worse than the start; bad arguments raise
ArgumentError; an infeasible start is reported, not raised."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

import pgsel
from test_rank import cli

REPO = Path(__file__).resolve().parents[3]
SCENE_A = REPO / "assets/scenes/cylinder_pick_place.yaml"


def run_cli(*args: str) -> dict:
    exe = cli()
    if exe is None:
        pytest.skip("the pgsel CLI binary was not found")
    out = subprocess.run([exe, "refine", str(SCENE_A), "--format", "json", *args], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


@pytest.mark.parametrize("grasp", ["best", "side-h4-a210"])
def test_refine_matches_the_cli(grasp):
    scene = pgsel.Scene.load(SCENE_A)
    got = pgsel.refine(scene, grasp=grasp, budget=40)
    want = run_cli("--grasp", grasp, "--budget", "40")
    assert got == want
    assert got["status"] == "improved"
    assert got["refined"]["score"] < got["start"]["score"]
    assert got["search"]["evaluations"] <= 40


def test_refine_start_scores_as_the_ranking():
    scene = pgsel.Scene.load(SCENE_A)
    r = pgsel.rank(scene)
    got = pgsel.refine(scene, budget=10)
    i = got["index"]
    assert got["id"] == r.ids[i]
    assert got["start"]["score"] == r.score[i]


def test_refine_errors_and_infeasible_starts():
    scene = pgsel.Scene.load(SCENE_A)
    with pytest.raises(pgsel.ArgumentError, match="no grasp 'nope'"):
        pgsel.refine(scene, grasp="nope")
    with pytest.raises(pgsel.ArgumentError, match="budget"):
        pgsel.refine(scene, budget=0)
    with pytest.raises(pgsel.ArgumentError, match="position_radius"):
        pgsel.refine(scene, position_radius=-1.0)
    got = pgsel.refine(scene, grasp="side-h1-a180", budget=10)
    assert got["status"] == "infeasible_start"
    assert got["refined"] is None
