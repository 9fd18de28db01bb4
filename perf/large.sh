#!/usr/bin/env bash
# Large instances, phasetsp alone (at 15,625 points a peer's set-up alone takes far longer than
# these budgets: LKH-3's preprocessing was about 115 s at 4,097 points): best cost and wall
# time of `solve --method ils` per budget and seed, optionally beside another build
# (`--bin`, alternating within every (budget, seed)), and the lower bound of `phasetsp bound`.
# Records perf/runs/<date>-<machine>-large/{README.md,raw.csv,summary.md}.
#
# usage: perf/large.sh [--instance 6d5-time] [--budgets 10,30] [--seeds 1,2,3] [--threads 2]
#                      [--bin PATH] [--bound-limit 300]
#   instance: a phase-space name of perf/common.sh (6d5-time: 15,625 points; 6d6-time: 46,656,
#   whose f64 matrix takes 17.4 GB).
#   bound-limit 0: no bound (at 46,656 points its four matrices do not fit in 24 GB).
set -euo pipefail
cd "$(dirname "$0")/.."
. perf/common.sh
inst=6d5-time budgets=10,30 seeds=1,2,3 threads=2 bin= bound_limit=300
while [ $# -gt 0 ]; do
  case "$1" in
    --instance) inst=$2; shift 2 ;;
    --budgets) budgets=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --bin) bin=$2; shift 2 ;;
    --bound-limit) bound_limit=$2; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
build_release
args=$(phase_args "$inst") || { echo "unknown instance $inst" >&2; exit 2; }
out=$(record_dir -large)
raw="$out/raw.csv"
echo "instance,build,budget,seed,threads,cost,seconds" > "$raw"
builds="this"
[ -n "$bin" ] && builds="this other"
for b in ${budgets//,/ }; do
  for s in ${seeds//,/ }; do
    for which in $builds; do
      exe=$B
      [ "$which" = other ] && exe=$bin
      # shellcheck disable=SC2086
      $exe solve $args --method ils --time-limit "$b" --seed "$s" --threads "$threads" --json \
        | python3 -c "import json,sys; r=json.load(sys.stdin); print('$inst,$which,$b,$s,$threads,%r,%.3f' % (r['cost'], r['seconds']))" >> "$raw"
    done
  done
done
echo "assignment,lagrangian,steps,seconds" > "$out/bound.csv"
if [ "$bound_limit" != 0 ]; then
  # shellcheck disable=SC2086
  $B bound $args --time-limit "$bound_limit" --json \
    | python3 -c "import json,sys; b=json.load(sys.stdin); print('%r,%r,%d,%.1f' % (b['assignment'], b['lagrangian'], b['lagrangian_steps'], b['seconds']))" >> "$out/bound.csv"
fi
{
  echo "# Recorded run $(basename "$out")"
  echo
  echo "- command: \`perf/large.sh --instance $inst --budgets $budgets --seeds $seeds --threads $threads${bin:+ --bin $bin} --bound-limit $bound_limit\`"
  echo "- commit (build \"this\"): $commit"
  [ -n "$bin" ] && echo "- build \"other\": $bin ($("$bin" --version))"
  echo "- rustc: $(rustc --version)"
  echo "- CPU: $(machine)"
  echo "- seconds: the solve's own wall time (set-up included, the cost matrix's build not)."
} > "$out/README.md"
python3 - "$raw" "$out/bound.csv" > "$out/summary.md" <<'PY'
import csv, statistics as st, sys
rows = list(csv.DictReader(open(sys.argv[1])))
b = next(csv.DictReader(open(sys.argv[2])), None)
lb = max(float(b["assignment"]), float(b["lagrangian"])) if b else None
if b:
    print(f"Lower bound {lb:.3f} (assignment {float(b['assignment']):.3f}, Lagrangian {float(b['lagrangian']):.3f} after {b['steps']} steps, {b['seconds']} s).")
else:
    print("No bound computed (`--bound-limit 0`).")
print()
print("| instance | build | budget s | runs | mean cost | best | gap to bound | mean s | max s |")
print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
keys = sorted({(r["instance"], r["build"], float(r["budget"])) for r in rows}, key=lambda k: (k[2], k[1] != "this"))
for inst, build, budget in keys:
    rs = [r for r in rows if (r["instance"], r["build"], float(r["budget"])) == (inst, build, budget)]
    c = [float(r["cost"]) for r in rs]
    s = [float(r["seconds"]) for r in rs]
    print(f"| {inst} | {build} | {budget:g} | {len(rs)} | {st.mean(c):.3f} | {min(c):.3f} | {f'{100 * (st.mean(c) - lb) / lb:.2f}%' if lb else '-'} | {st.mean(s):.2f} | {max(s):.2f} |")
PY
cat "$out/summary.md"
