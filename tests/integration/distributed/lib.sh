# Shared by the distributed integration tests (sourced, not run). Starts real exo processes in the
# background, keeps their pids, and always stops leftovers and removes this test's stale Fast DDS
# files on exit. Expects BIN (the folder with exo-plant & co) and SRC (the source tree) to be set.
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
WORK=$(mktemp -d "${TMPDIR:-/tmp}/exo-distributed.XXXXXX")
SHM_TOOL="$BIN/exo-shm-files"   # components/shm_cleanup's attribution rules
declare -A PID=()      # process label -> pid
declare -A RC=()       # process label -> exit code, once reaped
DOMAINS=()             # every domain this test used
SEEN="$WORK/shm-seen.txt"   # /dev/shm names our processes had mapped or open (snapshots)
: > "$SEEN"

log() { echo "[$(date +%T.%3N)] $*"; }

dump_logs() {
  for f in "$WORK"/*.log; do
    [ -e "$f" ] || continue
    echo "----- $(basename "$f") (last 15 lines)"
    tail -n 15 "$f"
  done
}

fail() {
  echo "FAIL: $*" >&2
  dump_logs >&2
  exit 1
}

cleanup() {
  local rc=$? label pid leftovers=()
  trap - EXIT INT TERM
  # Stop what is still running (never a pid already reaped: it may have been reused): resume
  # paused ones, SIGTERM, then SIGKILL after 3 s.
  for label in "${!PID[@]}"; do
    pid=${PID[$label]}
    if [ -z "${RC[$label]:-}" ] && running "$pid"; then
      echo "cleanup: stopping leftover $label (pid $pid)" >&2
      kill -CONT "$pid" 2> /dev/null || true
      kill -TERM "$pid" 2> /dev/null || true
      leftovers+=("$pid")
    fi
  done
  local deadline=$((SECONDS + 3))
  for pid in ${leftovers[@]+"${leftovers[@]}"}; do
    while running "$pid" && [ $SECONDS -lt $deadline ]; do sleep 0.1; done
    running "$pid" && kill -KILL "$pid" 2> /dev/null
    wait "$pid" 2> /dev/null || true
  done
  # Stale files of this test only (its domains' ports, its pids' pools, what its processes mapped).
  if [ ${#DOMAINS[@]} -gt 0 ]; then
    local stale
    stale=$("$SHM_TOOL" leftovers --seen "$SEEN" --domains "${DOMAINS[@]}" --pids "${PID[@]:-0}" |
      awk '$2 == "unused" {print $3}')
    for f in $stale; do rm -f "/dev/shm/$f"; done
  fi
  if { [ $rc -eq 0 ] || [ $rc -eq 77 ]; } && [ -z "${KEEP_WORK:-}" ]; then
    rm -rf "$WORK"
  else
    echo "work folder kept: $WORK" >&2
  fi
  exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT TERM

is_zombie() { [ "$(ps -o stat= -p "$1" 2> /dev/null | cut -c1)" = Z ]; }
running() { kill -0 "$1" 2> /dev/null && ! is_zombie "$1"; }

# pick_domain OFFSET: a domain id private to this test: a fixed base + the test's own offset +
# ($$ mod 20), so different tests never share one and two concurrent ctest runs of the same test
# only share one if their pids agree mod 20; a domain whose SHM ports already exist is skipped, and
# so is one this test claimed before (sets run one after the other each get a domain of their own:
# a killed process's participant stays in the others' discovery for its lease).
DOMAIN_BASE=21
DOMAIN_SLOTS=20
pick_domain() {
  local offset=$1 i d
  for ((i = 0; i < DOMAIN_SLOTS; ++i)); do
    d=$((DOMAIN_BASE + offset + ($$ + i) % DOMAIN_SLOTS))
    [[ " ${DOMAINS[*]-} " == *" $d "* ]] && continue
    if ! "$SHM_TOOL" domain-in-use "$d"; then
      echo "$d"
      return 0
    fi
  done
  echo "$((DOMAIN_BASE + offset + $$ % DOMAIN_SLOTS))"
}

# claim_domain OFFSET: d = a free domain for this test (pick_domain), cleaned up at the end.
claim_domain() {
  d=$(pick_domain "$1")
  DOMAINS+=("$d")
}

# start LABEL EXECUTABLE ARGS...: runs $BIN/EXECUTABLE in the background, output to $WORK/LABEL.log.
start() {
  local label=$1 exe=$2
  shift 2
  "$BIN/$exe" "$@" > "$WORK/$label.log" 2>&1 &
  PID[$label]=$!
  log "started $label: $exe $* (pid $!)"
}

# start_set TAG SCENARIO DOMAIN MODE DELAY_S ORDER...: the four processes in the given order
# (plant observer controller monitor), DELAY_S apart; labels TAG-plant etc.; the monitor writes
# $WORK/TAG-run. CONTROL_OPTS (e.g. --fifo-priority 80) go to the plant, the observer and the controller;
# SET_OPTS (e.g. --device left) to all four; MONITOR_OPTS (e.g. --record mcap) to the monitor.
CONTROL_OPTS=()
SET_OPTS=()
MONITOR_OPTS=()
start_set() {
  local tag=$1 scenario=$2 domain=$3 mode=$4 delay=$5 first=1 role
  shift 5
  for role in "$@"; do
    [ $first -eq 1 ] || sleep "$delay"
    first=0
    if [ "$role" = monitor ]; then
      start "$tag-monitor" exo-monitor "$scenario" --domain "$domain" --mode "$mode" -o "$WORK/$tag-run" \
        ${SET_OPTS[@]+"${SET_OPTS[@]}"} ${MONITOR_OPTS[@]+"${MONITOR_OPTS[@]}"}
    else
      start "$tag-$role" "exo-$role" "$scenario" --domain "$domain" --mode "$mode" ${CONTROL_OPTS[@]+"${CONTROL_OPTS[@]}"} \
        ${SET_OPTS[@]+"${SET_OPTS[@]}"}
    fi
  done
}

# wait_exit LABEL TIMEOUT_S: waits for the process to end, reaps it, RC[LABEL] = its exit code.
wait_exit() {
  local label=$1 timeout=$2 pid=${PID[$1]} rc=0
  local deadline=$((SECONDS + timeout))
  while running "$pid"; do
    [ $SECONDS -lt $deadline ] || fail "$label (pid $pid) still running after ${timeout} s"
    sleep 0.1
  done
  wait "$pid" || rc=$?
  RC[$label]=$rc
}

# wait_set TAG TIMEOUT_S EXPECTED_RC...: every process of the set ends with one of the codes.
wait_set() {
  local tag=$1 timeout=$2 role label ok code
  shift 2
  for role in plant observer controller monitor; do
    label="$tag-$role"
    [ -n "${PID[$label]:-}" ] || continue
    wait_exit "$label" "$timeout"
    ok=0
    for code in "$@"; do [ "${RC[$label]}" -eq "$code" ] && ok=1; done
    [ $ok -eq 1 ] || fail "$label exited with ${RC[$label]} (expected one of: $*)"
  done
}

# wait_for_line FILE PATTERN TIMEOUT_S
wait_for_line() {
  local deadline=$((SECONDS + $3))
  until grep -q -- "$2" "$1" 2> /dev/null; do
    [ $SECONDS -lt $deadline ] || fail "no '$2' in $(basename "$1") within $3 s"
    sleep 0.05
  done
}

# snapshot_shm PID...: records the /dev/shm files these (running) processes have mapped or open.
snapshot_shm() {
  "$SHM_TOOL" snapshot "$@" >> "$SEEN"
  sort -u -o "$SEEN" "$SEEN"
}

# check_shm STRICT: after this test's processes exited, its Fast DDS files must be gone. Fast DDS
# 2.9 may leave lock-less port files after a *clean* exit (a peer re-creates a port while sending
# to a participant that just closed it; docs/dds.md): with STRICT=0 those are reported and removed
# by the launcher's rule (no process has them open or mapped), anything else fails; with STRICT=1
# (runs through exo-launch, which cleans up itself) nothing may be left.
check_shm() {
  local strict=$1 left unexpected
  left=$("$SHM_TOOL" leftovers --seen "$SEEN" --domains "${DOMAINS[@]}" --pids "${PID[@]}")
  [ -n "$left" ] || { log "/dev/shm: nothing of this run left"; return 0; }
  echo "$left" | sed 's/^/  left in \/dev\/shm: /'
  if [ "$strict" -eq 1 ]; then fail "Fast DDS files of this run remain in /dev/shm"; fi
  unexpected=$(echo "$left" | awk '$1 != "port" || $2 != "unused"')
  [ -z "$unexpected" ] || fail "Fast DDS files other than lock-less ports remain: $unexpected"
  log "/dev/shm: $(echo "$left" | wc -l) lock-less port file(s) left by Fast DDS 2.9 after a clean exit; removing them (launcher rule)"
  "$SHM_TOOL" clean-ports --domains "${DOMAINS[@]}" | sed 's/^/  removed: /'
}

# The run folder's files, as exo-sim writes them.
expect_run_folder() {
  local f
  for f in series.csv summary.json scenario.yaml chattering_spectrum.csv chattering_hf.csv; do
    [ -s "$1/$f" ] || fail "missing $1/$f"
  done
}

# run_sim SCENARIO FOLDER: the exo-sim reference.
run_sim() { "$BIN/exo-sim" "$1" -o "$2" -q > "$WORK/sim-$(basename "$2").log" 2>&1 || fail "exo-sim $1 failed"; }

# same_as_sim SIM_FOLDER MONITOR_FOLDER: series.csv and the chattering files byte for byte, and
# summary metrics and model figures equal.
same_as_sim() {
  local f
  for f in series.csv chattering_spectrum.csv chattering_hf.csv; do
    cmp "$1/$f" "$2/$f" || fail "$2/$f differs from exo-sim's"
  done
  python3 - "$1/summary.json" "$2/summary.json" <<'PY' || fail "$2/summary.json metrics differ from exo-sim's"
import json, sys
sim, mon = (json.load(open(p)) for p in sys.argv[1:3])
# json floats are written in shortest round-trip form, so == on the parsed numbers is bitwise.
assert sim["metrics"] == mon["metrics"], "metrics differ"
assert sim["scenario"] == mon["scenario"], "resolved scenarios differ"
assert sim["loop_design"] == mon["loop_design"], "loop design figures differ"
assert mon["samples"] == mon["expected_samples"] == sim["samples"], (mon["samples"], sim["samples"])
assert not mon["interrupted"] and mon["monitor"]["lost_samples"] == 0, mon["monitor"]
PY
}

# use_fifo PRIORITY: the control processes run SCHED_FIFO (the tuning docs/dds.md measured best),
# so the timing checks measure the loop rather than its competition with the monitor and the rest
# of the host for 2 vCPUs. Exits 77 (ctest: skipped) if the system refuses real-time scheduling.
use_fifo() {
  if ! chrt -f "$1" true 2> /dev/null; then
    echo "SKIP: SCHED_FIFO is refused here (not root / no RT budget); the timing bounds assume it"
    exit 77
  fi
  CONTROL_OPTS=(--fifo-priority "$1")
}

# plant_misses LOG: "SAMPLES MISSES" from the plant's own end line (authoritative: summary.json's
# "plant" block is the plant's last status the monitor had, which can be a heartbeat ~1 s old).
plant_misses() {
  sed -n 's/^.*exo-plant: \(finished\|stopped after\) \([0-9]*\) samples\( in [0-9.]* s\)\?, deadline misses \([0-9]*\).*$/\2 \4/p' "$1"
}
