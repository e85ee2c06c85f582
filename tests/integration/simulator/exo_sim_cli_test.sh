#!/usr/bin/env bash
# exo-sim as a user runs it: a run folder with the documented files, metrics that agree with the
# CSV, and bad input refused with a message naming the file and the key, exit code 2.
# Usage: exo_sim_cli_test.sh <exo-sim> <source-dir>
set -euo pipefail
sim=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$sim" --help | grep -q "scenario YAML file" || fail "--help does not explain the scenario argument"

# A full nominal run.
"$sim" "$src/scenarios/nominal.yaml" -o "$work/nominal" > "$work/out.txt"
for f in series.csv summary.json scenario.yaml; do [ -s "$work/nominal/$f" ] || fail "missing $f"; done
grep -q "20000 samples" "$work/out.txt" || fail "no sample count in the output"
head -1 "$work/nominal/series.csv" | grep -q "^k,t_s,x1_ref_rad,x3_ref_rad,x1_rad,x2_rad_s" || fail "CSV header"
rows=$(($(wc -l < "$work/nominal/series.csv") - 1))
[ "$rows" -eq 20000 ] || fail "expected 20000 rows, got $rows"
# The resolved scenario it wrote reproduces the run.
"$sim" "$work/nominal/scenario.yaml" -o "$work/again" -q
cmp -s "$work/nominal/series.csv" "$work/again/series.csv" || fail "the written scenario.yaml does not reproduce the run"

# summary.json's figures are those of the CSV (recomputed independently here).
python3 - "$work/nominal" <<'PY'
import csv, json, math, sys
folder = sys.argv[1]
summary = json.load(open(f"{folder}/summary.json"))
rows = list(csv.DictReader(open(f"{folder}/series.csv")))
fs = summary["scenario"]["sample_rate_hz"]
def check(window, channel, f):
    w = summary["metrics"]["windows"][window]
    k0, k1 = math.ceil(w["start_s"] * fs - 1e-9), math.ceil(w["end_s"] * fs - 1e-9)
    v = [f(r) for r in rows if k0 <= int(r["k"]) < k1]
    rms = math.sqrt(sum(x * x for x in v) / len(v)); mx = max(abs(x) for x in v)
    got = w["channels"][channel]
    assert abs(got["rms"] - rms) <= 1e-12 * max(1.0, rms), (window, channel, got["rms"], rms)
    assert abs(got["max_abs"] - mx) <= 1e-12 * max(1.0, mx), (window, channel, got["max_abs"], mx)
    assert got["samples"] == len(v)
for window in summary["metrics"]["windows"]:
    check(window, "tracking_x1_rad", lambda r: float(r["x1_rad"]) - float(r["x1_ref_rad"]))
    check(window, "tracking_x3_rad", lambda r: float(r["x3_rad"]) - float(r["x3_ref_rad"]))
    check(window, "cascade_x2_rad_s", lambda r: float(r["cascade_x2_rad_s"]) - float(r["x2_rad_s"]))
    check(window, "cascade_d1_Nm", lambda r: float(r["cascade_d1_Nm"]) - float(r["d1_Nm"]))
print("summary.json agrees with series.csv")
PY

# Bad input: exit 2, message names the file and the key.
expect_refusal() {  # <file> <pattern>
  set +e
  "$sim" "$1" -o "$work/bad" -q 2> "$work/err.txt"
  rc=$?
  set -e
  [ "$rc" -eq 2 ] || fail "$1: expected exit 2, got $rc"
  grep -q -- "$2" "$work/err.txt" || fail "$1: message '$(cat "$work/err.txt")' lacks '$2'"
}
printf 'name: bad\nsample_rate_hz: 1000\nplant:\n  noise:\n    varaince_rad2: 1e-6\n' > "$work/unknown.yaml"
expect_refusal "$work/unknown.yaml" "unknown.yaml: plant.noise.varaince_rad2"
printf 'name: bad\nsample_rate_hz: -5\n' > "$work/rate.yaml"
expect_refusal "$work/rate.yaml" "rate.yaml: sample_rate_hz"
printf 'name: bad\nmodel:\n  m2_kg: fast\n' > "$work/type.yaml"
expect_refusal "$work/type.yaml" "type.yaml: model.m2_kg"
expect_refusal "$work/does-not-exist.yaml" "does-not-exist.yaml"
[ ! -e "$work/bad/series.csv" ] || fail "a refused scenario still wrote a run folder"
echo "exo-sim CLI: all checks passed"
