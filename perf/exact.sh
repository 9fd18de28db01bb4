#!/usr/bin/env bash
# Proves optima with `solve --method bnb` (60 s limit each) on the 13 TSPLIB instances, the 2D
# rectangular grids N = 4, 6, 8, 10, 12 and the 6D N = 2 grid (both costs), once with each node
# bound (`--node-bound assignment`, then `both`, side by side), and records which succeed, their
# times, and the gap reached where they do not: perf/runs/<date>-<machine>-exact/.
set -euo pipefail
cd "$(dirname "$0")/.."
. perf/common.sh
limit=${1:-60}
build_release
out=$(record_dir -exact)
csv="$out/raw.csv"
echo "instance,node_bound,objective,n,cost,lower_bound,optimal,seconds,known_optimum" > "$csv"
row() {
  python3 -c "import json,sys; r=json.load(sys.stdin); print('$1,$2,%s,%d,%r,%r,%s,%.3f,$3' % (r['objective'], r['n'], r['cost'], r['lower_bound'], str(r['optimal']).lower(), r['seconds']))" >> "$csv"
}
for f in br17 ftv33 ftv35 p43 ftv44 ry48p ftv55 ftv64 ftv70 kro124p ftv170 rbg323 rbg443; do
  opt=$(awk -v n=$f '$1==n {print $3}' tests/data/atsp/optima.tsv)
  for nb in assignment both; do
    $B solve --tsplib tests/data/atsp/$f.atsp --method bnb --node-bound $nb --time-limit "$limit" --json | row "$f" $nb "$opt"
  done
done
for g in "2 4" "2 6" "2 8" "2 10" "2 12" "6 2"; do
  set -- $g
  for c in time energy; do
    for nb in assignment both; do
      $B solve --dim $1 --n $2 --cost $c --method bnb --node-bound $nb --time-limit "$limit" --json | row "${1}d-n$2-$c" $nb ""
    done
  done
done
{
  echo "# Exact search record $(basename "$out")"
  echo
  echo "- command: \`perf/exact.sh $limit\` (solve --method bnb --time-limit $limit)"
  echo "- commit: $commit"
  echo "- CPU: $(machine)"
  echo
  echo "| instance | node bound | n | cost | proven lower bound | optimal | seconds | known optimum |"
  echo "|---|---|---:|---:|---:|---|---:|---:|"
  tail -n +2 "$csv" | awk -F, '{printf "| %s | %s | %s | %s | %s | %s | %s | %s |\n", $1, $2, $4, $5, $6, $7, $8, $9}'
} > "$out/README.md"
cat "$out/README.md"
