#!/usr/bin/env bash
# Two devices on one domain: complete systems of device "left" (nominal-10kHz-4s.yaml: 40 000
# samples) and of device "right" (push-10kHz-3s.yaml: 30 000 samples, another step load) run in
# lockstep at the same time on the SAME domain, each scoped by its --device (docs/dds.md,
# "Devices"). Each run's series.csv, chattering files and summary metrics equal its own exo-sim
# run's byte for byte (one sample of the other device accepted anywhere in a loop would change
# them: the two runs differ), the two plants' runs overlap in time, all 8 processes exit 0 and
# count no foreign input, each summary.json and scenario.yaml names its device, an e-stop sent to
# a third device while both run reaches neither plant (exo-estop finds no plant of that device; a
# plant that took it would have latched and left exo-sim's path), and /dev/shm is clean. First, a
# bad device name is refused by each of the five programs; last, the two devices run in real time
# on a new domain and exo-estop --device left latches left's plant and not right's.
# Usage: two_devices_test.sh <bin-dir> <source-dir> <domain-offset>
BIN=$1 SRC=$2
source "$(dirname "$0")/lib.sh"
claim_domain "$3"
started_s=$SECONDS
declare -A SCENARIO=([left]="$HERE/nominal-10kHz-4s.yaml" [right]="$HERE/push-10kHz-3s.yaml")

# A bad device name is refused by every process, naming the option and the value (exit 2).
for exe in exo-plant exo-observer exo-controller exo-monitor exo-estop; do
  rc=0
  if [ $exe = exo-estop ]; then
    "$BIN/$exe" engage --domain "$d" --device "left leg" > "$WORK/bad-$exe.txt" 2>&1 || rc=$?
  else
    "$BIN/$exe" "${SCENARIO[left]}" --domain "$d" --device "left leg" > "$WORK/bad-$exe.txt" 2>&1 || rc=$?
  fi
  [ $rc -eq 2 ] && grep -q "^$exe: error: --device: must be 1..32 letters, digits, '-' or '_', got 'left leg'" \
    "$WORK/bad-$exe.txt" || fail "$exe --device 'left leg' exited $rc: $(cat "$WORK/bad-$exe.txt")"
done

for device in left right; do run_sim "${SCENARIO[$device]}" "$WORK/sim-$device"; done
cmp -s "$WORK/sim-left/series.csv" "$WORK/sim-right/series.csv" &&
  fail "the two scenarios' runs are equal: a mixed sample would not show"
# Both devices' monitor, controller and observer first, then an e-stop for a device that is not
# running (it waits up to 5 s for a plant of its device), then both plants at once: the plants
# start together (their peers are up), so the two runs overlap, and the e-stop waits through them.
for device in left right; do
  SET_OPTS=(--device "$device")
  start_set "$device" "${SCENARIO[$device]}" "$d" lockstep 0 monitor controller observer
done
start estop-ghost exo-estop engage --domain "$d" --device ghost --timeout-s 5
sleep 0.5
for device in left right; do
  SET_OPTS=(--device "$device")
  start_set "$device" "${SCENARIO[$device]}" "$d" lockstep 0 plant
done
SET_OPTS=()
for device in left right; do wait_for_line "$WORK/$device-plant.log" "exo-plant: running" 30; done
snapshot_shm "${PID[@]}"
running "${PID[estop-ghost]}" || fail "exo-estop --device ghost ended before both plants ran: $(cat "$WORK/estop-ghost.log")"

wait_exit estop-ghost 15
[ "${RC[estop-ghost]}" -eq 3 ] || fail "exo-estop --device ghost exited with ${RC[estop-ghost]}, not 3 (no plant)"
grep -q "exo-estop: error: no plant of device 'ghost' subscribed to the e-stop on domain $d" "$WORK/estop-ghost.log" ||
  fail "exo-estop --device ghost did not say that no plant of its device subscribed"
for device in left right; do wait_set "$device" 60 0; done
foreign() { sed -n 's/.*[,;] foreign \([0-9]*\)[,;].*/\1/p' "$WORK/$1.log" | tail -1; }
for device in left right; do
  same_as_sim "$WORK/sim-$device" "$WORK/$device-run"
  python3 - "$WORK/$device-run/summary.json" "$device" <<'PY' || fail "$device's summary.json does not name its device"
