#!/usr/bin/env python3
"""Ranking many imported grasps: 1,000 GPD detections of the mug of scene (b), timed at 1
and 2 threads, and the cost of grasps that are infeasible at sample 0.

    python3 benches/many_grasps.py [--bin target/release/pgsel] [--n 1000] [--rounds 5]

Writes a scene and a GPD file (GPD's writeHandsToFile layout, world frame) into a
temporary directory: side grasps at random heights, angles and wrist rolls and top grasps
at random yaws, with the same detector-like noise as assets/scenes/generate_scenes.py, and
widths from 0.06 to 0.085 m (some wider than the Panda's 0.08 m: `gripper_width`). Each
variant is timed as the whole `pgsel rank` process (load, import, rank, write), rounds
alternated between variants, and the median is printed with the per-grasp time. Run it
outside CI: it takes about a minute on two cores.
"""
import argparse
import json
import math
import os
import random
import re
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "assets", "scenes"))
import generate_scenes as gs  # noqa: E402  (the mug scene's own grasp and GPD writers)


def detections(n, rng):
    grasps = []
    for k in range(n):
        if rng.random() < 0.85:
            h = rng.uniform(-0.03, 0.03)
            phi = math.radians(rng.uniform(90, 270))
            p, q = gs.side_grasp(0.04, phi, h, up=rng.random() < 0.5)
        else:
            p, q = gs.top_grasp(0.05, math.radians(rng.uniform(-90, 90)))
        grasps.append((f"g{k}", p, q))
    return grasps


def write_gpd(grasps, path, start, rng):
    lines = []
    for _gid, p, q in grasps:
        r = gs.quat_to_mat(q)
        axis = [rng.gauss(0, 1) for _ in range(3)]
        r = gs.matmul(gs.axis_angle(axis, math.radians(rng.gauss(0, 1.5))), r)
        tcp = [start[i] + p[i] + rng.gauss(0, 0.0015) for i in range(3)]
        x_g, y_g, z_g = ([r[i][c] for i in range(3)] for c in range(3))
        base = [tcp[i] - gs.GPD_HAND_DEPTH * z_g[i] for i in range(3)]
        vec = lambda v: "".join(f"{x:f}," for x in v)  # noqa: E731
        lines.append(vec(base) + vec([-v for v in x_g]) + vec(z_g) + vec(y_g) + f"{rng.uniform(0.06, 0.085):f}")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def scene_text(gpd, start, wall=True, fingers=True):
    obstacles = (
        "  - {id: wall_left, box: {size: [0.3, 0.04, 0.5]}, pose: {position: [0.6, 0.33, 0.25]}}\n"
        if wall
        else ""
    )
    return f"""robot: {{urdf: builtin:panda}}
object:
  mass: 0.35
  inertia: {{ixx: 4.0e-4, iyy: 4.0e-4, izz: 3.0e-4}}
  shape: {{cylinder: {{radius: 0.04, height: 0.1}}}}
trajectory:
  dt: 0.02
  profile: min_jerk
  keyframes:
    - {{t: 0.0, position: {list(start)}}}
    - {{t: 2.0, position: [{start[0] + 0.25}, {start[1] + 0.25}, {start[2]}]}}
grasps_file: {{format: gpd, path: {os.path.basename(gpd)}, frame: world}}
obstacles:
{obstacles}  - {{id: table, box: {{size: [0.6, 1.2, 0.04]}}, pose: {{position: [0.55, 0, -0.02]}}}}
params:
  allowed_self_contacts: [[panda_link5, panda_link7]]
""" + ("" if fingers else "gripper: {max_width: 0.08}\n")


def run(binary, scene, threads):
    env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
    t0 = time.perf_counter()
    out = subprocess.run([binary, "rank", scene, "--format", "json"], env=env, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if out.returncode != 0:
        sys.exit(f"{scene}: {out.stderr}")
    return dt, json.loads(out.stdout)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=os.path.join(ROOT, "target/release/pgsel"))
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--rounds", type=int, default=5)
    a = ap.parse_args()
    rng = random.Random(2026)
    d = tempfile.mkdtemp(prefix="pgsel-many-")
    start = (0.35, -0.15, 0.25)
    grasps = detections(a.n, rng)
    variants = {
        "reachable": (start, True),
        "reachable, fingers fixed": (start, False),
        "unreachable at sample 0": ((1.6, 0.0, 0.25), True),
        "unreachable, within bound": ((0.0, 0.0, 1.3), True),
    }
    scenes = {}
    for name, (s, fingers) in variants.items():
        # The same detections, shifted with the object: beyond the reach bound (IK fails
        # before iterating) or above the arm, inside the bound but out of its real reach
        # (IK runs every restart), so grasps fail at sample 0 (or on their width first).
        path = os.path.join(d, re.sub(r"\W+", "_", name) + ".txt")
        write_gpd(grasps, path, s, random.Random(7))
        scenes[name] = os.path.join(d, re.sub(r"\W+", "_", name) + ".yaml")
        with open(scenes[name], "w") as f:
            f.write(scene_text(path, s, fingers=fingers))
    # The fixed cost of a process (start, scene, robot, collision world, output): one grasp.
    one = os.path.join(d, "one.txt")
    write_gpd(grasps[:1], one, start, random.Random(7))
    scenes["one grasp (fixed cost)"] = os.path.join(d, "one.yaml")
    with open(scenes["one grasp (fixed cost)"], "w") as f:
        f.write(scene_text(one, start))
    times = {(v, t): [] for v in scenes for t in (1, 2)}
    reasons = {}
    for _ in range(a.rounds):
        for v, scene in scenes.items():
            for t in (1, 2):
                dt, doc = run(a.bin, scene, t)
                times[(v, t)].append(dt)
                counts = {}
                for g in doc["grasps"]:
                    code = g["reason"]["code"] if g["reason"] else "feasible"
                    counts[code] = counts.get(code, 0) + 1
                reasons[v] = counts
    print(f"{a.n} GPD grasps of the mug, 101 samples, median of {a.rounds} rounds (whole process):")
    for v in scenes:
        for t in (1, 2):
            m = statistics.median(times[(v, t)])
            per = "" if v.startswith("one") else f"   {m / a.n * 1e6:7.1f} us/grasp"
            print(f"  {v:26s} {t} thread{'s' if t > 1 else ' '}  {m * 1e3:8.1f} ms{per}")
        print(f"    outcomes: {dict(sorted(reasons[v].items()))}")
    r1 = statistics.median(times[("reachable", 1)])
    r2 = statistics.median(times[("reachable", 2)])
    o1 = statistics.median(times[("one grasp (fixed cost)", 1)])
    r1, r2 = r1 - o1, r2 - statistics.median(times[("one grasp (fixed cost)", 2)])
    u1 = statistics.median(times[("unreachable at sample 0", 1)]) - o1
    w1 = statistics.median(times[("unreachable, within bound", 1)]) - o1
    f1 = statistics.median(times[("reachable, fingers fixed", 1)]) - o1
    print(f"  without the fixed cost ({o1 * 1e3:.1f} ms): reachable {r1 / a.n * 1e6:.1f} us/grasp at 1 thread")
    print(f"  2 threads / 1 thread: {r1 / r2:.2f}x faster")
    print(f"  a grasp failing at sample 0 costs {u1 / r1:.2f} (beyond the bound) / {w1 / r1:.2f} (within it) of a reachable one's share")
    print(f"  fingers set per width (a re-placed collision world per distinct width) / fingers fixed: {r1 / f1:.2f}")


if __name__ == "__main__":
    main()
