#!/usr/bin/env bash
# The dashboard on a real real-time run: the four processes with exo-monitor --live; during the
# run headless chromium loads the page the monitor serves and dashboard_check.mjs checks it shows
# live values that change, every plot drawn, every role with its settings; the screenshot is kept
# (ARTEFACT_DIR/dashboard_run.png). The run itself must end normally with every sample logged.
# Usage: run_dashboard_run.sh <bin-dir> <source-dir> <domain-offset> <artefact-dir>
BIN=$1 SRC=$2
here="$(cd "$(dirname "$0")" && pwd)"
artefacts=$4
source "$SRC/tests/integration/distributed/lib.sh"
source "$here/../live_lib.sh"
need_node_packages "$here" playwright-core
if [ ! -x /usr/bin/chromium ]; then echo "SKIP: /usr/bin/chromium is needed (scripts/setup.sh installs Debian's)"; exit 77; fi
if [ ! -f "$BIN/../share/exo/dashboard/uPlot.iife.min.js" ]; then
  echo "SKIP: the dashboard is staged without uPlot (npm ci in monitor/dashboard: scripts/setup.sh)"
  exit 77
fi
claim_domain "$3"
mkdir -p "$artefacts"
scenario="$SRC/tests/integration/distributed/nominal-10s.yaml"

MONITOR_OPTS=(--live 127.0.0.1:0)
start_set db "$scenario" "$d" realtime 0 monitor
url="http://127.0.0.1:$(live_port "$WORK/db-monitor.log")/"
start_set db "$scenario" "$d" realtime 0 controller observer plant
wait_for_line "$WORK/db-plant.log" "exo-plant: running" 20
"$here/run_dashboard_check.sh" "$url" "$artefacts/dashboard_run.png" 5 || fail "the dashboard check failed on the live run"
wait_set db 60 0
python3 - "$WORK/db-run/summary.json" <<'PY' || fail "the run with the dashboard open did not log every sample"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["samples"] == s["expected_samples"] and s["monitor"]["lost_samples"] == 0, (s["samples"], s["monitor"]["lost_samples"])
PY
grep -h "live view:" "$WORK/db-monitor.log"
echo "dashboard on a real-time run: checks held; screenshot $artefacts/dashboard_run.png"
