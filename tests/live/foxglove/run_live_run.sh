#!/usr/bin/env bash
# A real-time run of the four processes with exo-monitor --live: the reference Foxglove client
# (run_client.mjs) records both subprotocol sessions during the run; afterwards every message it
# decoded must equal the run's series.csv at its k, decimated to 60/s per channel. A second monitor
# on the same port, and a --live that is not ADDRESS:PORT, are refused.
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
# A second monitor asking for the same port fails before it joins any domain: exit 7 naming it.
rc=0
"$BIN/exo-monitor" "$scenario" --domain 231 --live "127.0.0.1:$port" > "$WORK/busy.log" 2>&1 || rc=$?
[ "$rc" -eq 7 ] && grep -q "127.0.0.1:$port" "$WORK/busy.log" ||
  fail "a monitor on a port in use: exit $rc, $(cat "$WORK/busy.log")"
rc=0
"$BIN/exo-monitor" "$scenario" --domain 231 --live "localhost:$port" > "$WORK/bad-live.log" 2>&1 || rc=$?
[ "$rc" -eq 2 ] && grep -q "not an IP address" "$WORK/bad-live.log" ||
  fail "--live localhost:PORT: exit $rc, $(cat "$WORK/bad-live.log")"
log "refused: $(grep -h error "$WORK/busy.log" | head -1); $(head -1 "$WORK/bad-live.log")"
start_set lv "$scenario" "$d" realtime 0 controller observer plant
wait_for_line "$WORK/lv-plant.log" "exo-plant: running" 20
node "$here/run_client.mjs" record "$port" "$WORK/sessions.json" || fail "the client could not record the live run"
wait_set lv 60 0
grep -h "live view:" "$WORK/lv-monitor.log"
node "$here/run_client.mjs" check "$WORK/lv-run" "$WORK/sessions.json" || fail "live messages differ from series.csv"
