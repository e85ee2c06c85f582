#!/usr/bin/env bash
# Two independent lockstep runs at the same time on two domain ids, nominal on one and noise on the
# other, do not interfere: both equal exo-sim bit for bit. Crosstalk would show: a sample of the
# other run (a different scenario, so different values) joined in, or lost, breaks the cmp.
# Usage: concurrent_test.sh <bin-dir> <source-dir> <domain-offset-a> <domain-offset-b>
BIN=$1 SRC=$2
source "$(dirname "$0")/lib.sh"
da=$(pick_domain "$3")
db=$(pick_domain "$4")
DOMAINS+=("$da" "$db")
[ "$da" != "$db" ] || fail "the two runs got the same domain $da"
run_sim "$SRC/scenarios/nominal.yaml" "$WORK/sim-nominal"
run_sim "$SRC/scenarios/noise.yaml" "$WORK/sim-noise"

log "nominal on domain $da and noise on domain $db, lockstep, at the same time"
start_set a "$SRC/scenarios/nominal.yaml" "$da" lockstep 0 monitor controller observer plant
start_set b "$SRC/scenarios/noise.yaml" "$db" lockstep 0 monitor controller observer plant
wait_for_line "$WORK/a-plant.log" "exo-plant: running" 40
wait_for_line "$WORK/b-plant.log" "exo-plant: running" 40
snapshot_shm "${PID[@]}"
wait_set a 60 0
wait_set b 30 0
grep -h "exo-monitor: .*samples logged" "$WORK"/a-monitor.log "$WORK"/b-monitor.log
same_as_sim "$WORK/sim-nominal" "$WORK/a-run"
same_as_sim "$WORK/sim-noise" "$WORK/b-run"
python3 - "$WORK/a-run/summary.json" "$da" "$WORK/b-run/summary.json" "$db" <<'PY' || fail "domain ids"
import json, sys
for path, domain in ((sys.argv[1], sys.argv[2]), (sys.argv[3], sys.argv[4])):
    assert json.load(open(path))["domain_id"] == int(domain), path
PY
check_shm 0
echo "two concurrent runs (domains $da, $db): both equal exo-sim bit for bit"
