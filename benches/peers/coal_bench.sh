#!/usr/bin/env bash
# coal's C++ library timed on the pair queries of benches/collision.rs (`pair/hull_box`,
# `pair/hull_hull`): builds benches/peers/coal_bench.cpp and runs it on a mesh. Prints
# the hull's vertex count and the nanoseconds per query warm (coal's cached GJK guess
# and support hints carried from query to query) and cold; see the comment at the top
# of coal_bench.cpp for the protocol.
#
# usage: benches/peers/coal_bench.sh MESH_FILE [GJK_TOLERANCE]
#   e.g. the example-robot-data Panda's link3.stl (what benches/collision.rs hulls).
#
# With --compare (first argument), runs pgsel's criterion `pair/hull_*` benchmarks too,
# in the same sitting, then coal at each GJK tolerance given (default: coal's own 1e-6,
# and 1e-10 as in tests/fixtures/generate_coal.py; pgsel's GJK stops within 1e-12), and
# prints both medians and the ratio coal / pgsel per query:
#   benches/peers/coal_bench.sh --compare ERD_DIR [GJK_TOLERANCE...]
# ERD_DIR: example-robot-data's directory (the one holding robots/), as PGSEL_ERD_DIR.
# CARGO_TARGET_DIR is honoured (criterion's estimates are read from it).
#
# Needs python3 (with the venv module) and g++. The first run makes a virtualenv
# (COAL_BENCH_VENV, default ~/.cache/pgsel/coal-bench-venv) and installs coal's PyPI
# wheel into it (COAL_BENCH_COAL, default coal==3.0.3, the version the tests compare
# against) plus Eigen's headers as a cmeel package; the C++ library and headers inside
# those wheels are what the peer compiles and links against. The binary is kept in the
# venv and rebuilt when coal_bench.cpp is newer.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
if [ $# -lt 1 ]; then
  echo "usage: $0 MESH_FILE [GJK_TOLERANCE] | $0 --compare ERD_DIR [GJK_TOLERANCE]" >&2
  exit 2
fi
venv=${COAL_BENCH_VENV:-${XDG_CACHE_HOME:-$HOME/.cache}/pgsel/coal-bench-venv}
coal_req=${COAL_BENCH_COAL:-coal==3.0.3}
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c 'import coal' 2>/dev/null; then
  mkdir -p "$(dirname "$venv")"
  python3 -m venv "$venv"
  "$venv/bin/python" -m pip install -q --upgrade pip
  "$venv/bin/python" -m pip install -q "$coal_req" cmeel-eigen
fi
prefix=$("$venv/bin/python" -c 'import cmeel, pathlib; print(pathlib.Path(cmeel.__file__).parent.parent / "cmeel.prefix")')
bin=$venv/pgsel_coal_bench
if [ ! -x "$bin" ] || [ "$here/coal_bench.cpp" -nt "$bin" ]; then
  # As for pin_bench: no -march=native (the wheel's library is built without it, and
  # Eigen's alignment assumptions must match across the library boundary).
  g++ -std=c++17 -O3 -DNDEBUG -DCOAL_HAS_QHULL \
    -I"$prefix/include" -I"$prefix/include/eigen3" \
    "$here/coal_bench.cpp" -o "$bin.tmp" \
    -L"$prefix/lib" -Wl,-rpath,"$prefix/lib" -lcoal
  mv "$bin.tmp" "$bin"
fi
if [ "$1" != "--compare" ]; then
  exec "$bin" "$@"
fi
erd=${2:?"usage: $0 --compare ERD_DIR [GJK_TOLERANCE...]"}
shift 2
tols=("$@")
[ ${#tols[@]} -gt 0 ] || tols=(1e-6 1e-10)
mesh=$(find "$erd" -path '*robots/panda_description/meshes/collision/link3.stl' | head -1)
[ -n "$mesh" ] || { echo "no panda_description/meshes/collision/link3.stl under $erd" >&2; exit 1; }
root=$(cd "$here/../.." && pwd)
target=${CARGO_TARGET_DIR:-$root/target}
# coal before and after pgsel's benchmarks (each figure the better of the two), so
# that a change of machine load during the sitting does not favour pgsel.
declare -A before
for tol in "${tols[@]}"; do before[$tol]=$("$bin" "$mesh" "$tol"); done
(cd "$root" && PGSEL_ERD_DIR="$erd" CARGO_TARGET_DIR="$target" \
  cargo bench -q -p pgsel-core --bench collision -- 'pair/hull_' >/dev/null 2>&1)
for tol in "${tols[@]}"; do
  after=$("$bin" "$mesh" "$tol")
  echo "coal gjk_tolerance $tol ($(echo "$after" | grep hull_vertices))"
  python3 - "$target/criterion" "${before[$tol]}" "$after" <<'EOF'
import json, pathlib, sys
crit = pathlib.Path(sys.argv[1])
runs = [dict(l.split() for l in out.splitlines()) for out in sys.argv[2:4]]
print(f"{'pair':<16}{'pgsel ns':>10}{'coal ns':>10}{'coal/pgsel':>12}")
for pair in ["hull_box", "hull_hull"]:
    for mode in ["warm", "cold"]:
        # criterion's directory for `pair/hull_box/warm` is `pair/hull_box_warm`
        est = json.loads((crit / "pair" / f"{pair}_{mode}" / "new" / "estimates.json").read_text())
        ours = est["median"]["point_estimate"]
        theirs = min(float(r[f"{pair}_{mode}_ns"]) for r in runs)
        print(f"{pair + '/' + mode:<16}{ours:>10.1f}{theirs:>10.1f}{theirs / ours:>11.2f}x")
EOF
done
