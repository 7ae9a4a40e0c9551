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

    python benches/peer/compare.py [--pgsel target/release/pgsel] [--runs 5]
        [--threads N] [SCENE ...]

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
    args = ap.parse_args()
    env = dict(os.environ)
    penv = dict(env)
    if args.threads:
        penv["RAYON_NUM_THREADS"] = str(args.threads)
    rows = []
    tmp = Path(tempfile.mkdtemp(prefix="pgsel-peer-"))
    for s in args.scenes:
        scene = (REPO / s) if not Path(s).is_absolute() else Path(s)
        if not erd_ok(scene):
            print(f"{s}: skipped (set ROS_PACKAGE_PATH to example-robot-data's share directory)")
            continue
        # one untimed run of each: the feasible counts, warm file caches
        pg_out, peer_out = tmp / "pgsel.json", tmp / "peer.json"
        subprocess.run([args.pgsel, "rank", str(scene), "--format", "json", "--out", str(pg_out)], check=True, env=penv)
        subprocess.run([args.python, str(HERE / "peer.py"), str(scene), "--quiet", "--json", str(peer_out)], check=True, env=env)
        pg = json.loads(pg_out.read_text())
        pe = json.loads(peer_out.read_text())
        work = len(pg["grasps"]) * len(pg["object_trajectory"]["t"])
        t_pg, t_pe, c_pg, c_pe = [], [], [], []
        for _ in range(args.runs):
            w, c = timed([args.pgsel, "rank", str(scene), "--format", "json"], penv)
            t_pg.append(w)
            c_pg.append(c)
            w, c = timed([args.python, str(HERE / "peer.py"), str(scene), "--quiet"], env)
            t_pe.append(w)
            c_pe.append(c)
        rows.append(
            {
                "scene": str(scene.relative_to(REPO / "assets/scenes")) if scene.is_relative_to(REPO / "assets/scenes") else str(scene),
                "work": work,
                "grasps": len(pg["grasps"]),
                "pgsel": statistics.median(t_pg),
                "peer": statistics.median(t_pe),
                "pgsel_cpu": statistics.median(c_pg),
                "peer_cpu": statistics.median(c_pe),
                "feasible": (sum(g["feasible"] for g in pg["grasps"]), sum(g["costs"] is not None for g in pe["grasps"])),
            }
        )
        r = rows[-1]
        print(f"{r['scene']}: pgsel {[round(x * 1e3) for x in t_pg]} ms, peer {[round(x * 1e3) for x in t_pe]} ms", flush=True)
    print()
    print(f"whole process, median of {args.runs} (pgsel threads: {args.threads or 'default'})")
    print(
        "| scene | grasps × samples | pgsel ms | peer ms | peer / pgsel | pgsel µs per grasp-sample "
        "| CPU: pgsel ms | CPU: peer ms | CPU: peer / pgsel | feasible pgsel / peer |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    by = {}
    for r in rows:
        by[r["scene"]] = r
        print(
            f"| {r['scene']} | {r['work']} | {r['pgsel'] * 1e3:.1f} | {r['peer'] * 1e3:.0f} | "
            f"{r['peer'] / r['pgsel']:.0f}× | {r['pgsel'] / r['work'] * 1e6:.2f} | "
            f"{r['pgsel_cpu'] * 1e3:.1f} | {r['peer_cpu'] * 1e3:.0f} | {r['peer_cpu'] / r['pgsel_cpu']:.0f}× | "
            f"{r['feasible'][0]} / {r['feasible'][1]} |"
        )
    for mesh, bundled in PAIRS.items():
        if mesh in by and bundled in by:
            a, b = by[mesh], by[bundled]
            print(
                f"{mesh} / {bundled}: pgsel per grasp-sample {a['pgsel'] / a['work'] / (b['pgsel'] / b['work']):.2f}× "
                "(whole process)"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
