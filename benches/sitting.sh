#!/usr/bin/env bash
# Every speed table of docs/performance.md in one sitting, one after the other, so that
# all the ratios come from the same machine state (these machines drift by 20-30 %
# between sittings):
#
#   1. rigid-body algorithms per robot against Pinocchio's C++ library
#      (benches/compare_pinocchio.sh --robots, RUNS runs, default 3);
#   2. hull pairs against coal's C++ library (benches/peers/coal_bench.sh --compare);
#   3. the collision field per sample, both Pandas (cargo bench --bench collision -- field/);
#   4. whole rankings per grasp-sample, bundled and mesh Panda (cargo bench --bench rank --
#      rank_mesh_panda);
#   5. whole processes against the Python peer (benches/peer/compare.py).
#
# usage: benches/sitting.sh [OUT_DIR]     (default: a new directory under /tmp)
# Environment: PGSEL_VENV = the test virtualenv with pin, coal, example-robot-data and
# pyyaml (default .venv, as scripts/test makes it); SKIP = space-separated numbers of
# tables to leave out; RUNS as in compare_pinocchio.sh. About 30 minutes on a quiet
# 2-core machine (the release build and the benches' builds included). Each table's full
# output is kept in OUT_DIR/N-*.log; the tables are printed as they finish.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
out=${1:-$(mktemp -d "${TMPDIR:-/tmp}/pgsel-sitting.XXXXXX")}
mkdir -p "$out"
venv=${PGSEL_VENV:-$root/.venv}
py=$venv/bin/python
# example-robot-data 6 (cmeel) has no importable top-level module: ask its metadata.
if ! "$py" -c "import importlib.metadata as m, pinocchio, coal, yaml; m.distribution('example-robot-data')" 2>/dev/null; then
  echo "sitting.sh: $py lacks pin, coal, pyyaml or example-robot-data (make it with scripts/test, or set PGSEL_VENV)" >&2
  exit 2
fi
share=$("$py" -c "import importlib.metadata as m; print(m.distribution('example-robot-data').locate_file('cmeel.prefix/share'))")
export PGSEL_ERD_DIR=$share/example-robot-data
export ROS_PACKAGE_PATH=$share
export PGSEL_VENV=$venv
export PATH=$venv/bin:$PATH
skip=" ${SKIP:-} "
want() { [[ $skip != *" $1 "* ]]; }
stamp() { date -u +%H:%M:%S; }
echo "sitting: $(git rev-parse --short HEAD) on $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), logs in $out"

cargo build -q --release -p pgsel-cli
if want 1; then
  echo "== 1. per-robot rigid-body algorithms vs Pinocchio ($(stamp))"
  benches/compare_pinocchio.sh --robots 2>&1 | tee "$out/1-pinocchio.log" | sed -n '/^per robot/,$p'
fi
if want 2; then
  echo "== 2. hull pairs vs coal ($(stamp))"
  benches/peers/coal_bench.sh --compare "$PGSEL_ERD_DIR" 2>&1 | tee "$out/2-coal.log" | tail -n 12
fi
if want 3; then
  echo "== 3. collision field per sample ($(stamp))"
  cargo bench -q -p pgsel-core --bench collision -- --noplot field/ 2>&1 | tee "$out/3-field.log" \
    | grep -E '^field/|time:' | paste - - | awk '{print $1, $4, $5, $6, $7}'
fi
if want 4; then
  echo "== 4. whole rankings per grasp-sample ($(stamp))"
  cargo bench -q -p pgsel-core --bench rank -- --noplot rank_mesh_panda 2>&1 | tee "$out/4-rank.log" \
    | grep -E 'per grasp-sample|^rank_mesh_panda|time:'
fi
if want 5; then
  echo "== 5. whole processes vs the Python peer ($(stamp))"
  "$py" benches/peer/compare.py --pgsel "${CARGO_TARGET_DIR:-$root/target}/release/pgsel" --python "$py" 2>&1 | tee "$out/5-peer.log"
fi
echo "sitting done ($(stamp)), load $(cut -d' ' -f1-3 /proc/loadavg); logs in $out"
