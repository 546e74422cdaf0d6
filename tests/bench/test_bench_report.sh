#!/usr/bin/env bash
# scripts/bench-report --tiny into a scratch directory, then its output checked:
# every model has a row, every error is finite and non-negative, the
# reference's own change (one more refinement, a tighter tolerance) on the
# poses it has settled on is below every other model's error there, the plot is an SVG with the families in it, and
# the report names its command, commit and load average.
set -euo pipefail
binary_dir=${1:?usage: test_bench_report.sh BINARY_DIR}
root="$(cd "$(dirname "$0")/../.." && pwd)"
out=$(mktemp -d /tmp/pageturn-bench-report.XXXXXX)
trap 'rm -rf "$out"' EXIT
PAGETURN_BINARY_DIR=$binary_dir "$root/scripts/bench-report" --tiny --out "$out"
python3 - "$out" <<'PY'
import csv, math, sys
out = sys.argv[1]
rows = list(csv.DictReader(open(f"{out}/results/turn-error.csv")))
models = {r["model"] for r in rows}
want = {"peel2d", "peel3d", "cylinder", "cone", "spring-basic", "spring-bend",
        "spring-dihedral", "fem-shell"}
assert want <= models, f"models without a row: {want - models}"
assert any(r["family"] == "served" for r in rows), "no served row"
for r in rows:
    for k in ("cpu_median_us", "cpu_p95_us", "rms_mm", "max_mm", "all_max_mm"):
        v = float(r[k])
        assert math.isfinite(v) and v >= 0, f"{r['model']} {r['configuration']}: {k} = {v}"
    assert float(r["cpu_p95_us"]) >= float(r["cpu_median_us"]), r
    if r["flat"] != "1":
        assert int(r["compared"]) > 0, f"{r['model']} {r['configuration']}: nothing compared"
ref = [float(r["rms_mm"]) for r in rows
       if r["family"] == "reference" and not r["configuration"].endswith("every pose")]
assert len(ref) == 2, ref
assert 0 < int(rows[0]["reference_judged"]) and int(rows[0]["reference_unsettled"]) < int(rows[0]["reference_judged"])
others = [(float(r["rms_mm"]), r["model"], r["configuration"]) for r in rows
          if r["family"] != "reference" and r["flat"] != "1"]
for rms, model, config in others:
    assert max(ref) < rms, f"reference's own change {max(ref)} mm not below {model} {config}: {rms} mm"
assert open(f"{out}/results/table1-ratios.svg").read().count("<svg") == 1, "no Table 1 plot"
svg = open(f"{out}/results/run-time-against-error.svg").read()
assert svg.lstrip().startswith("<?xml") and "<svg" in svg, "not an SVG"
for family in ("geometric", "mass-spring", "served"):
    assert family in svg, f"no {family} in the plot's legend"
report = open(f"{out}/run-time-against-error.md").read()
for needle in ("turn_error --tiny", "load average", "Measured on commit", "| spring-dihedral |",
               "survey / ours", "| peel3d | 10x10 |", "Which model for which budget"):
    assert needle in report, f"report lacks {needle!r}"
print(f"bench-report: {len(rows)} rows, reference's own change {max(ref):.3g} mm RMS, "
      f"smallest other {min(o[0] for o in others):.3g} mm")
PY
