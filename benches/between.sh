#!/usr/bin/env bash
# The cost of certifying the motion between samples (issue 20, docs/method.md#between-samples):
# each scene ranked by the release CLI with `params.checks.between_samples` on (the
# default) and off, the two runs alternated RUNS times in the same sitting; prints the
# median of the ranking's wall-clock seconds per setting (`pgsel rank-many`'s
# `seconds.rank`: load and process start excluded) and the ratio on/off.
#
# usage: benches/between.sh [RUNS] [SCENE.yaml ...]
#   default scenes: scene (a) (assets/scenes/cylinder_pick_place.yaml) and the mesh Panda
#   twins (assets/scenes/erd/panda_pick_place.yaml, erd/panda_door.yaml; they need
#   ROS_PACKAGE_PATH, see their headers). PGSEL_CLI: the binary (default target/release/pgsel).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
runs=${1:-11}
shift || true
scenes=("$@")
if [ ${#scenes[@]} -eq 0 ]; then
  scenes=(assets/scenes/cylinder_pick_place.yaml assets/scenes/erd/panda_pick_place.yaml assets/scenes/erd/panda_door.yaml)
fi
cli=${PGSEL_CLI:-$root/target/release/pgsel}
python=${PGSEL_PYTHON:-python3}
for scene in "${scenes[@]}"; do
  # The "off" twin beside the original (relative paths in it keep resolving).
  off="${scene%.yaml}.between-off.yaml"
  trap 'rm -f "$off"' EXIT
  if grep -q '^params:' "$scene"; then
    sed 's/^params:/params:\n  checks: {between_samples: false}/' "$scene" >"$off"
  else
    { cat "$scene"; echo "params: {checks: {between_samples: false}}"; } >"$off"
  fi
  out=$(mktemp -d)
  for i in $(seq "$runs"); do
    for mode in on off; do
      f=$scene
      [ "$mode" = off ] && f=$off
      rm -f "$out/r.jsonl"
      "$cli" rank-many "$f" --out "$out/r.jsonl" --threads 1 >/dev/null 2>&1
      "$python" -c 'import json,sys; d=json.loads(open(sys.argv[2]).readline()); print(sys.argv[1], d["seconds"]["rank"], sum(not g["feasible"] for g in d["grasps"]))' "$mode" "$out/r.jsonl"
    done
  done | "$python" -c '
import statistics, sys
rows = {"on": [], "off": []}
for line in sys.stdin:
    mode, rank, infeasible = line.split()
    rows[mode].append((float(rank), int(infeasible)))
med = {m: (statistics.median(r[0] for r in v), v[0][1]) for m, v in rows.items()}
on, off = med["on"], med["off"]
n = len(rows["on"])
print(f"{sys.argv[1]}: {n} alternated runs each, rank-many --threads 1, seconds.rank (load excluded)")
print(f"  median on {on[0]:.4f} s  off {off[0]:.4f} s  ratio on/off {on[0] / off[0]:.3f}")
print(f"  infeasible grasps: on {on[1]}  off {off[1]}")
' "$scene"
  rm -rf "$off" "$out"
done
