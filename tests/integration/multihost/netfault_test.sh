#!/usr/bin/env bash
# Network faults between two hosts: network namespaces a (exo-plant, exo-monitor) and b
# (exo-observer, exo-controller) on a bridge, real time at 1 kHz, the processes started directly
# with `ip netns exec`. Cases, one fresh run and domain each:
#   delay-loss  every UDP packet between a and b (both directions: the measurement goes a -> b,
#               the command b -> a) delayed 2 ms and 5 % of them dropped (seeded) by
#               exo-packet-delayer on an NFQUEUE, from just after the plant started (discovery
#               is not under test) to the end: what the wearer gets (deadline misses, holds,
#               safe stages), the tracking error against its bound, the torque within the
#               limits, every sample accounted for;
#   down-5s     b's cable pulled at the switch (its bridge port down) for 5 s mid-run, then
#   down-30s    plugged in again; for 30 s: the watchdog takes the plant to hold, damping, off
#               within its timeout; no process exits; once the link is back the observer and the
#               controller see the same plant again (no restart), an operator's `exo-estop
#               reset` brings the plant back to control, the tracking error after the re-engage
#               blend is bounded, every process exits 0 at the scenario's end;
#   down-5s-monitor-b  the 5 s case with the monitor in b: it loses the plant too, waits, and
#               counts the samples it never got as not_received gaps within the outage.
# netfault_check.py judges each run and prints its figures; a table of them closes the test.
# Exits 77 (skipped) only without root, ip or iptables (or where namespaces cannot be made);
# the delay-loss case also needs exo-packet-delayer (built where libnetfilter-queue is installed).
# Usage: netfault_test.sh <bin-dir> <source-dir> <domain-offset>   (NETFAULT_CASES="down-5s": only those)
BIN=$1 SRC=$2
skip() {
  echo "SKIP: $*"
  exit 77
}
[ "$(id -u)" -eq 0 ] || skip "network namespaces need root"
for tool in ip iptables; do
  command -v "$tool" > /dev/null || skip "'$tool' is not installed"
done

source "$(dirname "$0")/../distributed/lib.sh"
MULTIHOST="$(cd "$HERE/../multihost" && pwd)"
source "$MULTIHOST/netns_lib.sh"
offset=$3
RESULTS="$WORK/results.jsonl"
: > "$RESULTS"
DELAYER="$BIN/exo-packet-delayer"

make_hosts a b
log "namespaces ${NAMESPACES[*]} on bridge $BRIDGE: a ${ADDRESS[a]} (plant, monitor), b ${ADDRESS[b]} (observer, controller)"
# SCHED_FIFO for the control processes where the system grants it (as the other real-time tests).
CONTROL_OPTS=()
if chrt -f 80 true 2> /dev/null; then CONTROL_OPTS=(--fifo-priority 80); fi

# link_set PORT up|down [AT_NS]: `ip link set PORT STATE` (at CLOCK_MONOTONIC AT_NS if given);
# prints "BEFORE AFTER", the monotonic instants around the command: the link changed between them.
link_set() {
  python3 - "$@" << 'PY'
import subprocess, sys, time
if len(sys.argv) > 3:
    time.sleep(max(0.0, (int(sys.argv[3]) - time.monotonic_ns()) * 1e-9))
before = time.monotonic_ns()
subprocess.run(["ip", "link", "set", sys.argv[1], sys.argv[2]], check=True)
print(before, time.monotonic_ns())
PY
}

# start_in X LABEL EXE ARGS...: $BIN/EXE in namespace X, in the background, output to
# $WORK/LABEL.log. `ip netns exec` execs the program, so PID[LABEL] is the program's own pid.
start_in() {
  local x=$1 label=$2 exe=$3
  shift 3
  ip netns exec "$TAG-$x" "$BIN/$exe" "$@" > "$WORK/$label.log" 2>&1 &
  PID[$label]=$!
  log "started $label in $x: $exe $* (pid $!)"
}

# scenario NAME DURATION_S: a nominal copy of that length (the step load at 3 s), in $WORK.
scenario() {
  cat > "$WORK/$1.yaml" << EOF
name: $1
description: "nominal, $2 s, the step load at 3 s (network fault tests)."
duration_s: $2
plant:
  step_load:
    enabled: true
    start_s: 3.0
metrics:
  windows:
    - {name: all, start_s: 0.0, end_s: $2}
    - {name: settled, start_s: 2.0, end_s: $2}
EOF
  echo "$WORK/$1.yaml"
}

