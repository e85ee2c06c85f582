#!/usr/bin/env bash
# The processes find each other whatever order they start in: each waits for its peers on the
# status topic and the plant starts only when every reader matched. A 6 s scenario, started
#   1. monitor, controller, observer, plant (1 s apart), lockstep: equals exo-sim bit for bit;
#   2. plant, observer, controller, monitor (the reverse), lockstep: equals exo-sim bit for bit;
#   3. the reverse again in realtime: the monitor, started last, still logs from the start and
#      the run completes (the plant waited until every reader matched).
# Usage: start_order_test.sh <bin-dir> <source-dir> <domain-offset>
BIN=$1 SRC=$2
source "$(dirname "$0")/lib.sh"
d=$(pick_domain "$3")
DOMAINS+=("$d")
scenario="$HERE/nominal-6s.yaml"
run_sim "$scenario" "$WORK/sim"

run_order() {  # TAG MODE ORDER...
  local tag=$1 mode=$2
  shift 2
  log "order $*, $mode, domain $d"
  start_set "$tag" "$scenario" "$d" "$mode" 1 "$@"
  wait_for_line "$WORK/$tag-plant.log" "exo-plant: running" 30
  snapshot_shm "${PID[$tag-plant]}" "${PID[$tag-observer]}" "${PID[$tag-controller]}" "${PID[$tag-monitor]}"
  wait_set "$tag" 30 0
  expect_run_folder "$WORK/$tag-run"
  grep -h "exo-monitor: .*samples logged" "$WORK/$tag-monitor.log"
}

run_order forward lockstep monitor controller observer plant
same_as_sim "$WORK/sim" "$WORK/forward-run"
run_order reverse lockstep plant observer controller monitor
same_as_sim "$WORK/sim" "$WORK/reverse-run"
run_order reverse-rt realtime plant observer controller monitor
python3 - "$WORK/reverse-rt-run" $(plant_misses "$WORK/reverse-rt-plant.log") <<'PY' || fail "realtime run started in reverse order"
import csv, json, sys
folder = sys.argv[1]
plant_samples, plant_misses = int(sys.argv[2]), int(sys.argv[3])
s = json.load(open(f"{folder}/summary.json"))
ks = [int(r["k"]) for r in csv.DictReader(open(f"{folder}/series.csv"))]
assert not s["interrupted"] and plant_samples == s["expected_samples"] == 6000, (plant_samples, s["interrupted"])
# Started last, 3 s after the plant: had the plant not waited for it, the monitor would have
# missed the first ~3000 samples (half of this run). Best effort drops samples anywhere when the
# host is busy (even k = 0 and 2 were lost once; 40 % of a run with other builds on both vCPUs, the
# monitor having default scheduling, in bursts of up to 0.27 s), so what is checked is the start:
# the first row within 0.1 s and at least a quarter of the first 3 s logged (not the total loss,
# which measures the host, not the start order).
early = sum(1 for k in ks if k < 3000)
assert ks[0] < 100 and early >= 750, f"the monitor, started last, missed the start: first k {ks[0]}, {early} of k < 3000"
print(f"reverse order, realtime: {len(ks)} rows from k = {ks[0]}, {s['monitor']['lost_samples']} lost, "
      f"{plant_misses} deadline misses")
PY
check_shm 0
echo "start order: all three runs completed"
