#!/usr/bin/env python3
"""Writes N varied scenes for the batch benchmarks (docs/batch.md#throughput):
cylinders of random radius, height and mass carried along random 2- or 3-keyframe
trajectories in front of the bundled Panda, over a table, each with a grid of side grasps
(heights x angles, approach toward the axis, as assets/scenes/generate_scenes.py's
cylinder). Deterministic for a seed.

usage: benches/batch_scenes.py OUT_DIR [--n 1000] [--grasps 25] [--duration 3.0]
       [--dt 0.03] [--seed 1]
`--grasps` is rounded to heights x angles (25 = 5 x 5, 100 = 10 x 10, 1000 = 20 x 50);
the samples per scene are duration / dt + 1 (3.0 / 0.03: 101).
"""
import argparse
import math
import os
import random
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "../assets/scenes"))
from generate_scenes import fmt, side_grasp  # noqa: E402  (the bundled scenes' grasp maker)


def grid(n):
    """Heights x angles with heights * angles = n (as square as the divisors allow)."""
    h = int(math.isqrt(n))
    while n % h:
        h -= 1
    return h, n // h


def scene(rng, grasps, duration, dt):
    r = rng.uniform(0.025, 0.045)
    hgt = rng.uniform(0.08, 0.16)
    mass = rng.uniform(0.2, 1.0)
    ixx = mass * (3 * r * r + hgt * hgt) / 12
    izz = mass * r * r / 2
    nh, na = grid(grasps)
    lines = []
    for i in range(nh):
        h = -0.4 * hgt + 0.8 * hgt * (i / max(1, nh - 1))
        for j in range(na):
            deg = 120 + 120 * (j / max(1, na - 1))
            p, q = side_grasp(r, math.radians(deg), h, up=False)
            lines.append(f"  - {{id: g{i}-{j}, position: {fmt(p)}, quaternion: {fmt(q)}}}")
    start = [rng.uniform(0.4, 0.6), rng.uniform(-0.25, -0.1), rng.uniform(0.08, 0.15)]
    end = [rng.uniform(0.4, 0.6), rng.uniform(0.1, 0.25), rng.uniform(0.08, 0.15)]
    keys = [(0.0, start)]
    if rng.random() < 0.5:
        mid = [0.5 * (a + b) for a, b in zip(start, end)]
        mid[2] += rng.uniform(0.1, 0.2)
        keys.append((duration / 2, mid))
    keys.append((duration, end))
    kf = "\n".join(f"    - {{t: {t!r}, position: {fmt(p)}}}" for t, p in keys)
    return f"""# benches/batch_scenes.py
robot:
  urdf: builtin:panda
  tcp: panda_hand_tcp
  seed: [0, -0.785, 0, -2.356, 0, 1.571, 0.785]
gravity: [0, 0, -9.81]
object:
  mass: {mass!r}
  inertia: {{ixx: {ixx!r}, iyy: {ixx!r}, izz: {izz!r}}}
  shape: {{cylinder: {{radius: {r!r}, height: {hgt!r}}}}}
trajectory:
  dt: {dt!r}
  profile: min_jerk
  keyframes:
{kf}
grasps:
{chr(10).join(lines)}
obstacles:
  - {{id: table, box: {{size: [0.6, 1.2, 0.04]}}, pose: {{position: [0.55, 0, -0.02]}}}}
"""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--grasps", type=int, default=25)
    ap.add_argument("--duration", type=float, default=3.0)
    ap.add_argument("--dt", type=float, default=0.03)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    rng = random.Random(a.seed)
    os.makedirs(a.out, exist_ok=True)
    for k in range(a.n):
        with open(os.path.join(a.out, f"scene_{k:06d}.yaml"), "w") as f:
            f.write(scene(rng, a.grasps, a.duration, a.dt))


if __name__ == "__main__":
    main()
