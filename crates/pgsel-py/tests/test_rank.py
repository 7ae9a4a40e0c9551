"""pgsel.Scene and pgsel.rank: the same numbers as the CLI's JSON, the ranking math
against numpy, the torque / safety / manipulability costs against Pinocchio replaying the
returned joint trajectories, pickling, the GIL, and the scene errors."""

from __future__ import annotations

import functools
import json
import math
import os
import pickle
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import pgsel
from conftest import REPO, REQUIRE, count_while, needs_ik, pin_reduced

SCENES = REPO / "assets/scenes"
OBJ = ["collision", "torque", "safety", "manipulability"]

pytestmark = [needs_ik, pytest.mark.skipif(not hasattr(pgsel, "rank"), reason="pgsel.rank not built")]


def scene_files():
    return sorted(p for p in SCENES.glob("*.yaml")) if SCENES.is_dir() else []


@pytest.fixture(scope="module", params=[p.name for p in scene_files()] or ["none"])
def scene_path(request) -> Path:
    if request.param == "none":
        pytest.skip("no bundled scenes (assets/scenes)")
    return SCENES / request.param


@pytest.fixture(scope="module")
def ranked(scene_path):
    scene = pgsel.Scene.load(scene_path)
    return scene, pgsel.rank(scene)


@functools.lru_cache(maxsize=None)
def cli() -> str | None:
    """The CLI binary: ``PGSEL_CLI``; with ``PGSEL_REQUIRE_REFERENCES=1`` (scripts/test,
    whose ``cargo test`` does not build the binary) ``cargo build --release -p pgsel-cli``
    first (a no-op when fresh, and never a stale binary); else the workspace's target
    dir or ``PATH``."""
    env = os.environ.get("PGSEL_CLI")
    if env:
        return env
    if REQUIRE and shutil.which("cargo") and (REPO / "crates/pgsel-cli").is_dir():
        subprocess.run(["cargo", "build", "--release", "-q", "-p", "pgsel-cli"], cwd=REPO, check=True)
        return str(REPO / "target/release/pgsel")
    for p in (REPO / "target/release/pgsel", REPO / "target/debug/pgsel"):
        if p.is_file():
            return str(p)
    return shutil.which("pgsel")


