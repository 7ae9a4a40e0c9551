#!/usr/bin/env bash
# Instructions per call (callgrind), a load-independent cost measure beside the
# criterion timings, on the bundled Panda: the dynamics algorithms, the collision field
# against 3 boxes (one warm-started sample), and a whole ranking of scene (a) on one
# thread.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
cargo build --release -q -p pgsel-core --example dyn_calls --example field_calls --example rank_calls
count() { valgrind --tool=callgrind --callgrind-out-file=/dev/null "$@" 2>&1 | sed -n 's/.*Collected : \([0-9]*\).*/\1/p'; }
per_call() { # label n command...
  local label=$1 n=$2; shift 2
  local a b
  a=$(count "$@" 0); b=$(count "$@" "$n")
  echo "$label $(( (b - a) / n ))"
}
for f in ${DYN_FUNCS-fk jacobians rnea rnea_payload crba effective_mass}; do
  per_call "$f" 20000 target/release/examples/dyn_calls "$f"
done
per_call field_sample 4000 target/release/examples/field_calls
per_call field_sample_cold 4000 target/release/examples/field_calls cold
per_call rank_scene_a 2 target/release/examples/rank_calls
