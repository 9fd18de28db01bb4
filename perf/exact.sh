#!/usr/bin/env bash
# Proves optima with `solve --method bnb` (60 s limit each) on the TSPLIB instances of at most
# 71 nodes and on the 2D rectangular grids N = 4, 5, 6 (both costs), and records which succeed,
# their times, and the gap reached where they do not: perf/runs/<date>-<machine>-exact/.
set -euo pipefail
cd "$(dirname "$0")/.."
. perf/common.sh
limit=${1:-60}
commit=$(commit_id)
cargo build --release -q
B=target/release/phasetsp
out=$(record_dir -exact)
csv="$out/raw.csv"
echo "instance,objective,n,cost,lower_bound,optimal,seconds,known_optimum" > "$csv"
row() {
  python3 -c "import json,sys; r=json.load(sys.stdin); print('$1,%s,%d,%r,%r,%s,%.3f,$2' % (r['objective'], r['n'], r['cost'], r['lower_bound'], str(r['optimal']).lower(), r['seconds']))" >> "$csv"
}
for f in br17 ftv33 ftv35 p43 ftv44 ry48p ftv55 ftv64 ftv70; do
  opt=$(awk -v n=$f '$1==n {print $3}' tests/data/atsp/optima.tsv)
  $B solve --tsplib tests/data/atsp/$f.atsp --method bnb --time-limit "$limit" --json | row "$f" "$opt"
done
for n in 4 5 6; do
  for c in time energy; do
    $B solve --dim 2 --n $n --cost $c --method bnb --time-limit "$limit" --json | row "2d-n$n-$c" ""
  done
done
{
  echo "# Exact search record $(basename "$out")"
  echo
  echo "- command: \`perf/exact.sh $limit\` (solve --method bnb --time-limit $limit)"
  echo "- commit: $commit"
  echo "- CPU: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores"
  echo
  echo "| instance | n | cost | proven lower bound | optimal | seconds | known optimum |"
  echo "|---|---:|---:|---:|---|---:|---:|"
  tail -n +2 "$csv" | awk -F, '{printf "| %s | %s | %s | %s | %s | %s | %s |\n", $1, $3, $4, $5, $6, $7, $8}'
} > "$out/README.md"
cat "$out/README.md"
