#!/usr/bin/env bash
# A second system on the same domain: system A (monitor, controller, observer, plant)
# runs a 10 kHz lockstep scenario; once A's plant is running, a complete system B (monitor,
# controller, observer, plant; the same scenario) starts on the SAME domain with the same (default)
# device name; two_devices_test.sh runs two under different names. A's series.csv, chattering files and summary
# metrics still equal exo-sim's bit for bit (a foreign sample accepted anywhere in A's loop would
# change them), every one of A's samples is logged, A's four processes exit 0; B's four
# processes refuse to start (exit 3, naming the duplicate) and report no FAILED under their role's
# name; every exit code and A's foreign counts are printed; /dev/shm is clean. B's monitor matters
# most: it subscribes to A's lossless lockstep log (reliable, KEEP_ALL), and a second monitor that
# stayed would hold A's run; it leaves within the 1 s the start rule waits for statuses.
# Usage: second_system_test.sh <bin-dir> <source-dir> <domain-offset> [device]
# (both systems --device DEVICE; without it, the scenario's default device 'exo')
BIN=$1 SRC=$2
source "$(dirname "$0")/lib.sh"
claim_domain "$3"
device=${4:-exo}
[ $# -lt 4 ] || SET_OPTS=(--device "$device")
# 8 s of nominal-10kHz-4s.yaml (80 000 samples): A must still run once B is up 2.5 s after A's
# start, and an idle host runs the 4 s file's 40 000 samples in 2.3 s.
scenario="$WORK/nominal-10kHz-8s.yaml"
sed 's/^duration_s: 4.0$/duration_s: 8.0/; s/end_s: 4.0}/end_s: 8.0}/' "$HERE/nominal-10kHz-4s.yaml" > "$scenario"
[ "$(grep -c '8\.0' "$scenario")" -eq 3 ] || fail "nominal-10kHz-4s.yaml changed: its copy is not 8 s long"

run_sim "$scenario" "$WORK/sim"
start_set A "$scenario" "$d" lockstep 0 monitor controller observer plant
wait_for_line "$WORK/A-plant.log" "exo-plant: running" 30
snapshot_shm "${PID[@]}"
# A's statuses show its run once a heartbeat (1 s) after the start went out.
sleep 1.5
CONTROL_OPTS=(--peer-timeout 10)
start_set B "$scenario" "$d" lockstep 0 monitor controller observer plant
sleep 1
snapshot_shm "${PID[@]}"
running "${PID[A-plant]}" || fail "A's plant had finished before B was up: the test needs a longer run"
wait_set A 60 0
for role in plant observer controller monitor; do wait_exit "B-$role" 60; done
same_as_sim "$WORK/sim" "$WORK/A-run"
# B's four processes refuse to start: exit 3, one error line naming the duplicate
# (two endpoints where one belongs, another process of their role and device by pid and GUID, or the peer
# they matched, by pid, already in A's run) or, when A's busy loop starved their discovery past
# --peer-timeout, naming the peers missing; at least one must have seen A.
named=0
for role in plant observer controller monitor; do
  label="B-$role"
  line=$(grep -h "exo-$role: error: " "$WORK/$label.log" | head -1) || true
  echo "$label: exit ${RC[$label]}: ${line:-no error line}"
  [ "${RC[$label]}" -eq 3 ] || fail "$label exited with ${RC[$label]}, not 3 (refused at start)"
  if grep -Eq "exo-$role: error: (.* where exactly one belongs \(.*\): another system of device '$device' on this domain|another exo-$role of device '$device' \(pid [0-9]+, status writer [0-9a-f.|]+\) is on domain $d: |the matched [a-z]+ of device '$device' \(pid [0-9]+\) is already in a run)" "$WORK/$label.log"; then
    named=$((named + 1))
  else
    # A's lockstep loop keeps both cores busy: B's discovery can starve past its peer timeout.
    # Or its matched plant was B's own, which refused first (below).
    grep -Eq "exo-$role: error: (.*(did not match|did not come up) within|the matched peers left before the first sample)" \
      "$WORK/$label.log" ||
      fail "$label gave neither the duplicate nor missing peers as its reason"
  fi
  # An observer, controller or monitor may have matched B's own plant before that plant refused: it
  # was ready, then left without a sample when its plant did (exit 3, no sample processed or logged).
  if grep -q "ready on domain\|exo-plant: running\|exo-monitor: logging" "$WORK/$label.log"; then
    grep -q "exo-$role: error: the matched peers left before the first sample" "$WORK/$label.log" &&
      grep -Eq "exo-$role: 0 (samples,|of [0-9]+ samples logged)" "$WORK/$label.log" || fail "$label started"
  fi
done
[ $named -gt 0 ] || fail "none of B's processes saw A: nothing was shown"
echo "$named of B's 4 processes named the duplicate"
# What A's processes refused (B's refused processes sent nothing, so this is what slipped out
# before a refusal: printed, not asserted) and A's accounting of its own samples.
foreign() { sed -n 's/.*[,;] foreign \([0-9]*\)[,;].*/\1/p' "$WORK/$1.log" | tail -1; }
plant_line=$(grep -h "exo-plant: finished" "$WORK/A-plant.log")
samples=$(sed -n 's/.*finished \([0-9]*\) samples.*/\1/p' <<< "$plant_line")
expected=$(python3 -c "import json; print(json.load(open('$WORK/A-run/summary.json'))['expected_samples'])")
[ "$samples" -eq "$expected" ] || fail "A's plant finished $samples of $expected samples"
echo "A: exits plant ${RC[A-plant]} observer ${RC[A-observer]} controller ${RC[A-controller]} monitor ${RC[A-monitor]};" \
  "$samples of $expected samples, logged all, lost 0; foreign refused: plant $(foreign A-plant)," \
  "observer $(foreign A-observer), controller $(foreign A-controller)"
check_shm 0
echo "second system of device '$device' on domain $d: A's run equals exo-sim's; B's four processes refused to start (exit 3)"
