#!/usr/bin/env python3
"""Random serial arms as URDF files, for the dynamics benchmarks and tests.

usage: benches/random_arm.py OUT.urdf NJOINTS SEED [--prismatic] [--offaxis]

Writes a chain base -> l1 -> ... -> l<N> -> tcp (the TCP link is `tcp`, on a fixed
joint). Every joint origin has a random translation (each entry uniform in
[-0.3, 0.3] m) and a random rotation (roll, yaw uniform in [-pi, pi], pitch in
[-pi/2, pi/2]); every joint axis is a random unit vector (uniform on the sphere);
every link has a random mass (0.3..3 kg), a random centre of mass (each entry in
[-0.1, 0.1] m) and a random inertia about it: principal moments from random
a, b, c in [0.005, 0.05] as (a+b, b+c, a+c) (so the triangle inequality holds),
turned by a random rotation. Joints are revolute with limits [-2.8, 2.8] rad; with
`--prismatic` every third joint (the 2nd, 5th, ...) is prismatic ([-0.3, 0.3] m);
with `--offaxis` the axes alternate between random ones and the coordinate axes
(+-x, +-y, +-z), as real arms mix them. The output depends only on the arguments
(Python's `random.Random(SEED)`); floats are written with `repr`, so they read back
bit for bit.
"""

from __future__ import annotations

import math
import random
import sys


def rot_rpy(r: float, p: float, y: float) -> list[list[float]]:
    cr, sr, cp, sp, cy, sy = (math.cos(r), math.sin(r), math.cos(p), math.sin(p),
                              math.cos(y), math.sin(y))
    return [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]


def unit(rng: random.Random) -> list[float]:
    while True:
        v = [rng.gauss(0.0, 1.0) for _ in range(3)]
        n = math.sqrt(sum(x * x for x in v))
        if n > 1e-6:
            return [x / n for x in v]


def random_arm(n: int, seed: int, prismatic: bool = False, offaxis: bool = False) -> str:
    rng = random.Random(seed)
    coord_axes = ["1 0 0", "0 1 0", "0 0 1", "-1 0 0", "0 -1 0", "0 0 -1"]

    def link(name: str) -> str:
        mass = rng.uniform(0.3, 3.0)
        com = [rng.uniform(-0.1, 0.1) for _ in range(3)]
        a, b, c = (rng.uniform(0.005, 0.05) for _ in range(3))
        d = [a + b, b + c, a + c]
        r = rot_rpy(rng.uniform(-math.pi, math.pi), rng.uniform(-1.5, 1.5),
                    rng.uniform(-math.pi, math.pi))
        i = [[sum(r[p][k] * d[k] * r[q][k] for k in range(3)) for q in range(3)]
             for p in range(3)]
        return (
            f'  <link name="{name}"><inertial>'
            f'<origin xyz="{com[0]!r} {com[1]!r} {com[2]!r}" rpy="0 0 0"/>'
            f'<mass value="{mass!r}"/>'
            f'<inertia ixx="{i[0][0]!r}" ixy="{i[0][1]!r}" ixz="{i[0][2]!r}" '
            f'iyy="{i[1][1]!r}" iyz="{i[1][2]!r}" izz="{i[2][2]!r}"/>'
            f"</inertial></link>\n"
        )

    out = [f'<?xml version="1.0"?>\n<robot name="random_arm_{n}_{seed}">\n', link("base")]
    parent = "base"
    for k in range(1, n + 1):
        child = f"l{k}"
        out.append(link(child))
        xyz = [rng.uniform(-0.3, 0.3) for _ in range(3)]
        rpy = [rng.uniform(-math.pi, math.pi), rng.uniform(-math.pi / 2, math.pi / 2),
               rng.uniform(-math.pi, math.pi)]
        if offaxis and k % 2 == 0:
            axis = rng.choice(coord_axes)
        else:
            a = unit(rng)
            axis = f"{a[0]!r} {a[1]!r} {a[2]!r}"
        is_prismatic = prismatic and k % 3 == 2
        kind = "prismatic" if is_prismatic else "revolute"
        lim = 0.3 if is_prismatic else 2.8
        out.append(
            f'  <joint name="j{k}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/>'
            f'<origin xyz="{xyz[0]!r} {xyz[1]!r} {xyz[2]!r}" '
            f'rpy="{rpy[0]!r} {rpy[1]!r} {rpy[2]!r}"/>'
            f'<axis xyz="{axis}"/>'
            f'<limit lower="{-lim!r}" upper="{lim!r}" effort="100" velocity="2"/></joint>\n'
        )
        parent = child
    out.append('  <link name="tcp"/>\n')
    out.append(
        f'  <joint name="tcp_joint" type="fixed"><parent link="{parent}"/>'
        '<child link="tcp"/><origin xyz="0 0 0.1" rpy="0 0 0"/></joint>\n</robot>\n'
    )
    return "".join(out)


def main(argv: list[str]) -> int:
    flags = {a for a in argv[1:] if a.startswith("--")}
    args = [a for a in argv[1:] if not a.startswith("--")]
    if len(args) != 3 or not flags <= {"--prismatic", "--offaxis"}:
        print(__doc__.split("\n\n")[1], file=sys.stderr)
        return 2
    text = random_arm(int(args[1]), int(args[2]), "--prismatic" in flags, "--offaxis" in flags)
    with open(args[0], "w", encoding="utf-8") as f:
        f.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
