#!/usr/bin/env bash
# pgsel (criterion, benches/dynamics.rs) against Pinocchio's C++ library
# (benches/peers/pin_bench.sh) in one sitting, two tables:
#
# 1. the bundled Panda: FK, Jacobians, RNEA (with and without payload), CRBA, effective
#    mass, with the `k` crate as the Rust peer (issue 2's table);
# 2. per robot (issue 17): FK, all joint Jacobians, RNEA and CRBA on example-robot-data's
#    arms that load as a chain (a tree's arm: the chain from the root to a tip link, every
#    other joint locked, on both sides: pgsel's TCP link, pin_bench's `--tip`) and on
#    random 6- and 7-joint arms (benches/random_arm.py: random placements, axes and
#    inertias, fixed seeds). Each robot is timed RUNS times in a row (default 3; pgsel
#    then Pinocchio, robot after robot, so each run is one pass over the list); the
#    table prints the medians of pgsel's and Pinocchio's ns per call and the median of
#    the per-run ratios (Pinocchio ns / pgsel ns: above 1 is pgsel faster).
#
# usage: benches/compare_pinocchio.sh            (both tables; ~15 minutes on a quiet
#                                                 2-core machine, the first run also
#                                                 builds the peer and the bench)
#        benches/compare_pinocchio.sh --robots   (only table 2)
#        benches/compare_pinocchio.sh --panda    (only table 1, ~2 minutes)
# Environment: PIN_BENCH=path overrides the peer script (same arguments and output);
# RUNS (default 3); PIN_BENCH_PASSES (default 40 for table 2: 200 passes of 2,000 calls,
# each timed, the median pass, as criterion reports the median of its samples; table 1 keeps pin_bench's 200); PGSEL_ERD_DIR = the directory that
# holds example-robot-data's `robots/` (default: found through the test virtualenv
# PGSEL_VENV, default .venv as scripts/test makes it, or python3's installed
# example-robot-data); ROBOTS = a space-separated subset of the
# row names below.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
peer=${PIN_BENCH:-$root/benches/peers/pin_bench.sh}
mode=${1:-all}
out=$(mktemp -d "${TMPDIR:-/tmp}/pgsel-compare.XXXXXX")
trap 'rm -rf "$out"' EXIT

if [ "$mode" = all ] || [ "$mode" = --panda ]; then
  export CRITERION_HOME=$out/panda
  cargo bench -q -p pgsel-core --bench dynamics -- --noplot >"$out/panda.log" 2>&1
  "$peer" "$root/assets/robots/panda/panda.urdf" 7 >"$out/panda-pin.txt"
  CRITERION_DIR=$CRITERION_HOME PIN_FILE=$out/panda-pin.txt python3 - <<'PY'
import json, os
def med(group, name):
    p = os.path.join(os.environ["CRITERION_DIR"], group, name, "new", "estimates.json")
    return json.load(open(p))["median"]["point_estimate"] if os.path.exists(p) else None
pin = dict(l.split() for l in open(os.environ["PIN_FILE"]) if l.strip())
rows = [("FK", "fk", "fk_ns", "fk"), ("Jacobians (all joints)", "jacobians", "jacobians_ns", None),
        ("TCP Jacobian", "jacobian_tcp", None, "jacobian_tcp"), ("RNEA", "rnea", "rnea_ns", None),
        ("RNEA + payload", "rnea_payload", None, None), ("CRBA", "crba", "crba_ns", None),
        ("effective mass", "effective_mass", None, None)]
print("bundled Panda")
print(f"{'function':24} {'pgsel ns':>9} {'Pinocchio ns':>13} {'× vs pin':>9} {'k ns':>9} {'× vs k':>8}")
for label, ours, pk, kk in rows:
    a = med("pgsel", ours)
    p = float(pin[pk]) if pk and pk in pin else None
    k = med("k", kk) if kk else None
    f = lambda x: f"{x:9.1f}" if x is not None else f"{'—':>9}"
    r = lambda x: f"{x / a:8.2f}×" if x is not None and a else f"{'—':>9}"
    print(f"{label:24} {f(a)} {f(p):>13} {r(p)} {f(k)} {r(k)}")
print()
PY
fi

[ "$mode" = --panda ] && exit 0

erd=${PGSEL_ERD_DIR:-}
if [ -z "$erd" ]; then
  for py in "${PGSEL_VENV:-$root/.venv}/bin/python" python3; do
    erd=$("$py" -c 'import importlib.metadata as m, pathlib; print(pathlib.Path(m.distribution("example-robot-data").locate_file("cmeel.prefix/share/example-robot-data")))' 2>/dev/null) && [ -d "$erd/robots" ] && break
    erd=
  done
fi
[ -d "$erd/robots" ] || { echo "example-robot-data not found: set PGSEL_ERD_DIR" >&2; exit 2; }
# Tiago's two 1 mg antenna links (fixed to the base, off the arm) have an inertia that is
# not positive semi-definite, which pgsel refuses: both sides time a copy in which they
# get a tiny diagonal one (the arm is unchanged).
python3 - "$erd/robots/tiago_description/robots/tiago.urdf" "$out/tiago.urdf" <<'PY'
import sys, xml.etree.ElementTree as ET
tree = ET.parse(sys.argv[1])
for link in tree.getroot().iter("link"):
    if link.get("name", "").startswith("base_antenna_"):
        link.find("inertial/inertia").attrib.update(ixx="1e-9", iyy="1e-9", izz="1e-9", ixy="0", ixz="0", iyz="0")
