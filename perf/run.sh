#!/usr/bin/env bash
# Runs phasetsp and its peers (LKH-3 via elkai, fast-tsp, OR-Tools) on the same instances and
# budgets, alternating solvers within every (budget, seed) so that machine drift hits all of
# them, and records perf/runs/<date>-<machine>/{README.md,raw.csv,bounds.csv,summary.md}.
#
# usage: perf/run.sh [--budgets 1,10,60] [--seeds 1,2,3] [--instances LIST] [--peers lkh,fasttsp,ortools]
#   LIST: comma-separated among 6d3-time, 6d3-energy, 6d4-time, 6d4rand-time and TSPLIB names
#   (ftv33, ... from tests/data/atsp); default: all.
set -euo pipefail
cd "$(dirname "$0")/.."
. perf/common.sh
budgets=1,10,60 seeds=1,2,3 peers=lkh,fasttsp,ortools
instances=6d3-time,6d3-energy,6d4-time,6d4rand-time,br17,ftv33,ftv35,p43,ftv44,ry48p,ftv55,ftv64,ftv70,kro124p,ftv170,rbg323,rbg443
while [ $# -gt 0 ]; do
  case "$1" in
    --budgets) budgets=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --instances) instances=$2; shift 2 ;;
    --peers) peers=$2; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
[ -x perf/peers/.venv/bin/python ] || perf/peers/install.sh
# The commit as built: taken before the build, so edits made during a long run do not show.
build_release
PY=perf/peers/.venv/bin/python
out=$(record_dir "")
mkdir -p "$out/instances"
raw="$out/raw.csv"
echo "instance,objective,solver,budget,seed,cost,seconds,status" > "$raw"
echo "instance,objective,assignment,lagrangian,seconds" > "$out/bounds.csv"
for inst in ${instances//,/ }; do
  if args=$(phase_args "$inst"); then obj=path; else args=""; obj=tour; fi
  f="$out/instances/$inst.atsp"
  if [ -n "$args" ]; then $B matrix $args --tsplib-out "$f"; else cp "tests/data/atsp/$inst.atsp" "$f"; fi
  $B bound --tsplib "$f" --objective $obj --json | $PY -c "import json,sys; b=json.load(sys.stdin); print('$inst,$obj,%r,%r,%.3f' % (b['assignment'], b['lagrangian'], b['seconds']))" >> "$out/bounds.csv"
  for b in ${budgets//,/ }; do
    for s in ${seeds//,/ }; do
      for t in 2 1; do
        $B solve --tsplib "$f" --objective $obj --method ils --time-limit "$b" --seed "$s" --threads $t --json \
          | $PY -c "import json,sys; r=json.load(sys.stdin); print('$inst,$obj,phasetsp-${t}t,$b,$s,%r,%.3f,ok' % (r['cost'], r['seconds']))" >> "$raw"
      done
      $PY perf/peers/peers.py "$f" --objective $obj --peers "$peers" --budgets "$b" --seeds "$s" --instance "$inst" >> "$raw"
    done
  done
done
{
  echo "# Recorded run $(basename "$out")"
  echo
  echo "- command: \`perf/run.sh --budgets $budgets --seeds $seeds --instances $instances --peers $peers\`"
  echo "- commit: $commit"
  echo "- rustc: $(rustc --version)"
  echo "- peers: $($PY -m pip freeze 2>/dev/null | grep -Ei '^(elkai|fast.tsp|ortools)=' | tr '\n' ' ')"
  echo "- CPU: $(machine)"
  echo "- phasetsp-2t uses both cores (one ILS run per thread); phasetsp-1t, LKH and OR-Tools use one; fast-tsp its default (max_threads=1)."
  echo "- every cost is recomputed in floating point from the returned order (exact cost model)."
} > "$out/README.md"
$PY perf/summarize.py "$out" > "$out/summary.md"
cat "$out/summary.md"
