#!/usr/bin/env bash
# Scene (a) ranked with the approach and retreat (the defaults, docs/method.md#approach-and-retreat)
# and without them, in the same run: wall time of `rank_calls [no-paths] N` (one thread,
# N rankings per process), alternated ROUNDS times, the medians and their ratio; then,
# with valgrind, the instructions per ranking of each (load-independent).
# PROFILE=ci reuses the CI build (no LTO) instead of release.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
profile=${PROFILE:-release}
rounds=${ROUNDS:-11}
n=${N:-5}
cargo build --profile "$profile" -q -p pgsel-core --example rank_calls
dir=${CARGO_TARGET_DIR:-target}/$profile/examples
bin=$dir/rank_calls
ms() { local a b; a=$(date +%s%N); "$@" >/dev/null; b=$(date +%s%N); echo $(( (b - a) / 1000000 )); }
median() { printf '%s\n' "$@" | sort -n | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }
count() { valgrind --tool=callgrind --callgrind-out-file=/dev/null "$@" 2>&1 | sed -n 's/.*Collected : \([0-9]*\).*/\1/p'; }
# All 25 grasps (the paths block six and stop other infeasible grasps earlier), then only
# the grasps feasible both ways (`common`: the paths' own cost).
for set in "" common; do
  on=(); off=()
  for _ in $(seq "$rounds"); do
    on+=("$(ms "$bin" $set "$n")")
    off+=("$(ms "$bin" no-paths $set "$n")")
  done
  m_on=$(median "${on[@]}"); m_off=$(median "${off[@]}")
  echo "scene (a) ${set:-all grasps}, $n rankings per run, $rounds runs each, alternated ($profile build)"
  echo "  with approach+retreat: median ${m_on} ms"
  echo "  without:               median ${m_off} ms"
  echo "  ratio with/without: $(awk -v a="$m_on" -v b="$m_off" 'BEGIN {printf "%.3f", a / b}')"
  if command -v valgrind >/dev/null 2>&1; then
    a0=$(count "$bin" $set 0); a2=$(count "$bin" $set 2)
    b0=$(count "$bin" no-paths $set 0); b2=$(count "$bin" no-paths $set 2)
    ia=$(( (a2 - a0) / 2 )); ib=$(( (b2 - b0) / 2 ))
    echo "  instructions per ranking: with $ia, without $ib, ratio $(awk -v a="$ia" -v b="$ib" 'BEGIN {printf "%.3f", a / b}')"
  fi
done
