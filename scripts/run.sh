#!/usr/bin/env bash
# The README's main command: install what is missing, build, then run the full distributed system
# (exo-plant, exo-observer, exo-controller, exo-monitor under exo-launch) on a scenario, in real
# time at the scenario's rate, and end with the monitor's summary.
# Usage: scripts/run.sh [SCENARIO.yaml] [--mode lockstep|realtime] [--domain N] [--security KEYSTORE]
#                      [--live ADDRESS:PORT]   (the live view: a dashboard and Foxglove WebSocket there)
set -euo pipefail
cd "$(dirname "$0")/.."
scenario=scenarios/nominal.yaml
mode=realtime
domain=${EXO_DOMAIN_ID:-0}
security=""
live=""
while [ $# -gt 0 ]; do
  case "$1" in
    --mode) mode=$2; shift 2 ;;
    --domain) domain=$2; shift 2 ;;
    --security) security=$(realpath "$2"); shift 2 ;;
    --live) live=$2; shift 2 ;;
    -h|--help) sed -n '2,6p' "$0"; exit 0 ;;
    -*) echo "scripts/run.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
    *) scenario=$1; shift ;;
  esac
done
[ -f "$scenario" ] || { echo "scripts/run.sh: $scenario: no such scenario file" >&2; exit 2; }
scripts/setup.sh
bin=${EXO_BUILD_DIR:-build/release}/bin
name=$(basename "$scenario" .yaml)
run_folder="runs/${name}-${mode}-$(date +%Y%m%d-%H%M%S)"
"$bin/exo-launch" launch/local.yaml --set scenario="$(realpath "$scenario")" --set mode="$mode" \
  --set domain_id="$domain" --set run_folder="$(realpath -m "$run_folder")" --set security="$security" --set live="$live"
echo
echo "Run folder: $run_folder (series.csv, run.mcap, summary.json, chattering_spectrum.csv, chattering_hf.csv, scenario.yaml)"
python3 - "$run_folder/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
lat = s["latency"]["loop_round_trip"]
print(f"Monitor summary: {s['samples']} of {s['expected_samples']} samples logged "
      f"({s['monitor']['no_command']} without their own command), {s['monitor']['lost_samples']} not received; "
      f"plant deadline misses {s['plant']['deadline_misses']} "
      f"({s['plant']['deadline_miss_percent']:.2f} %)")
print(f"  loop round trip: p50 {lat['p50_us']:.0f} µs, p99 {lat['p99_us']:.0f} µs, p99.9 {lat['p99_9_us']:.0f} µs, max {lat['max_us']:.0f} µs")
for name, w in s["metrics"]["windows"].items():
    c = w["channels"]
    line = f"  {name:<12} [{w['start_s']:g}, {w['end_s']:g}) s: tracking RMS hip {c['tracking_x1_rad']['rms']:.2e} rad, knee {c['tracking_x3_rad']['rms']:.2e} rad"
    if "cascade_d1_Nm" in c:
        line += f"; d̂ error RMS {c['cascade_d1_Nm']['rms']:.2f} / {c['cascade_d2_Nm']['rms']:.2f} N·m"
    print(line)
PY
echo "Replay it to the dashboard and Foxglove: $bin/exo-monitor --replay $run_folder/run.mcap --serve" \
  "(then http://127.0.0.1:8765/); watch the next run live: scripts/run.sh --live 127.0.0.1:8765"
