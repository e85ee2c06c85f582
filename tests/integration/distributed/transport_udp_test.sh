#!/usr/bin/env bash
# --transport udp on every process (docs/dds.md, "Transports"): lockstep through the four
# processes still equals exo-sim byte for byte, each process says it used udp (its ready line and
# the summary's realtime_settings), and no shared memory was used: snapshots of the running
# processes' mapped or open /dev/shm files find none, and no Fast DDS file of this run's domain or
# processes is in /dev/shm at the end.
# Usage: transport_udp_test.sh <bin-dir> <source-dir> <scenario.yaml> <domain-offset>
BIN=$1 SRC=$2
scenario=$3
source "$(dirname "$0")/lib.sh"
claim_domain "$4"

run_sim "$scenario" "$WORK/sim"
udp=(--domain "$d" --mode lockstep --transport udp)
start udp-monitor exo-monitor "$scenario" "${udp[@]}" -o "$WORK/udp-run"
for role in controller observer plant; do start "udp-$role" "exo-$role" "$scenario" "${udp[@]}"; done
wait_for_line "$WORK/udp-plant.log" "exo-plant: running" 30
# A few snapshots while the run goes: data-sharing or the SHM transport would show here.
for _ in 1 2 3; do
  snapshot_shm "${PID[@]}"
  sleep 0.5
done
wait_set udp 45 0
expect_run_folder "$WORK/udp-run"
same_as_sim "$WORK/sim" "$WORK/udp-run"

[ ! -s "$SEEN" ] || fail "processes started with --transport udp had /dev/shm files mapped or open: $(tr '\n' ' ' < "$SEEN")"
left=$("$SHM_TOOL" leftovers --seen "$SEEN" --domains "$d" --pids "${PID[@]}")
[ -z "$left" ] || fail "Fast DDS files of a --transport udp run in /dev/shm: $left"
for role in observer controller; do
  grep -q "ready on domain $d, transport udp" "$WORK/udp-$role.log" || fail "exo-$role's ready line does not say transport udp"
done
grep -q "exo-plant: running .*domain $d, transport udp" "$WORK/udp-plant.log" || fail "exo-plant's start line does not say transport udp"
grep -q "on domain $d, transport udp" "$WORK/udp-monitor.log" || fail "exo-monitor's logging line does not say transport udp"
python3 - "$WORK/udp-run/summary.json" <<'PY' || fail "summary.json's realtime_settings do not all say transport=udp"
import json, sys
settings = json.load(open(sys.argv[1]))["realtime_settings"]
assert set(settings) >= {"plant", "observer", "controller", "monitor"}, settings
assert all(v.endswith(" transport=udp") for v in settings.values()), settings
PY
echo "lockstep $(basename "$scenario" .yaml) with --transport udp on domain $d: equals exo-sim's ($(wc -l < "$WORK/sim/series.csv") lines); no /dev/shm file used or left"
