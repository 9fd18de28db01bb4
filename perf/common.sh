# Helpers sourced by the perf scripts, which run from the repository root.

# The commit as built (take it before the build, so edits made during a long run do not show),
# marked when tracked files have uncommitted changes.
commit_id() {
  echo "$(git rev-parse --short=12 HEAD)$(git diff --quiet || echo ' (with uncommitted changes)')"
}

# Takes the commit (before the build), builds the release binary and sets `commit` and `B`
# (the binary's path).
build_release() {
  commit=$(commit_id)
  cargo build --release -q
  B=target/release/phasetsp
}

# A new record folder perf/runs/<date>-<machine><suffix>, created; never an earlier one (a
# counter is added instead). Prints its path.
record_dir() {
  local out k
  out="perf/runs/$(date +%F)-$(hostname -s 2>/dev/null || echo machine)$1"
  if [ -e "$out" ]; then k=2; while [ -e "$out-$k" ]; do k=$((k + 1)); done; out="$out-$k"; fi
  mkdir -p "$out"
  echo "$out"
}

# The instance options of a phase-space instance name; fails (status 1) on any other name.
phase_args() {
  case "$1" in
    6d3-time) echo "--dim 6 --n 3 --cost time" ;;
    6d3-energy) echo "--dim 6 --n 3 --cost energy" ;;
    6d4-time) echo "--dim 6 --n 4 --cost time" ;;
    6d4rand-time) echo "--dim 6 --n 4 --grid random --seed 1 --cost time" ;;
    6d5-time) echo "--dim 6 --n 5 --cost time" ;;
    6d6-time) echo "--dim 6 --n 6 --cost time" ;;
    *) return 1 ;;
  esac
}

# The machine, for a record's README: CPU model and core count.
machine() {
  echo "$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores"
}
