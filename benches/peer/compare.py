#!/usr/bin/env python3
"""`pgsel rank` against the Python peer (peer.py), whole process, in one sitting.

For every scene, `--runs` rounds (default 5), each running `pgsel rank SCENE --format
json` and then `python peer.py SCENE` as fresh processes and timing each from spawn to
exit (wall clock: interpreter start-up, imports, model and mesh loading included, as a
user waits for it). Prints per scene the medians, their ratio, pgsel's time per
grasp-sample, the CPU time of each (user + system, all threads: the figure a loaded
machine disturbs least), and how many grasps each found feasible; then, for the example-robot-data
Panda with meshes, its pgsel time per grasp-sample over the bundled Panda's on the same
scene.

The peer checks what pgsel checked before issue 20: the samples of the transport. pgsel
by default also certifies the motion between samples and checks an approach and a
retreat path per grasp (docs/method.md#between-samples, #approach-and-retreat), work the
peer does not do. So each round also times `pgsel rank` on a copy of the scene with
`params.checks.between_samples: false` and `params.approach/retreat.distance: 0` (the
peer's work, "same checks"), written beside the scene so that its relative paths hold
and removed afterwards; the table gives both ratios. `--checks default` or `--checks
same` times only one of the two.

    python benches/peer/compare.py [--pgsel target/release/pgsel] [--runs 5]
        [--threads N] [--checks both|default|same] [SCENE ...]

The binary defaults to `$PGSEL_CLI`, else `target/release/pgsel` (build it with
`cargo build --release -p pgsel-cli`). The ERD scenes need `ROS_PACKAGE_PATH` holding
example-robot-data's share directory; without it they are skipped with a message.
`--threads N` sets `RAYON_NUM_THREADS` for pgsel (default: its own default, every core);
the peer is single-threaded, as a Python script is.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
SCENES = [
    "assets/scenes/cylinder_pick_place.yaml",
    "assets/scenes/mug_line_obstacle.yaml",
    "assets/scenes/sliding_door.yaml",
    "assets/scenes/erd/panda_pick_place.yaml",
    "assets/scenes/erd/panda_door.yaml",
]
# mesh Panda scene -> its bundled Panda counterpart
PAIRS = {"erd/panda_pick_place.yaml": "cylinder_pick_place.yaml", "erd/panda_door.yaml": "sliding_door.yaml"}


def timed(cmd: list[str], env: dict) -> tuple[float, float]:
    """(wall, CPU) seconds of one process, spawn to exit; CPU is user + system of the
    child (all its threads)."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)


def same_checks_copy(scene: Path) -> Path:
    """A copy of `scene` beside it with the checks the peer does not do turned off."""
    doc = yaml.safe_load(scene.read_text())
    params = doc.setdefault("params", {}) or {}
    doc["params"] = params
    checks = params.setdefault("checks", {}) or {}
    params["checks"] = checks
    checks["between_samples"] = False
    for path in ("approach", "retreat"):
        entry = params.get(path) or {}
        entry["distance"] = 0.0
        params[path] = entry
    fd, name = tempfile.mkstemp(prefix=f".{scene.stem}-same-checks-", suffix=".yaml", dir=scene.parent)
    with os.fdopen(fd, "w") as f:
        yaml.safe_dump(doc, f, sort_keys=False)
    return Path(name)