def run_cli(scene: Path, *extra: str) -> dict:
    exe = cli()
    if exe is None:
        if REQUIRE:
            raise RuntimeError("the pgsel CLI binary was not found (cargo build -p pgsel-cli, or set PGSEL_CLI)")
        pytest.skip("the pgsel CLI binary was not found")
    out = subprocess.run([exe, "rank", str(scene), "--format", "json", *extra], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def nan_none(x):
    return np.nan if x is None else x


def gpd_file_grasps(scene_path, sd):
    """T_CG of a scene's world-frame GPD grasps file, computed here from GPD's layout
    (position, axis, approach, binormal, width; frame [approach, binormal, axis]), the
    default hand_to_tcp (R_y(90°), 0.06 m along the approach) and the first keyframe,
    with the rotation projected onto SO(3) as docs/grasp-sources.md says."""
    gf = sd.get("grasps_file")
    if not gf:
        return []
    if isinstance(gf, list):  # the scene dict writes one entry as a list of one
        (gf,) = gf
    assert gf["format"] == "gpd" and gf["frame"] == "world" and "hand_to_tcp" not in gf
    k0 = sd["trajectory"]["keyframes"][0]
    t_wc0 = pose_matrix(k0)
    t_hg = np.array([[0, 0, 1, 0.06], [0, 1, 0, 0], [-1, 0, 0, 0], [0, 0, 0, 1]], float)
    out = []
    for line in (scene_path.parent / gf["path"]).read_text().splitlines():
        v = np.array([float(x) for x in line.split(",") if x])
        r = np.column_stack([v[6:9], v[9:12], v[3:6]])
        u, _, vt = np.linalg.svd(r)
        t_wh = np.eye(4)
        t_wh[:3, :3], t_wh[:3, 3] = u @ vt, v[0:3]
        out.append(np.linalg.inv(t_wc0) @ t_wh @ t_hg)
    return out


# ----------------------------------------------------------------------------- CLI parity
def test_rank_equals_cli_json(scene_path, ranked):
    _, res = ranked
    want = run_cli(scene_path)
    assert res.to_dict() == want
    assert json.loads(res.to_json()) == want


def test_trajectories_equal_cli(scene_path, ranked):
    _, res = ranked
    want = run_cli(scene_path, "--trajectories")
    assert res.to_dict(trajectories=True) == want
    for i, g in enumerate(want["grasps"]):
        if g.get("trajectory") is None:
            with pytest.raises(pgsel.ArgumentError, match="no joint trajectory"):
                res.trajectory(i)
            continue
        t, q = res.trajectory(i)
        assert t.tolist() == g["trajectory"]["t"] and q.tolist() == g["trajectory"]["q"]
        assert q.shape == (len(t), len(want["joint_names"])) and q.flags.c_contiguous


def test_output_validates_against_its_published_schema(scene_path, ranked):
    """The document (with trajectories) against ``pgsel schema --output``, checked by an
    independent validator (the ``jsonschema`` package), and its ``schema_version``."""
    jsonschema = pytest.importorskip("jsonschema")
    exe = cli()
    if exe is None:
        pytest.skip("the pgsel CLI binary was not found")
    out = subprocess.run([exe, "schema", "--output"], capture_output=True, text=True, check=True)
    schema = json.loads(out.stdout)
    _, res = ranked
    doc = res.to_dict(trajectories=True)
    jsonschema.validate(doc, schema)
    assert doc["schema_version"] == 1
    broken = dict(doc, best="first")
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(broken, schema)


# ----------------------------------------------------------------------------- arrays
def test_arrays_mirror_the_json(ranked):
    _, res = ranked
    d = res.to_dict()
    n = len(d["grasps"])
    assert len(res) == n and res.ids == [g["id"] for g in d["grasps"]]
    costs = np.array([[nan_none((g["costs"] or {}).get(o)) for o in OBJ] for g in d["grasps"]], dtype=float)
    np.testing.assert_array_equal(res.costs, costs)
    z = np.array([[nan_none((g["zscores"] or {}).get(o)) for o in OBJ] for g in d["grasps"]], dtype=float)
    np.testing.assert_array_equal(res.zscores, z)
    np.testing.assert_array_equal(res.score, [nan_none(g["score"]) for g in d["grasps"]])
    np.testing.assert_array_equal(res.rank, [nan_none(g["rank"]) for g in d["grasps"]])
    np.testing.assert_array_equal(res.min_clearance, [nan_none(g["min_clearance"]) for g in d["grasps"]])
    np.testing.assert_array_equal(res.feasible, [g["feasible"] for g in d["grasps"]])
    np.testing.assert_array_equal(res.pareto, [g["pareto"] for g in d["grasps"]])
    assert res.reasons == [g["reason"] for g in d["grasps"]]
    assert res.best == d["best"] and res.winners == d["winners"] and res.weights == d["weights"]
    assert res.joint_names == d["joint_names"] and res.dt == d["dt"]
    for a in (res.costs, res.zscores, res.score, res.rank, res.min_clearance):
        assert a.dtype == np.float64 and a.flags.c_contiguous and a.shape[0] == n
    assert res.costs.shape == (n, 4) and res.order.dtype == np.int64
    assert sorted(res.order.tolist()) == list(range(n))
    assert "RankResult(grasps=" in repr(res)


def candidates(res):
    """Every feasible (grasp, branch) candidate: grasp indices, branch indices, costs."""
    g, b, c = [], [], []
    for i, br in enumerate(res.branches):
        for x in br["list"]:
            if x["feasible"]:
                g.append(i)
                b.append(x["index"])
                c.append([x["costs"][o] for o in OBJ])
    return np.array(g, dtype=int), np.array(b, dtype=int), np.array(c, dtype=float).reshape(-1, 4)


def test_ranking_math_against_numpy(ranked):
    """z-scores, scores, ordinal ranks, winners and the Pareto front recomputed from the
    raw costs of every feasible (grasp, branch) candidate (docs/method.md#ik-branches,
    #pareto-front); each grasp reporting its best candidate."""
    _, res = ranked
    feas = res.feasible
    if not feas.any():
        assert res.best is None
        return
    w = np.array([res.weights[o] for o in OBJ])
    cg, cb, c = candidates(res)
    assert len(c) >= feas.sum()
    mu, sd = c.mean(axis=0), c.std(axis=0)
    z = np.where(sd > 1e-12 * np.maximum(1, np.abs(mu)), (c - mu) / np.where(sd > 0, sd, 1), 0.0)
    score = z @ w
    # Candidates best first (equal scores: lower grasp, then branch, first).
    corder = sorted(range(len(c)), key=lambda k: (score[k], cg[k], cb[k]))
    crank = np.empty(len(c), dtype=int)
    crank[corder] = np.arange(1, len(c) + 1)
    kept = {}
    for k in corder:
        kept.setdefault(int(cg[k]), k)
    idx = np.flatnonzero(feas)
    assert sorted(kept) == idx.tolist()
    for i, k in kept.items():
        br = res.branches[i]
        assert br["kept"] == cb[k]
        np.testing.assert_allclose(res.costs[i], c[k], rtol=0, atol=0)
        np.testing.assert_allclose(res.zscores[i], z[k], rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(res.score[i], score[k], rtol=1e-9, atol=1e-12)
        for x in br["list"]:
            if x["feasible"]:
                kk = [m for m in range(len(c)) if cg[m] == i and cb[m] == x["index"]][0]
                assert x["candidate_rank"] == crank[kk]
    ordered = [i for _, i in sorted((crank[k], i) for i, k in kept.items())]
    assert res.best == ordered[0]
    assert res.order[: len(ordered)].tolist() == ordered
    np.testing.assert_array_equal(res.rank[ordered], np.arange(1, len(ordered) + 1))
    assert np.isnan(res.rank[~feas]).all() and np.isnan(res.costs[~feas]).all()
    for k, o in enumerate(OBJ):
        assert res.winners[o] == cg[int(np.argmin(c[:, k]))]
    for i, k in kept.items():
        dominated = any(np.all(c[m] <= c[k]) and np.any(c[m] < c[k]) for m in range(len(c)) if m != k)
        assert res.pareto[i] == (not dominated)
    assert not res.pareto[~feas].any()


# ----------------------------------------------------------------------------- vs Pinocchio
def quat_matrix(q):
    x, y, z, w = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def pose_matrix(p: dict | None) -> np.ndarray:
    t = np.eye(4)
    if p:
        if p.get("quaternion") is not None:
            t[:3, :3] = quat_matrix(p["quaternion"])
        if p.get("position") is not None:
            t[:3, 3] = p["position"]
    return t


def inertia_matrix(d: dict) -> np.ndarray:
    g = lambda k: float(d.get(k, 0.0) or 0.0)  # noqa: E731
    return np.array(
        [[g("ixx"), g("ixy"), g("ixz")], [g("ixy"), g("iyy"), g("iyz")], [g("ixz"), g("iyz"), g("izz")]]
    )


def differences(x, dt):
    """docs/method.md#finite-differences: central differences inside, one-sided at the ends; qdd copied at
    the ends."""
    v = np.empty_like(x)
    v[1:-1] = (x[2:] - x[:-2]) / (2 * dt)
    v[0] = (x[1] - x[0]) / dt
    v[-1] = (x[-1] - x[-2]) / dt
    a = np.empty_like(x)
    a[1:-1] = (x[2:] - 2 * x[1:-1] + x[:-2]) / dt**2
    a[0], a[-1] = a[1], a[-2]
    return v, a


def _nearest_switch(w: np.ndarray, d: np.ndarray):
    """The projection of ``w`` onto ``{x >= 0, d . x <= 0}`` by enumerating which
    coordinates are zero (16 cases, each a closed form with the halfspace active):
    independent of pgsel's breakpoint walk. ``None`` when ``d >= 0``."""
    if (d >= 0).all():
        return None
    if d @ w <= 0:
        return w.copy()
    best = None
    for mask in range(16):
        free = np.array([(mask >> i) & 1 == 0 for i in range(4)])
        df = np.where(free, d, 0.0)
        if df @ df == 0:
            continue
        x = np.where(free, w, 0.0)
        x = x - (df @ x) / (df @ df) * df
        if (x >= -1e-15).all() and d @ x <= 1e-12:
            if best is None or np.linalg.norm(x - w) < np.linalg.norm(best - w):
                best = np.maximum(x, 0.0)
    return best


def test_weight_stability_against_an_enumeration(ranked):
    """``sensitivity.weights`` recomputed from the candidates' costs: per rival grasp the
    smallest relative L2 change of the weights (kept >= 0) at which one of its candidates
    scores no more than the winner's, by enumeration (docs/method.md#weight-sensitivity)."""
    _, res = ranked
    sens = res.sensitivity
    assert sens == res.to_dict()["sensitivity"]
    if res.best is None:
        assert sens["weights"] is None
        return
    w = np.array([res.weights[o] for o in OBJ])
    cg, cb, c = candidates(res)
    mu, sd = c.mean(axis=0), c.std(axis=0)
    z = np.where(sd > 1e-12 * np.maximum(1, np.abs(mu)), (c - mu) / np.where(sd > 0, sd, 1), 0.0)
    kept = res.branches[res.best]["kept"]
    (b,) = [k for k in range(len(c)) if cg[k] == res.best and cb[k] == kept]
    want = {}
    for k in range(len(c)):
        if cg[k] == res.best:
            continue
        d = z[k] - z[b]
        x = _nearest_switch(w, np.where(np.abs(d) <= 1e-9, 0.0, d))  # Z_TIE
        change = None if x is None else float(np.linalg.norm(x - w) / np.linalg.norm(w))
        g = int(cg[k])
        old = want.get(g, "unset")
        if old == "unset" or (change is not None and (old is None or change < old)):
            want[g] = change
    got = {r["grasp"]: r["change"] for r in sens["weights"]["rivals"]}
    assert set(got) == set(want)
    for g, x in want.items():
        if x is None:
            assert got[g] is None, (g, got[g])
        else:
            assert got[g] == pytest.approx(x, rel=1e-9, abs=1e-12), g
    # At the nearest weights the two scores are equal.
    near = sens["weights"]["nearest"]
    if near is not None:
        wn = np.array([near["weights"][o] for o in OBJ])
        (r,) = [k for k in range(len(c)) if cg[k] == near["grasp"] and cb[k] == near["branch"]]
        assert z[r] @ wn == pytest.approx(z[b] @ wn, abs=1e-9)
    shares = [x for x in sens["win_shares"]["shares"] if x is not None]
    assert sum(shares) == pytest.approx(1.0, abs=1e-12)
    assert len(shares) == int(res.feasible.sum())


def test_costs_against_pinocchio(scene_path, ranked, pin):
    """Replays each feasible grasp's joint trajectory through Pinocchio (the augmented
    robot: the object added to the TCP link at ``T_LC = T_LG T_CG^-1``) and recomputes the
    torque (eq. 3), safety (eqs. 4-5) and manipulability (eqs. 6-7) costs."""
    scene, res = ranked
    sd = scene.to_dict()
    robot = sd["robot"]
    if robot.get("urdf", "builtin:panda") != "builtin:panda" or not np.allclose(pose_matrix(robot.get("base")), np.eye(4)):
        pytest.skip("the Pinocchio replay covers builtin:panda scenes without a base offset")
    tcp = robot.get("tcp") or "panda_hand_tcp"
    _, model = pin_reduced(pin, REPO / "assets/robots/panda/panda.urdf", tcp, robot.get("locked") or {})
    model.gravity = pin.Motion(np.r_[np.asarray(sd.get("gravity") or [0, 0, -9.81], float), np.zeros(3)])
    fid = model.getFrameId(tcp, pin.FrameType.BODY)
    t_lg = pose_matrix(robot.get("tcp_offset"))
    obj = sd["object"]
    mass, inertia = float(obj["mass"]), inertia_matrix(obj.get("inertia") or {})
    jac_full = (sd.get("params") or {}).get("manipulability_jacobian", "linear") == "full"
    d = res.to_dict()
    p_c = np.array(d["object_trajectory"]["position"])
    dt = res.dt
    t_cgs = [pose_matrix(g) for g in sd.get("grasps") or []] + gpd_file_grasps(scene_path, sd)
    assert len(t_cgs) == len(res.ids)
    checked = 0
    for i in np.flatnonzero(res.feasible):
        _, q = res.trajectory(int(i))
        t_cg = t_cgs[i]
        t_lc = t_lg @ np.linalg.inv(t_cg)
        mp = model.copy()
        fr = mp.frames[fid]
        x = fr.placement * pin.SE3(t_lc[:3, :3], t_lc[:3, 3])
        mp.inertias[fr.parentJoint] = mp.inertias[fr.parentJoint] + x.act(pin.Inertia(mass, np.zeros(3), inertia))
        dp = mp.createData()
        qd, qdd = differences(q, dt)
        tau = np.array([pin.rnea(mp, dp, q[k], qd[k], qdd[k]) for k in range(len(q))])
        j_t = np.mean([np.sum((0.5 * (tau[k] + tau[k + 1]) * dt) ** 2) for k in range(len(q) - 1)])
        pd, _ = differences(p_c, dt)
        masses, a = [], []
        for k in range(len(q)):
            pin.computeJointJacobians(mp, dp, q[k])
            pin.updateFramePlacements(mp, dp)
            jf = pin.getFrameJacobian(mp, dp, fid, pin.LOCAL_WORLD_ALIGNED)
            r_c = dp.oMf[fid].rotation @ t_lc[:3, 3]
            jv = jf[:3] - np.cross(r_c, jf[3:].T).T
            sp = np.linalg.norm(pd[k])
            if sp > 1e-6:
                m_mat = pin.crba(mp, dp, q[k])
                m_mat = np.triu(m_mat) + np.triu(m_mat, 1).T
                u = jv.T @ (pd[k] / sp)
                masses.append(1.0 / float(u @ np.linalg.solve(m_mat, u)))
            r_g = dp.oMf[fid].rotation @ t_lg[:3, 3]
            jg = np.vstack([jf[:3] - np.cross(r_g, jf[3:].T).T, jf[3:]])
            s = np.linalg.svd(jg if jac_full else jg[:3], compute_uv=False)
            a.append(np.mean(s[: min(6 if jac_full else 3, model.nv)]))
        j_s = float(np.mean(masses)) if masses else 0.0
        a = np.array(a)
        j_m = float(np.sum(0.5 * (1 / a[:-1] ** 2 + 1 / a[1:] ** 2) * dt))
        np.testing.assert_allclose(res.costs[i, 1], j_t, rtol=1e-8, err_msg=f"grasp {i} torque")
        np.testing.assert_allclose(res.costs[i, 2], j_s, rtol=1e-8, err_msg=f"grasp {i} safety")
        np.testing.assert_allclose(res.costs[i, 3], j_m, rtol=1e-8, err_msg=f"grasp {i} manipulability")
        checked += 1
    if res.feasible.any():
        assert checked > 0


# ----------------------------------------------------------------------------- behaviour
def test_rank_releases_the_gil(ranked):
    scene, _ = ranked
    assert count_while(lambda: [pgsel.rank(scene) for _ in range(5)]) > 0


def test_rank_is_deterministic(ranked):
    scene, res = ranked
    assert pgsel.rank(scene).to_dict(trajectories=True) == res.to_dict(trajectories=True)


def test_pickle_scene_and_result(ranked):
    scene, res = ranked
    s2 = pickle.loads(pickle.dumps(scene))
    assert repr(s2) == repr(scene) and s2.sha256 == scene.sha256 and s2.ids == scene.ids
    assert s2.to_dict() == scene.to_dict()
    assert pgsel.rank(s2).to_dict(trajectories=True) == res.to_dict(trajectories=True)
    r2 = pickle.loads(pickle.dumps(res))
    assert r2.to_dict(trajectories=True) == res.to_dict(trajectories=True)
    np.testing.assert_array_equal(r2.costs, res.costs)
    np.testing.assert_array_equal(r2.order, res.order)


def test_from_dict_roundtrip(scene_path, ranked):
    scene, res = ranked
    s2 = pgsel.Scene.from_dict(scene.to_dict(), base_dir=scene_path.parent)
    a, b = pgsel.rank(s2).to_dict(), res.to_dict()
    a.pop("scene_sha256"), b.pop("scene_sha256")
    # The scene itself is the dict's JSON now; every other input is the same file.
    ia, ib = a.pop("inputs"), b.pop("inputs")
    assert ia[0]["role"] == ib[0]["role"] == "scene" and ia[1:] == ib[1:]
    assert a == b


def test_weights(ranked):
    scene, res = ranked
    w = {"collision": 0.0, "torque": 2.0, "safety": 1.0, "manipulability": 0.5}
    a = pgsel.rank(scene, weights=w)
    b = pgsel.rank(scene, weights=[0.0, 2.0, 1.0, 0.5])
    assert a.to_dict() == b.to_dict() and a.weights == w
    # Weights change the scores only: every candidate's costs are its own (a grasp's row
    # may report another of its branches).
    for x, y in zip(a.branches, res.branches):
        assert [b["costs"] for b in x["list"]] == [b["costs"] for b in y["list"]]
    np.testing.assert_array_equal(a.feasible, res.feasible)
    with pytest.raises(pgsel.ArgumentError):
        pgsel.rank(scene, weights=[-1, 1, 1, 1])
    with pytest.raises(pgsel.ArgumentError):
        pgsel.rank(scene, weights=[0, 0, 0, 0])
    with pytest.raises(pgsel.ArgumentError, match="weights"):
        pgsel.rank(scene, weights=[1, 1])
    with pytest.raises(pgsel.ArgumentError, match="unknown objective"):
        pgsel.rank(scene, weights={"speed": 1.0})


def test_trajectory_index_errors(ranked):
    _, res = ranked
    with pytest.raises(IndexError):
        res.trajectory(len(res))
    if res.feasible.any():
        i = int(np.flatnonzero(res.feasible)[-1])
        t, q = res.trajectory(i - len(res))
        np.testing.assert_array_equal(q, res.trajectory(i)[1])


# ----------------------------------------------------------------------------- scene errors
MINIMAL = {
    "robot": {"urdf": "builtin:panda", "tcp": "panda_hand_tcp"},
    "object": {"mass": 0.4, "inertia": {"ixx": 1e-3, "iyy": 1e-3, "izz": 5e-4}},
    "trajectory": {
        "dt": 0.05,
        "keyframes": [{"t": 0.0, "position": [0.5, 0.0, 0.3]}, {"t": 0.5, "position": [0.5, 0.1, 0.35]}],
    },
    "grasps": [{"id": "top", "quaternion": [1, 0, 0, 0]}],
}


def test_scene_errors(tmp_path):
    bad = json.loads(json.dumps(MINIMAL))
    bad["object"]["colour"] = "red"
    with pytest.raises(pgsel.SceneError, match="colour"):
        pgsel.Scene.from_dict(bad)
    bad = json.loads(json.dumps(MINIMAL))
    bad["grasps"][0]["quaternion"] = [0, 0, 0, 0]
    with pytest.raises(pgsel.SceneError, match=r"grasps\[0\]"):
        pgsel.Scene.from_dict(bad)
    f = tmp_path / "broken.yaml"
    f.write_text("robot: {urdf: builtin:panda\n")
    with pytest.raises(pgsel.SceneError, match="broken.yaml"):
        pgsel.Scene.load(f)
    with pytest.raises(pgsel.PgselIOError):
        pgsel.Scene.load(tmp_path / "missing.yaml")
    with pytest.raises(pgsel.SceneError):
        pgsel.Scene.from_dict({"robot": {"urdf": float("nan")}})
    with pytest.raises(pgsel.SceneError):
        pgsel.Scene.from_dict([1, 2])
    with pytest.raises(pgsel.ArgumentError, match="format"):
        pgsel.Scene.from_text("{}", format="toml")


def test_minimal_scene_from_dict_and_text():
    s = pgsel.Scene.from_dict(MINIMAL)
    assert len(s) == 1 and s.ids == ["top"] and s.joint_names[0] == "panda_joint1"
    s2 = pgsel.Scene.from_text(json.dumps(MINIMAL), format="json")
    assert s2.to_dict() == s.to_dict()
    res = pgsel.rank(s)
    assert len(res) == 1 and res.to_dict()["grasps"][0]["id"] == "top"
    assert math.isclose(res.dt, 0.05)


def test_from_dict_accepts_numpy_and_paths():
    d = json.loads(json.dumps(MINIMAL))
    d["grasps"] = [{"id": "top", "position": np.zeros(3), "quaternion": np.array([1.0, 0, 0, 0])}]
    d["object"]["mass"] = np.float64(0.4)
    d["trajectory"]["keyframes"][1]["t"] = np.float32(0.5)
    assert pgsel.Scene.from_dict(d).to_dict() == pgsel.Scene.from_dict(MINIMAL).to_dict()
    d["robot"]["urdf"] = REPO / "assets/robots/panda/panda.urdf"
    assert pgsel.Scene.from_dict(d).joint_names == pgsel.Scene.from_dict(MINIMAL).joint_names


def _pose(position, quaternion) -> np.ndarray:
    """A 4×4 from a position and an ``[x, y, z, w]`` quaternion (normalised)."""
    x, y, z, w = np.asarray(quaternion, float) / np.linalg.norm(quaternion)
    t = np.eye(4)
    t[:3, :3] = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ]
    t[:3, 3] = position
    return t


def test_tcp_means_one_thing_in_scenes_and_robots():
    """Issue 12: a scene's ``robot.tcp_offset`` and ``Robot(tcp_offset=...)`` are the same
    TCP: replaying the ranked joint trajectory through the robot's ``fk`` gives
    ``T_WC(t_k) T_CG`` (eq. 1) at every sample."""
    t_lg = {"position": [0.0, 0.0, 0.05], "quaternion": [0.0, 0.0, 0.3826834, 0.9238795]}
    d = dict(MINIMAL, robot=dict(MINIMAL["robot"], tcp_offset=t_lg))
    res = pgsel.rank(pgsel.Scene.from_dict(d))
    assert res.feasible[0], res.reasons[0]
    robot = pgsel.Robot.panda(tcp_offset=_pose(t_lg["position"], t_lg["quaternion"]))
    g = d["grasps"][0]
    t_cg = _pose(g.get("position", [0, 0, 0]), g["quaternion"])
    obj = res.to_dict()["object_trajectory"]
    _, q = res.trajectory(0)
    for k in range(len(q)):
        t_wc = _pose(obj["position"][k], obj["quaternion"][k])
        np.testing.assert_allclose(robot.fk(q[k]), t_wc @ t_cg, rtol=0, atol=1e-8)
