#!/usr/bin/env bash
# Records `phasetsp bound` (assignment and Lagrangian 1-arborescence bounds) on the phase-space
# instances of perf/run.sh with a given ascent step cap, into perf/runs/<date>-<machine>-bounds/
# {README.md,bounds.csv,summary.md}. run.sh's bounds.csv uses bound's defaults (10 s), under
# which the ascent at 4,097 nodes stops after a machine-dependent number of steps; a step cap
# that binds first gives the same bound on any machine.
#
# usage: perf/bounds.sh [--instances 6d3-time,6d3-energy,6d4-time,6d4rand-time] [--steps 400] [--time-limit 600]
set -euo pipefail
cd "$(dirname "$0")/.."
. perf/common.sh
instances=6d3-time,6d3-energy,6d4-time,6d4rand-time steps=400 limit=600
while [ $# -gt 0 ]; do
  case "$1" in
    --instances) instances=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --time-limit) limit=$2; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
build_release
out=$(record_dir -bounds)
csv="$out/bounds.csv"
echo "instance,instance_id,objective,assignment,lagrangian,lagrangian_steps,seconds" > "$csv"
for inst in ${instances//,/ }; do
  args=$(phase_args "$inst") || { echo "unknown instance $inst" >&2; exit 2; }
  # shellcheck disable=SC2086
  $B bound $args --steps "$steps" --time-limit "$limit" --json | python3 -c "
import json, sys
b = json.load(sys.stdin)
print('$inst,%s,%s,%r,%r,%s,%.3f' % (b['instance_id'], b.get('objective', 'path'), b['assignment'], b['lagrangian'], b['lagrangian_steps'], b['seconds']))" >> "$csv"
done
{
  echo "# Recorded run $(basename "$out")"
  echo
  echo "- command: \`perf/bounds.sh --instances $instances --steps $steps --time-limit $limit\`"
  echo "- commit: $commit"
  echo "- rustc: $(rustc --version)"
  echo "- CPU: $(machine)"
  echo "- bounds on the open-path objective; \`lagrangian_steps\` below the cap means the ascent stopped itself (step size gone) or hit the time limit (see seconds)."
} > "$out/README.md"
python3 - "$csv" > "$out/summary.md" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
print("| instance | assignment | Lagrangian | steps | seconds |")
print("|---|---|---|---|---|")
for r in rows:
    lag = r["lagrangian"]
    lag = "-" if lag == "None" else "%.3f" % float(lag)
    print("| %s | %.3f | %s | %s | %s |" % (r["instance"], float(r["assignment"]), lag, r["lagrangian_steps"], r["seconds"]))
EOF
cat "$out/summary.md"
