#!/usr/bin/env bash
# Records `phasetsp compare` (every method against random sampling with the paper's Z
# statistics) at equal wall time and at equal arc-cost lookups, into
# perf/runs/<date>-<machine>-compare/{README.md,rows.csv,summary.md,<instance>-<budget>.json}.
#
# usage: perf/compare.sh [--instances 6d3-time,6d3-energy] [--budgets 1,10] [--evaluations 100000000]
#                        [--methods nn,2opt,oropt,ils] [--seed 1]
#   instances: 6d3-time, 6d3-energy, 6d4-time, 6d4rand-time or a TSPLIB name from tests/data/atsp.
#   budgets: wall-clock seconds per method; evaluations: one equal-lookups table per instance
#   (0: none).
set -euo pipefail
cd "$(dirname "$0")/.."
. perf/common.sh
instances=6d3-time,6d3-energy budgets=1,10 evaluations=100000000 methods=nn,2opt,oropt,ils seed=1
while [ $# -gt 0 ]; do
  case "$1" in
    --instances) instances=$2; shift 2 ;;
    --budgets) budgets=$2; shift 2 ;;
    --evaluations) evaluations=$2; shift 2 ;;
    --methods) methods=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
build_release
out=$(record_dir -compare)
csv="$out/rows.csv"
echo "instance,budget,method,count,mean,min,max,sd,z,z_min,z_max,p_c,evaluations,seconds" > "$csv"
for inst in ${instances//,/ }; do
  args=$(phase_args "$inst") || args="--tsplib tests/data/atsp/$inst.atsp"
  runs=""
  for b in ${budgets//,/ }; do runs="$runs seconds:$b"; done
  [ "$evaluations" != 0 ] && runs="$runs evaluations:$evaluations"
  for r in $runs; do
    kind=${r%%:*} value=${r#*:}
    flag=$([ "$kind" = seconds ] && echo --budget || echo --evaluations)
    json="$out/$inst-$kind-$value.json"
    # shellcheck disable=SC2086
    $B compare $args $flag "$value" --methods "$methods" --seed "$seed" --json > "$json"
    python3 - "$json" "$inst" "$kind=$value" >> "$csv" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
for r in c["rows"]:
    cells = [r[k] for k in ("count", "mean", "min", "max", "sd", "z", "z_min", "z_max", "p_c", "evaluations", "seconds")]
    print(",".join([sys.argv[2], sys.argv[3], r["method"]] + ["" if v is None else repr(v) for v in cells]))
PY
  done
done
{
  echo "# Recorded run $(basename "$out")"
  echo
  echo "- command: \`perf/compare.sh --instances $instances --budgets ${budgets:-\"\"} --evaluations $evaluations --methods $methods --seed $seed\`"
  echo "- commit: $commit"
  echo "- rustc: $(rustc --version)"
  echo "- CPU: $(machine)"
  echo "- one \`compare\` per instance and budget, every method with the same budget on the same seed; Z = (mean - mean_sample) / sd_sample, Z' = (min - min_sample) / sd_sample, Z'' = (max - min_sample) / sd_sample. Under an evaluation budget the seconds are what it took."
} > "$out/README.md"
python3 - "$csv" > "$out/summary.md" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
f = lambda v, p=3: "" if v == "" else f"{float(v):.{p}f}"
for key in dict.fromkeys((r["instance"], r["budget"]) for r in rows):
    print(f"### {key[0]}, {key[1].replace('=', ' ')}\n")
    print("| method | count | mean | min | max | sd | Z | Z' | Z'' | seconds |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        if (r["instance"], r["budget"]) == key:
            print(f"| {r['method']} | {r['count']} | {f(r['mean'])} | {f(r['min'])} | {f(r['max'])} | {f(r['sd'])} | {f(r['z'], 1)} | {f(r['z_min'], 1)} | {f(r['z_max'], 1)} | {f(r['seconds'], 2)} |")
    print()
PY
cat "$out/summary.md"
