#!/usr/bin/env bash
# Throughput and scaling of batches (docs/batch.md#throughput, issue 18): wall-clock
# medians on this machine, so compare the ratios printed, measured in one run.
#   1. grasp-samples/s of `pgsel rank` on scene (a), 1 and 2 threads (runs interleaved)
#   2. `rank-many` over 10 and N generated scenes (~25 grasps, 101 samples) on 2 threads:
#      scenes/s and peak RSS (/usr/bin/time -f %M)
#   3. cost against 10 / 100 / 1000 grasps and 50 / 500 samples: seconds per
#      grasp-sample (flat when the cost is linear in grasps x samples)
#   4. the Ray path (pgsel.distributed, a local 2-CPU cluster) against rank-many on the
#      same scenes (needs PGSEL_PYTHON with pgsel and ray installed)
# usage: benches/rank_many.sh [N=1000]   env: PGSEL_BIN (default target/release/pgsel),
#        PGSEL_PYTHON (default python3), REPS (default 5)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${PGSEL_BIN:-$root/target/release/pgsel}
py=${PGSEL_PYTHON:-python3}
n=${1:-1000}
reps=${REPS:-5}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
scene_a=$root/assets/scenes/cylinder_pick_place.yaml

median() { sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
secs() { /usr/bin/time -f %e "$@" 2>&1 >/dev/null | tail -1; }

echo "== 1. scene (a): 25 grasps x 101 samples = 2525 grasp-samples"
: >"$tmp/t1"; : >"$tmp/t2"
for _ in $(seq "$reps"); do
  secs "$bin" rank "$scene_a" --format json --threads 1 >>"$tmp/t1"
  secs "$bin" rank "$scene_a" --format json --threads 2 >>"$tmp/t2"
done
m1=$(median <"$tmp/t1"); m2=$(median <"$tmp/t2")
awk -v a="$m1" -v b="$m2" 'BEGIN { printf "1 thread: %.3f s (%.0f grasp-samples/s); 2 threads: %.3f s (%.0f grasp-samples/s); speed-up %.2f\n", a, 2525/a, b, 2525/b, a/b }'

echo "== 2. rank-many, 2 threads: 10 and $n scenes"
"$py" "$root/benches/batch_scenes.py" "$tmp/s10" --n 10
"$py" "$root/benches/batch_scenes.py" "$tmp/sN" --n "$n" --seed 2
for set in s10 sN; do
  count=$(ls "$tmp/$set" | wc -l)
  /usr/bin/time -f "%e %M" -o "$tmp/$set.time" "$bin" rank-many "$tmp/$set" --threads 2 --out "$tmp/$set.jsonl" 2>/dev/null || true
  read -r wall rss <"$tmp/$set.time"
  ok=$(grep -c '"status":"ok"' "$tmp/$set.jsonl" || true)
  awk -v c="$count" -v w="$wall" -v r="$rss" -v ok="$ok" 'BEGIN { printf "%d scenes (%d ok): %.2f s, %.1f scenes/s, peak RSS %.1f MB\n", c, ok, w, c/w, r/1024 }'
done

echo "== 3. seconds per grasp-sample (rank-many, 2 threads, 3 scenes each)"
for g in 10 100 1000; do
  for s in 50 500; do
    dt=$(awk -v s="$s" 'BEGIN { printf "%.17g", 3.0/(s-1) }')
    "$py" "$root/benches/batch_scenes.py" "$tmp/g${g}s$s" --n 3 --grasps "$g" --dt "$dt" --seed 3
    w=$(secs "$bin" rank-many "$tmp/g${g}s$s" --threads 2 --out "$tmp/g${g}s$s.jsonl")
    awk -v g="$g" -v s="$s" -v w="$w" 'BEGIN { printf "%5d grasps x %3d samples: %7.2f s for 3 scenes, %.2f us per grasp-sample\n", g, s, w, 1e6*w/(3*g*s) }'
  done
done

echo "== 4. Ray (local cluster, 2 CPUs) against rank-many on the same 100 scenes"
"$py" "$root/benches/batch_scenes.py" "$tmp/s100" --n 100 --seed 4
wr=$(secs "$bin" rank-many "$tmp/s100" --threads 2 --out "$tmp/s100.jsonl")
"$py" - "$tmp/s100" "$wr" <<'PY'
import glob, sys, time
t0 = time.perf_counter()
import ray
ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
import pgsel.distributed as pd
t1 = time.perf_counter()
scenes = sorted(glob.glob(sys.argv[1] + "/*.yaml"))
for batch in (4, 16):
    t2 = time.perf_counter()
    rows = list(pd.rank_many(scenes, batch_size=batch, cpus_per_task=2))
    t3 = time.perf_counter()
    ok = sum(r["status"] == "ok" for r in rows)
    print(f"ray batch_size={batch}: {t3 - t2:.2f} s for {len(rows)} scenes ({ok} ok), "
          f"{(t3 - t2) / float(sys.argv[2]):.2f}x rank-many's {float(sys.argv[2]):.2f} s "
          f"(ray.init {t1 - t0:.1f} s not included)")
ray.shutdown()
PY
