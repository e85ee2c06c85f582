#!/usr/bin/env bash
# A real-time run of the four processes with exo-monitor --live: the reference Foxglove client
# (run_client.mjs) records both subprotocol sessions during the run; afterwards every message it
# decoded must equal the run's series.csv at its k, decimated to 60/s per channel.
# Usage: tests/live/foxglove/run_live_run.sh <bin-dir> <source-dir> <domain-offset>
BIN=$1 SRC=$2
here="$(cd "$(dirname "$0")" && pwd)"
source "$SRC/tests/integration/distributed/lib.sh"
source "$here/../live_lib.sh"
need_node_packages "$here" @foxglove/ws-protocol @foxglove/rosmsg @foxglove/rosmsg2-serialization ws
claim_domain "$3"
scenario="$SRC/tests/integration/distributed/nominal-6s.yaml"

MONITOR_OPTS=(--live 127.0.0.1:0)
start_set lv "$scenario" "$d" realtime 0 monitor
port=$(live_port "$WORK/lv-monitor.log")
start_set lv "$scenario" "$d" realtime 0 controller observer plant
wait_for_line "$WORK/lv-plant.log" "exo-plant: running" 20
node "$here/run_client.mjs" record "$port" "$WORK/sessions.json" || fail "the client could not record the live run"
wait_set lv 60 0
grep -h "live view:" "$WORK/lv-monitor.log"
node "$here/run_client.mjs" check "$WORK/lv-run" "$WORK/sessions.json" || fail "live messages differ from series.csv"
