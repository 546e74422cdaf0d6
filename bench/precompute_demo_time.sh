#!/usr/bin/env bash
# The whole demo precompute, timed from a fresh cache dir, beside the issue's
# target (scripts/serve's first start: under three minutes on this 2-core machine).
#   bench/precompute_demo_time.sh [PAGETURN_BIN]     (default build/release/pageturn)
# Any GRID / LATTICE / MODELS environment is passed on to scripts/precompute-demo.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
export PAGETURN_BIN=${1:-${PAGETURN_BIN:-$root/build/release/pageturn}}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
start=$(date +%s.%N)
"$root/scripts/precompute-demo" "$dir/cache" 2> "$dir/log"
end=$(date +%s.%N)
times > "$dir/times"  # the shell's, then its children's user and system time
times=$(tail -1 "$dir/times")
grep -E ": wrote|: warning|done in" "$dir/log" | sed 's/^precompute //'
awk -v s="$start" -v e="$end" -v cpu="$times" -v load="$(cut -d' ' -f1-3 /proc/loadavg)" 'BEGIN {
  w = e - s
  printf "demo precompute: %.1f s wall (CPU user/sys of the precompute: %s); target 180 s: %s; load average %s\n",
         w, cpu, (w < 180 ? "met" : "NOT met"), load
}'