import json, sys
summary = json.load(open(sys.argv[1]))
assert summary["device"] == sys.argv[2], summary.get("device")
assert summary["plant"]["safety"]["estop_engagements"] == 0, summary["plant"]
PY
  grep -Eq "^  device: \"?$device\"?$" "$WORK/$device-run/scenario.yaml" ||
    fail "$device's scenario.yaml does not record distributed.device"
  for role in plant observer controller; do
    n=$(foreign "$device-$role")
    [ "${n:-x}" = 0 ] || fail "$device-$role refused ${n:-an unknown number of} foreign inputs, expected 0"
  done
  echo "$device: $(grep -h "exo-plant: finished" "$WORK/$device-plant.log")"
done
# The two runs were at the same time: each plant's run [start, end) (CLOCK_MONOTONIC, one host).
python3 - "$WORK/left-run/summary.json" "$WORK/right-run/summary.json" <<'PY' || fail "the two runs did not overlap"
import json, sys
runs = [json.load(open(p))["plant"] for p in sys.argv[1:3]]
start, end = max(r["run_start_ns"] for r in runs), min(r["run_end_ns"] for r in runs)
assert all(r["run_start_ns"] > 0 for r in runs) and start < end, runs
print(f"the runs overlapped {(end - start) * 1e-9:.2f} s")
PY

# Real time, both devices on a new domain: exo-estop --device left latches left's plant (it ends
# latched: exit 5) and not right's (exit 0, no engagement). SCHED_FIFO where allowed, so that a
# stall of the loaded host does not trip a plant's own watchdog into the safe state.
lockstep_domain=$d
claim_domain "$3"
! chrt -f 80 true 2> /dev/null || CONTROL_OPTS=(--fifo-priority 80)
for device in left right; do
  SET_OPTS=(--device "$device")
  start_set "rt-$device" "$HERE/nominal-6s.yaml" "$d" realtime 0 monitor controller observer plant
done
SET_OPTS=()
for device in left right; do wait_for_line "$WORK/rt-$device-plant.log" "exo-plant: running" 30; done
snapshot_shm "${PID[@]}"
start estop-left exo-estop engage --domain "$d" --device left --reason "two devices test" --timeout-s 5
wait_exit estop-left 15
[ "${RC[estop-left]}" -eq 0 ] && grep -q "exo-estop: the plant acknowledged: e-stop latched" "$WORK/estop-left.log" ||
  fail "exo-estop --device left exited ${RC[estop-left]} without the plant's acknowledgement"
running "${PID[rt-right-plant]}" || fail "right's real-time plant ended before the e-stop was acknowledged"
snapshot_shm "${PID[@]}"
for role in plant observer controller monitor; do
  for device in left right; do wait_exit "rt-$device-$role" 30; done
  expected_left=0
  [ $role = plant ] && expected_left=5
  [ "${RC[rt-left-$role]}" -eq $expected_left ] || fail "rt-left-$role exited ${RC[rt-left-$role]}, expected $expected_left"
  [ "${RC[rt-right-$role]}" -eq 0 ] || fail "rt-right-$role exited ${RC[rt-right-$role]}, expected 0"
done
python3 - "$WORK/rt-left-run/summary.json" "$WORK/rt-right-run/summary.json" <<'PY' || fail "the e-stop reached the wrong plant"
import json, sys
left, right = (json.load(open(p))["plant"]["safety"] for p in sys.argv[1:3])
assert left["estop_engagements"] == 1 and left["estop_engaged"], left
assert right["estop_engagements"] == 0 and not right["estop_engaged"], right
PY
echo "real time: left's plant latched by exo-estop --device left, right's not: $(grep -ho "e-stop: [0-9]* engagement(s)" "$WORK/rt-left-plant.log" "$WORK/rt-right-plant.log" | paste -sd ' ' -)"
check_shm 0
echo "two devices on domain $lockstep_domain at once: each run equals its own exo-sim run; the ghost e-stop reached no plant;" \
  "on domain $d the e-stop of device left reached left's plant only; $((SECONDS - started_s)) s"