tree.write(sys.argv[2])
PY
python3 "$root/benches/random_arm.py" "$out/random6.urdf" 6 6
python3 "$root/benches/random_arm.py" "$out/random7.urdf" 7 7
r=$erd/robots
# name | URDF | tip link
table="bundled-panda|$root/assets/robots/panda/panda.urdf|panda_hand_tcp
ur3|$r/ur_description/urdf/ur3_robot.urdf|tool0
ur5|$r/ur_description/urdf/ur5_robot.urdf|tool0
ur10|$r/ur_description/urdf/ur10_robot.urdf|tool0
panda|$r/panda_description/urdf/panda.urdf|panda_hand_tcp
kinova|$r/kinova_description/robots/kinova.urdf|j2s6s200_end_effector
xarm7|$r/xarm_description/urdf/xarm7.urdf|link_eef
z1|$r/z1_description/urdf/z1.urdf|gripperMover
so100|$r/so_arm_description/urdf/so100.urdf|jaw
so101|$r/so_arm_description/urdf/so101.urdf|gripper_frame_link
baxter-left|$r/baxter_description/urdf/baxter.urdf|left_gripper
tiago-arm|$out/tiago.urdf|arm_tool_link
random6|$out/random6.urdf|tcp
random7|$out/random7.urdf|tcp"
want=${ROBOTS:-}
# The bench binary and the peer's binary are run directly in the loop below (cargo's
# and the peer script's start-up checks would cost more than the timings).
cargo bench -p pgsel-core --bench dynamics --no-run >"$out/build.log" 2>&1
bench_bin=$(sed -n 's/.*Executable .*(\(.*\)).*/\1/p' "$out/build.log" | tail -1)
[ -x "$bench_bin" ] || { echo "bench binary not found, see $out/build.log" >&2; cat "$out/build.log" >&2; exit 1; }
if [ -z "${PIN_BENCH:-}" ]; then
  "$peer" "$root/assets/robots/panda/panda.urdf" 7 >/dev/null 2>&1 || true  # builds it
  venv=${PIN_BENCH_VENV:-${XDG_CACHE_HOME:-$HOME/.cache}/pgsel/pin-bench-venv}
  [ -x "$venv/pgsel_pin_bench" ] && peer=$venv/pgsel_pin_bench
fi
for run in $(seq 1 "${RUNS:-3}"); do
  while IFS='|' read -r name urdf tip; do
    if [ -n "$want" ] && ! [[ " $want " == *" $name "* ]]; then continue; fi
    dir=$out/run$run/$name
    mkdir -p "$dir"
    CRITERION_HOME=$dir/criterion PGSEL_BENCH_URDF=$urdf PGSEL_BENCH_TIP=$tip PGSEL_BENCH_QUICK=1 \
      "$bench_bin" --bench --noplot >"$dir/pgsel.log" 2>&1 ||
      { echo "$name: pgsel bench failed, see below" >&2; tail -5 "$dir/pgsel.log" >&2; continue; }
    PIN_BENCH_PASSES=${PIN_BENCH_PASSES:-40} "$peer" "$urdf" --tip "$tip" >"$dir/pin.txt" 2>"$dir/pin.err" ||
      { echo "$name: pin_bench failed: $(cat "$dir/pin.err")" >&2; continue; }
    echo "run $run: $name done" >&2
  done <<<"$table"
done
OUT=$out TABLE="$table" python3 - <<'PY'
import json, os, statistics
out = os.environ["OUT"]
runs = sorted(d for d in os.listdir(out) if d.startswith("run"))
names = [l.split("|")[0] for l in os.environ["TABLE"].splitlines()]
fns = [("FK", "fk", "fk_ns"), ("Jacobians", "jacobians", "jacobians_ns"),
       ("RNEA", "rnea", "rnea_ns"), ("CRBA", "crba", "crba_ns")]
def pgsel(run, name, fn):
    p = os.path.join(out, run, name, "criterion", "pgsel", fn, "new", "estimates.json")
    return json.load(open(p))["median"]["point_estimate"] if os.path.exists(p) else None
def pin(run, name):
    p = os.path.join(out, run, name, "pin.txt")
    return dict(l.split() for l in open(p) if l.strip()) if os.path.exists(p) else {}
print(f"per robot, median of {len(runs)} runs: pgsel ns / Pinocchio ns / ratio (Pinocchio ÷ pgsel)")
print(f"{'robot':14} {'nq':>3} " + " ".join(f"{label:>24}" for label, _, _ in fns))
for name in names:
    cells, nq = [], "?"
    for label, fn, pk in fns:
        a, p, r = [], [], []
        for run in runs:
            x, pn = pgsel(run, name, fn), pin(run, name)
            nq = pn.get("nq", nq)
            if x is None or pk not in pn:
                continue
            a.append(x); p.append(float(pn[pk])); r.append(float(pn[pk]) / x)
        cells.append(f"{statistics.median(a):7.0f} {statistics.median(p):7.0f} {statistics.median(r):6.2f}×"
                     if r else f"{'—':>24}")
    if any(c.strip() != "—" for c in cells):
        print(f"{name:14} {nq:>3} " + " ".join(f"{c:>24}" for c in cells))
PY