# start_run TAG SCENARIO [MONITOR_NS]: the plant in a, the controller and the observer in b, the
# monitor in a (or MONITOR_NS).
start_run() {
  local tag=$1 sc=$2 monitor_ns=${3:-a}
  claim_domain "$offset"
  log "=== $tag on domain $d"
  start_in "$monitor_ns" "$tag-monitor" exo-monitor "$sc" --domain "$d" --mode realtime -o "$WORK/$tag-run"
  start_in b "$tag-controller" exo-controller "$sc" --domain "$d" --mode realtime ${CONTROL_OPTS[@]+"${CONTROL_OPTS[@]}"}
  start_in b "$tag-observer" exo-observer "$sc" --domain "$d" --mode realtime ${CONTROL_OPTS[@]+"${CONTROL_OPTS[@]}"}
  start_in a "$tag-plant" exo-plant "$sc" --domain "$d" --mode realtime ${CONTROL_OPTS[@]+"${CONTROL_OPTS[@]}"}
  wait_for_line "$WORK/$tag-plant.log" "exo-plant: running" 40
}

# expect_running TAG WHAT: every process of the run still runs (none exited during WHAT).
expect_running() {
  local role
  for role in plant monitor observer controller; do
    running "${PID[$1-$role]}" || fail "$1: exo-$role exited during $2: $(tail -n 3 "$WORK/$1-$role.log")"
  done
}

# wait_all_zero TAG TIMEOUT_S: every process ends with exit 0.
wait_all_zero() {
  local role
  for role in plant observer controller monitor; do
    wait_exit "$1-$role" "$2"
    [ "${RC[$1-$role]}" -eq 0 ] || fail "$1: exo-$role exited with ${RC[$1-$role]}, expected 0: $(tail -n 3 "$WORK/$1-$role.log")"
  done
  log "$1: every process exited 0"
}

# seconds_since NS: seconds from monotonic NS to now, 2 decimals.
seconds_since() { python3 -c "import sys, time; print(f'{(time.monotonic_ns() - int(sys.argv[1])) * 1e-9:.2f}')" "$1"; }

# link_down_case TAG DOWN_S DURATION_S [MONITOR_NS]: b's bridge port down DOWN_S, 4 s into a run
# of DURATION_S; the monitor in a (with the plant) or MONITOR_NS (b: across the link from it).
link_down_case() {
  local tag=$1 down_s=$2 duration_s=$3 monitor_ns=${4:-a} sc t_down t_down_before t_up t_up_before role rematch_s deadline
  [[ -z "${NETFAULT_CASES:-}" || " $NETFAULT_CASES " == *" $tag "* ]] || return 0
  sc=$(scenario "$tag" "$duration_s")
  start_run "$tag" "$sc" "$monitor_ns"
  sleep 4
  read -r t_down_before t_down <<< "$(link_set "${TAG}pb" down)"
  log "$tag: b's bridge port ${TAG}pb down (the command took $(((t_down - t_down_before) / 1000)) µs)"
  sleep $((down_s - 1))
  expect_running "$tag" "the outage"
  read -r t_up_before t_up <<< "$(link_set "${TAG}pb" up $((t_down + down_s * 1000000000)))"
  log "$tag: b's bridge port ${TAG}pb up after $(python3 -c "print(f'{($t_up - $t_down) * 1e-9:.2f}')") s"
  # The same peers again, no restart: both b processes say their plant is back.
  deadline=$((SECONDS + 20))
  local back_roles=(observer controller)
  [ "$monitor_ns" = a ] || back_roles+=(monitor)
  for role in "${back_roles[@]}"; do
    until grep -q "exo-$role: the plant is back" "$WORK/$tag-$role.log"; do
      [ $SECONDS -lt $deadline ] || fail "$tag: exo-$role did not see the plant back within 20 s of the link's return"
      running "${PID[$tag-$role]}" || fail "$tag: exo-$role exited: $(tail -n 3 "$WORK/$tag-$role.log")"
      sleep 0.05
    done
  done
  rematch_s=$(seconds_since "$t_up")
  log "$tag: ${back_roles[*]} matched the plant again ${rematch_s} s after the link came back"
  expect_running "$tag" "the return"
  # The plant stayed off (the watchdog's last stage) until an operator re-arms it.
  in_ns a "$BIN/exo-estop" reset --domain "$d" --reason "link back ($tag)" > "$WORK/$tag-estop.log" 2>&1 ||
    fail "$tag: exo-estop reset failed: $(cat "$WORK/$tag-estop.log")"
  log "$tag: exo-estop reset: $(tail -n 1 "$WORK/$tag-estop.log")"
  wait_all_zero "$tag" $((duration_s + 30))
  grep -h "lost the\|is back" "$WORK/$tag"-*.log | sed 's/^/  /'
  python3 "$MULTIHOST/netfault_check.py" link_down "$tag" "$WORK/$tag-run" "$RESULTS" --fault-start-ns "$t_down" \
    --fault-before-ns "$t_down_before" --fault-end-ns "$t_up" --rematch-s "$rematch_s" --logs "$WORK/$tag" --monitor-ns "$monitor_ns" || fail "$tag: see above"
  check_shm 0
}