def erd_ok(scene: Path) -> bool:
    if "erd" not in scene.parts:
        return True
    return any(
        (Path(d) / "example-robot-data/robots/panda_description/urdf/panda.urdf").is_file()
        for d in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep)
        if d
    )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scenes", nargs="*", default=SCENES)
    default_bin = os.environ.get("PGSEL_CLI") or str(REPO / "target/release/pgsel")
    ap.add_argument("--pgsel", default=default_bin, help="the pgsel binary (release build)")
    ap.add_argument("--python", default=sys.executable, help="the interpreter with pin, coal, yaml")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--threads", type=int, help="RAYON_NUM_THREADS for pgsel")
    ap.add_argument(
        "--checks",
        choices=["both", "default", "same"],
        default="both",
        help="time pgsel with its default checks, with the peer's (no between-sample or path checks), or both",
    )
    args = ap.parse_args()
    env = dict(os.environ)
    penv = dict(env)
    if args.threads:
        penv["RAYON_NUM_THREADS"] = str(args.threads)
    variants = {"both": ["default", "same"], "default": ["default"], "same": ["same"]}[args.checks]
    label = {"default": "default checks", "same": "same checks as the peer"}
    rows = []
    tmp = Path(tempfile.mkdtemp(prefix="pgsel-peer-"))
    for s in args.scenes:
        scene = (REPO / s) if not Path(s).is_absolute() else Path(s)
        if not erd_ok(scene):
            print(f"{s}: skipped (set ROS_PACKAGE_PATH to example-robot-data's share directory)")
            continue
        copy = same_checks_copy(scene) if "same" in variants else None
        try:
            files = {"default": scene, "same": copy}
            # one untimed run of each: the feasible counts, warm file caches
            peer_out = tmp / "peer.json"
            subprocess.run([args.python, str(HERE / "peer.py"), str(scene), "--quiet", "--json", str(peer_out)], check=True, env=env)
            pe = json.loads(peer_out.read_text())
            pg = {}
            for v in variants:
                out = tmp / f"pgsel-{v}.json"
                subprocess.run([args.pgsel, "rank", str(files[v]), "--format", "json", "--out", str(out)], check=True, env=penv)
                pg[v] = json.loads(out.read_text())
            first = pg[variants[0]]
            work = len(first["grasps"]) * len(first["object_trajectory"]["t"])
            t_pg = {v: [] for v in variants}
            c_pg = {v: [] for v in variants}
            t_pe, c_pe = [], []
            for _ in range(args.runs):
                for v in variants:
                    w, c = timed([args.pgsel, "rank", str(files[v]), "--format", "json"], penv)
                    t_pg[v].append(w)
                    c_pg[v].append(c)
                w, c = timed([args.python, str(HERE / "peer.py"), str(scene), "--quiet"], env)
                t_pe.append(w)
                c_pe.append(c)
        finally:
            if copy is not None:
                copy.unlink(missing_ok=True)
        name = str(scene.relative_to(REPO / "assets/scenes")) if scene.is_relative_to(REPO / "assets/scenes") else str(scene)
        peer_feasible = sum(g["costs"] is not None for g in pe["grasps"])
        for v in variants:
            rows.append(
                {
                    "scene": name,
                    "variant": v,
                    "work": work,
                    "pgsel": statistics.median(t_pg[v]),
                    "peer": statistics.median(t_pe),
                    "pgsel_cpu": statistics.median(c_pg[v]),
                    "peer_cpu": statistics.median(c_pe),
                    "feasible": (sum(g["feasible"] for g in pg[v]["grasps"]), peer_feasible),
                }
            )
            print(f"{name} ({label[v]}): pgsel {[round(x * 1e3) for x in t_pg[v]]} ms", flush=True)
        print(f"{name}: peer {[round(x * 1e3) for x in t_pe]} ms", flush=True)
    print()
    print(f"whole process, median of {args.runs} (pgsel threads: {args.threads or 'default'})")
    print(
        "| scene | pgsel checks | grasps × samples | pgsel ms | peer ms | peer / pgsel | pgsel µs per grasp-sample "
        "| CPU: pgsel ms | CPU: peer ms | CPU: peer / pgsel | feasible pgsel / peer |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    by = {}
    for r in rows:
        by[(r["scene"], r["variant"])] = r
        print(
            f"| {r['scene']} | {r['variant']} | {r['work']} | {r['pgsel'] * 1e3:.1f} | {r['peer'] * 1e3:.0f} | "
            f"{r['peer'] / r['pgsel']:.0f}× | {r['pgsel'] / r['work'] * 1e6:.2f} | "
            f"{r['pgsel_cpu'] * 1e3:.1f} | {r['peer_cpu'] * 1e3:.0f} | {r['peer_cpu'] / r['pgsel_cpu']:.0f}× | "
            f"{r['feasible'][0]} / {r['feasible'][1]} |"
        )
    for v in variants:
        for mesh, bundled in PAIRS.items():
            if (mesh, v) in by and (bundled, v) in by:
                a, b = by[(mesh, v)], by[(bundled, v)]
                print(
                    f"{mesh} / {bundled} ({label[v]}): pgsel per grasp-sample "
                    f"{a['pgsel'] / a['work'] / (b['pgsel'] / b['work']):.2f}× (whole process)"
                )
    return 0


if __name__ == "__main__":
    sys.exit(main())
