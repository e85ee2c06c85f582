#!/usr/bin/env bash
# Lockstep cannot lose a sample: a monitor stopped with SIGSTOP for 2 s in mid-run makes the run
# wait (once the plant's log ring and the reliable stream's history are full) and go on at once
# after SIGCONT; the log still equals exo-sim's bit for bit and every process ends normally.
# Usage: lockstep_pause_test.sh <bin-dir> <source-dir> <domain-offset>
BIN=$1 SRC=$2
source "$(dirname "$0")/lib.sh"
claim_domain "$3"
scenario="$HERE/nominal-10kHz-4s.yaml"
pause_s=2

run_sim "$scenario" "$WORK/sim"
start_set lp "$scenario" "$d" lockstep 0 monitor controller observer plant
wait_for_line "$WORK/lp-plant.log" "exo-plant: running" 30
snapshot_shm "${PID[@]}"
sleep 0.5
kill -STOP "${PID[lp-monitor]}"
log "SIGSTOP to the monitor for $pause_s s"
sleep "$pause_s"
kill -CONT "${PID[lp-monitor]}"
log "SIGCONT"
running "${PID[lp-plant]}" || fail "the plant ended while the monitor was stopped: the pause did not hold the run"
wait_set lp 60 0
same_as_sim "$WORK/sim" "$WORK/lp-run"
grep -h "exo-plant: finished" "$WORK/lp-plant.log"
check_shm 0
echo "lockstep with a monitor stopped for $pause_s s: nothing lost, the log equals exo-sim's"