# delay_loss_case TAG DELAY_MS LOSS DURATION_S
delay_loss_case() {
  local tag=$1 delay_ms=$2 loss=$3 duration_s=$4 sc x other delay_from_ns
  [[ -z "${NETFAULT_CASES:-}" || " $NETFAULT_CASES " == *" $tag "* ]] || return 0
  if [ ! -x "$DELAYER" ]; then
    echo "SKIP $tag: $DELAYER was not built (libnetfilter-queue-dev missing: scripts/setup.sh)"
    SKIPPED+=("$tag")
    return 0
  fi
  # The delayers model the network, not a process: above the control processes' priority where
  # SCHED_FIFO is granted, so the host's load does not add to their delay.
  local fifo=()
  [ ${#CONTROL_OPTS[@]} -eq 0 ] || fifo=(chrt -f 81)
  for x in a b; do
    ip netns exec "$TAG-$x" ${fifo[@]+"${fifo[@]}"} "$DELAYER" --queue 0 --delay-ms "$delay_ms" --drop-probability "$loss" \
      --seed "$([ "$x" = a ] && echo 1 || echo 2)" > "$WORK/$tag-delayer-$x.log" 2>&1 &
    PID[$tag-delayer-$x]=$!
  done
  for x in a b; do wait_for_line "$WORK/$tag-delayer-$x.log" "exo-packet-delayer: queue 0" 10; done
  sc=$(scenario "$tag" "$duration_s")
  start_run "$tag" "$sc"
  # Once the run is under way (discovery done, the plant running): every UDP packet a sends to b
  # and b to a goes through the namespace's own queue 0, before the settled window (2 s) begins.
  for x in a b; do
    other=$([ "$x" = a ] && echo b || echo a)
    in_ns "$x" iptables -A OUTPUT -p udp -d "${ADDRESS[$other]}" -j NFQUEUE --queue-num 0 ||
      fail "cannot add the NFQUEUE rule in $x"
  done
  delay_from_ns=$(python3 -c 'import time; print(time.monotonic_ns())')
  wait_all_zero "$tag" $((duration_s + 40))
  for x in a b; do
    kill -TERM "${PID[$tag-delayer-$x]}"
    wait_exit "$tag-delayer-$x" 5
    [ "${RC[$tag-delayer-$x]}" -eq 0 ] || fail "exo-packet-delayer in $x exited ${RC[$tag-delayer-$x]}"
    in_ns "$x" iptables -F OUTPUT
    sed "s/^/  $x: /" "$WORK/$tag-delayer-$x.log"
  done
  python3 "$MULTIHOST/netfault_check.py" delay_loss "$tag" "$WORK/$tag-run" "$RESULTS" --logs "$WORK/$tag" \
    --delayer-logs "$WORK/$tag-delayer-a.log" "$WORK/$tag-delayer-b.log" --loss "$loss" --delay-ms "$delay_ms" \
    --fault-start-ns "$delay_from_ns" ||
    fail "$tag: see above"
  check_shm 0
}

SKIPPED=()
delay_loss_case delay-loss 2 0.05 8
link_down_case down-5s 5 20
link_down_case down-5s-monitor-b 5 20 b  # the monitor across the link from the plant: it waits too
link_down_case down-30s 30 46

python3 "$MULTIHOST/netfault_check.py" table "$RESULTS"
[ ${#SKIPPED[@]} -eq 0 ] || echo "not run: ${SKIPPED[*]}"
echo "network faults: every case within its bounds"
