#!/usr/bin/env bash
# Pinocchio's C++ library timed on a URDF: builds benches/peers/pin_bench.cpp and runs it.
# Prints `nq N` and the nanoseconds per call of forward kinematics (fk_ns), all joint
# Jacobians (jacobians_ns), RNEA (rnea_ns) and CRBA (crba_ns): 2000 random states within
# the joint limits, 1,000 passes over them, each timed on its own, the median pass
# (criterion's statistic on pgsel's side, the median of short samples; PIN_BENCH_STAT=min:
# the fastest pass).
# See the comment at the top of pin_bench.cpp for the details of the protocol.
#
# usage: benches/peers/pin_bench.sh URDF [LAST_CHAIN_JOINT_INDEX | --tip LINK]
#   joints numbered above LAST_CHAIN_JOINT_INDEX (Pinocchio's numbering, 1 = the first
#   URDF joint) are locked at 0; e.g. `assets/robots/panda/panda.urdf 7`. With
#   `--tip LINK` every joint off the root-to-LINK path is locked at 0 (pgsel's model
#   with TCP LINK); e.g. `.../baxter.urdf --tip left_hand`.
#
# Needs python3 (with the venv module) and g++. The first run makes a virtualenv
# (PIN_BENCH_VENV, default ~/.cache/pgsel/pin-bench-venv) and installs Pinocchio's PyPI
# wheel into it (PIN_BENCH_PIN, default pin==4.1.0, the version the tests compare
# against), plus the Eigen and urdfdom headers as cmeel packages; the C++ library and
# headers inside those wheels are what the peer compiles and links against. The binary
# is kept in the venv and rebuilt when pin_bench.cpp is newer.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
if [ $# -lt 1 ]; then
  echo "usage: $0 URDF [LAST_CHAIN_JOINT_INDEX | --tip LINK]" >&2
  exit 2
fi
venv=${PIN_BENCH_VENV:-${XDG_CACHE_HOME:-$HOME/.cache}/pgsel/pin-bench-venv}
pin_req=${PIN_BENCH_PIN:-pin==4.1.0}
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c 'import pinocchio' 2>/dev/null; then
  mkdir -p "$(dirname "$venv")"
  python3 -m venv "$venv"
  "$venv/bin/python" -m pip install -q --upgrade pip
  "$venv/bin/python" -m pip install -q "$pin_req" cmeel-eigen cmeel-urdfdom-headers
fi
prefix=$("$venv/bin/python" -c 'import cmeel, pathlib; print(pathlib.Path(cmeel.__file__).parent.parent / "cmeel.prefix")')
bin=$venv/pgsel_pin_bench
if [ ! -x "$bin" ] || [ "$here/pin_bench.cpp" -nt "$bin" ]; then
  # The prebuilt library is compiled without -march=native; building the peer with it
  # would change Eigen's alignment assumptions across the library boundary (crashes).
  # The BOOST_* and PINOCCHIO_* macros match the ones the wheel's library was built with.
  g++ -std=c++17 -O3 -DNDEBUG \
    -DPINOCCHIO_WITH_URDFDOM -DPINOCCHIO_URDFDOM_TYPEDEF_SHARED_PTR \
    -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION \
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_MPL_LIMIT_LIST_SIZE=30 \
    -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 -DBOOST_FUSION_INVOKE_MAX_ARITY=12 \
    -I"$prefix/include" -I"$prefix/include/eigen3" \
    -I"$prefix/include/urdfdom_headers" -I"$prefix/include/urdfdom" \
    "$here/pin_bench.cpp" -o "$bin.tmp" \
    -L"$prefix/lib" -Wl,-rpath,"$prefix/lib" \
    -lpinocchio_parsers -lpinocchio_default -lurdfdom_model \
    -lboost_filesystem -lboost_serialization
  mv "$bin.tmp" "$bin"
fi
exec "$bin" "$@"
