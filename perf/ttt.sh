#!/usr/bin/env bash
# Time to target: how long phasetsp's ILS needs to reach a cost (every run stops at the first
# path at or below it: `solve --target`), per seed, under a time limit that caps runs that do
# not get there. Records perf/runs/<date>-<machine>-ttt/{README.md,raw.csv,summary.md}.
#
# usage: perf/ttt.sh [--instance 6d3-time] [--target 697.957] [--limit 60] [--seeds 1,2,3] [--threads 2]
#                    [--bin PATH]
#   instance: 6d3-time, 6d3-energy, 6d4-time, 6d4rand-time or a TSPLIB name from tests/data/atsp.
#   bin: another phasetsp binary (an earlier commit's build, for a side-by-side run); default:
#   this tree's release build.
set -euo pipefail
cd "$(dirname "$0")/.."
. perf/common.sh
inst=6d3-time target=697.957 limit=60 seeds=1,2,3 threads=2 bin=
while [ $# -gt 0 ]; do
  case "$1" in
    --instance) inst=$2; shift 2 ;;
    --target) target=$2; shift 2 ;;
    --limit) limit=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --bin) bin=$2; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
if [ -n "$bin" ]; then
  B=$bin
  commit="binary $bin ($("$B" --version))"
else
  build_release
fi
args=$(phase_args "$inst") || args="--tsplib tests/data/atsp/$inst.atsp"
out=$(record_dir -ttt)
raw="$out/raw.csv"
echo "instance,target,limit,threads,seed,cost,seconds,reached" > "$raw"
for s in ${seeds//,/ }; do
  # shellcheck disable=SC2086
  $B solve $args --method ils --target "$target" --time-limit "$limit" --threads "$threads" --seed "$s" --json \
    | python3 -c "import json,sys; r=json.load(sys.stdin); print('$inst,$target,$limit,$threads,$s,%r,%.3f,%s' % (r['cost'], r['seconds'], str(r['target_reached']).lower()))" >> "$raw"
done
{
  echo "# Recorded run $(basename "$out")"
  echo
  echo "- command: \`perf/ttt.sh --instance $inst --target $target --limit $limit --seeds $seeds --threads $threads${bin:+ --bin $bin}\`"
  echo "- commit: $commit"
  echo "- rustc: $(rustc --version)"
  echo "- CPU: $(machine)"
  echo "- one ILS run per thread; every run stops when one of them reaches the target (\`solve --target\`) or at the limit."
} > "$out/README.md"
python3 - "$raw" > "$out/summary.md" <<'PY'
import csv, statistics as st, sys
rows = list(csv.DictReader(open(sys.argv[1])))
t = [float(r["seconds"]) for r in rows if r["reached"] == "true"]
r0 = rows[0]
print(f"| instance | target | limit s | threads | runs | reached | mean s | median s | min s | max s |")
print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
fmt = lambda f: f"{f(t):.2f}" if t else "-"
print(f"| {r0['instance']} | {r0['target']} | {r0['limit']} | {r0['threads']} | {len(rows)} | {len(t)} | {fmt(st.mean)} | {fmt(st.median)} | {fmt(min)} | {fmt(max)} |")
PY
cat "$out/summary.md"
