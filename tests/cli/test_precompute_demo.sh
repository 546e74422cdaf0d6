#!/usr/bin/env bash
# scripts/precompute-demo end to end on a tiny grid and lattice (the real sizes
# take minutes: docs/results.md, "Turn cache" has the timing command): a fresh cache dir
# gets one valid file per physical model at the demo's page and paper, and the pocket
# edition's spring-dihedral table (web/pocket.html); a second run (the second start of
# scripts/serve) computes nothing.
#   test_precompute_demo.sh PAGETURN_BIN
set -euo pipefail
bin=$1
root=$(cd "$(dirname "$0")/../.." && pwd)
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
export PAGETURN_BIN=$bin GRID=5x5 LATTICE=4x3
"$root/scripts/precompute-demo" "$dir/cache" 2> "$dir/first.log"
for model in $("$bin" models --served cache); do
  f="$dir/cache/${model}_0.15x0.22_5x5_office80_hinged-stack_4x3_band0.1-0.5.ptcache"
  if [[ ! -s "$f" ]]; then
    echo "FAIL: no cache file for $model"; cat "$dir/first.log"; exit 1
  fi
  grep -q "precompute $model 5x5 lattice 4x3: wrote" "$dir/first.log" || {
    echo "FAIL: $model was not computed by the first run"; cat "$dir/first.log"; exit 1; }
done
[[ -s "$dir/cache/spring-dihedral_0.11x0.178_5x5_bible40_hinged-stack_4x3_band0.1-0.5.ptcache" ]] || {
  echo "FAIL: no table for the pocket edition"; cat "$dir/first.log"; exit 1; }
ls "$dir/cache" | grep -q partial && { echo "FAIL: partial files left"; exit 1; }
"$root/scripts/precompute-demo" "$dir/cache" 2> "$dir/second.log"
if grep -q ": wrote" "$dir/second.log"; then
  echo "FAIL: the second run recomputed"; cat "$dir/second.log"; exit 1
fi
[[ $(grep -c "already cached" "$dir/second.log") == 5 ]] || {
  echo "FAIL: the second run did not find the five files"; cat "$dir/second.log"; exit 1; }
echo "precompute-demo: five tables on the first run, nothing recomputed on the second"
