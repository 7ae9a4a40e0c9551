#!/usr/bin/env bash
# Issue 2's benchmark table: pgsel (criterion) vs Pinocchio's C++ library
# (benches/peers/pin_bench.sh, same URDF, same sitting) and the `k` crate.
# usage: benches/compare_pinocchio.sh      (takes ~2 minutes; the first run also builds
#        the Pinocchio peer, see benches/peers/pin_bench.sh)
# PIN_BENCH=path overrides the peer script (same arguments and output format).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
peer=${PIN_BENCH:-$root/benches/peers/pin_bench.sh}
export CRITERION_DIR=${CARGO_TARGET_DIR:-$root/target}/criterion
cargo bench -p pgsel-core --bench dynamics -- --noplot >/tmp/pgsel-bench-dynamics.log 2>&1
"$peer" "$root/assets/robots/panda/panda.urdf" 7 >/tmp/pgsel-bench-pin.txt
python3 - <<'PY'
import json, os
def med(group, name):
    p = os.path.join(os.environ["CRITERION_DIR"], group, name, "new", "estimates.json")
    return json.load(open(p))["median"]["point_estimate"] if os.path.exists(p) else None
pin = dict(l.split() for l in open("/tmp/pgsel-bench-pin.txt") if l.strip())
rows = [("FK", "fk", "fk_ns", "fk"), ("Jacobians (all joints)", "jacobians", "jacobians_ns", None),
        ("TCP Jacobian", "jacobian_tcp", None, "jacobian_tcp"), ("RNEA", "rnea", "rnea_ns", None),
        ("RNEA + payload", "rnea_payload", None, None), ("CRBA", "crba", "crba_ns", None),
        ("effective mass", "effective_mass", None, None)]
print(f"{'function':24} {'pgsel ns':>9} {'Pinocchio ns':>13} {'× vs pin':>9} {'k ns':>9} {'× vs k':>8}")
for label, ours, pk, kk in rows:
    a = med("pgsel", ours)
    p = float(pin[pk]) if pk and pk in pin else None
    k = med("k", kk) if kk else None
    f = lambda x: f"{x:9.1f}" if x is not None else f"{'—':>9}"
    r = lambda x: f"{x / a:8.2f}×" if x is not None and a else f"{'—':>9}"
    print(f"{label:24} {f(a)} {f(p):>13} {r(p)} {f(k)} {r(k)}")
PY
