#!/usr/bin/env bash
# Integration tests of exo-launch with fake child processes (/bin/sh scripts).
# Usage: launcher_test.sh <path/to/exo-launch> <case>; each case exits 0 on success.
# Processes of a case carry a unique marker in their command line, so "no orphans" is checked
# with pgrep -f <marker>.
set -u

LAUNCH=${1:?path to exo-launch}
CASE=${2:?case name}
HERE=$(cd "$(dirname "$0")" && pwd)
MARKER="exo_launch_test_${CASE}_$$_${RANDOM}"
WORK=$(mktemp -d "${TMPDIR:-/tmp}/exo-launch-test.XXXXXX")
LAUNCHER_PID=""

cleanup() {
  if [ -n "$LAUNCHER_PID" ]; then kill -KILL "$LAUNCHER_PID" 2>/dev/null; fi
  for pid in $(pgrep -f "$MARKER"); do kill -KILL "$pid" 2>/dev/null; done   # only this case's marker
  rm -f /dev/shm/*exotest_"${MARKER}"_*
  rm -rf "$WORK"
}
trap cleanup EXIT

fail() {
  echo "FAIL [$CASE]: $*"
  for f in "$WORK"/out "$WORK"/err; do
    if [ -f "$f" ]; then echo "--- $(basename "$f"):"; cat "$f"; fi
  done
  exit 1
}

now_ms() { echo $(( $(date +%s%N) / 1000000 )); }

expect_rc() {  # expected actual
  [ "$1" = "$2" ] || fail "exit code $2, expected $1"
}

expect_line() {  # file fixed-string
  grep -qF -- "$2" "$1" || fail "missing in $(basename "$1"): '$2'"
}

expect_no_line() {  # file fixed-string
  if grep -qF -- "$2" "$1"; then fail "unexpected in $(basename "$1"): '$2'"; fi
}

expect_count() {  # file fixed-string count
  local n
  n=$(grep -cF -- "$2" "$1")
  [ "$n" = "$3" ] || fail "'$2' appears $n times in $(basename "$1"), expected $3"
}

# Waits until no process carries the marker (up to $1 ms); fails with the survivors otherwise.
expect_no_orphans() {
  local budget_ms=${1:-1000} start
  start=$(now_ms)
  while pgrep -f "$MARKER" >/dev/null; do
    if [ $(( $(now_ms) - start )) -gt "$budget_ms" ]; then
      fail "orphans left after ${budget_ms} ms: $(pgrep -af "$MARKER")"
    fi
    sleep 0.05
  done
}

# Waits until $1 lines of $WORK/out contain "ready" (up to 5 s).
wait_ready() {
  local start
  start=$(now_ms)
  local n
  while :; do
    n=$(grep -c 'ready' "$WORK/out" 2>/dev/null)
    [ "${n:-0}" -lt "$1" ] || break
    if [ $(( $(now_ms) - start )) -gt 5000 ]; then fail "the processes did not get ready within 5 s"; fi
    sleep 0.05
  done
}

# Runs exo-launch in the foreground, output in $WORK/out and $WORK/err; sets RC and ELAPSED_MS.
run_launch() {
  local start
  start=$(now_ms)
  timeout -s KILL 14 "$LAUNCH" "$@" >"$WORK/out" 2>"$WORK/err"
  RC=$?
  ELAPSED_MS=$(( $(now_ms) - start ))
}

# Starts exo-launch in the background (a non-interactive shell starts it with SIGINT ignored:
# the launcher must take SIGINT back).
start_launch() {
  "$LAUNCH" "$@" >"$WORK/out" 2>"$WORK/err" &
  LAUNCHER_PID=$!
}

wait_launch() {
  wait "$LAUNCHER_PID"
  RC=$?
  LAUNCHER_PID=""
}

case "$CASE" in
  all_succeed)
    run_launch "$HERE/all_succeed.yaml"
    expect_rc 0 "$RC"
    # Names are padded to the longest (14 characters).
    expect_line "$WORK/out" "[a             ] hello from a"
    expect_line "$WORK/out" "[a             ] no newline at the end"   # partial line flushed at exit
    expect_line "$WORK/out" "[bb            ] to stdout"
    expect_line "$WORK/err" "[bb            ]! to stderr"
    expect_line "$WORK/out" "[longer_name_12] first"                   # "\r\n" ends one line
    expect_line "$WORK/out" "[longer_name_12] second"
    expect_count "$WORK/out" "[longer_name_12] " 2
    expect_line "$WORK/out" "[exo-launch    ] exit code 0"
    expect_line "$WORK/out" "every process exited"
    [ "$(grep -cE '^\[exo-launch    \] (a|bb|longer_name_12) +[0-9]+  exit 0 .* ok$' "$WORK/out")" = 3 ] ||
      fail "the final table does not show three 'exit 0 ... ok' rows"
    ;;

  required_failure)
    run_launch "$HERE/required_failure.yaml" --set "marker=$MARKER"
    expect_rc 1 "$RC"
    expect_line "$WORK/err" "[failing   ]! failing now"
    expect_line "$WORK/out" "failing exited: exit 3"
    expect_line "$WORK/out" "[trapper   ] got-INT"
    expect_line "$WORK/out" "sent SIGINT to trapper, plain"
    expect_no_line "$WORK/out" "sent SIGTERM"
    expect_no_line "$WORK/out" "should not run"
    grep -qE "^\[exo-launch\] failing +[0-9]+  exit 3 .*FAILED$" "$WORK/out" || fail "no FAILED row for 'failing'"
    grep -qE "^\[exo-launch\] trapper +[0-9]+  exit 130 .*stopped$" "$WORK/out" || fail "trapper not 'stopped'"
    grep -qE "^\[exo-launch\] plain +[0-9]+  SIGINT .*stopped$" "$WORK/out" || fail "plain not 'stopped'"
    grep -qE "^\[exo-launch\] late +-  not started .*not started$" "$WORK/out" || fail "late not 'not started'"
    # 'failing' fails at 0.5 s and the workers exit within one 0.1 s sleep of SIGINT, so the run
    # must end well inside the 3 s grace period: 2.0 s leaves > 10x slack for a loaded VM.
    [ "$ELAPSED_MS" -lt 2000 ] || fail "took ${ELAPSED_MS} ms, expected < 2000 ms (grace period 3 s)"
    expect_no_orphans 500
    ;;

  optional_failure)
    run_launch "$HERE/optional_failure.yaml"
    expect_rc 1 "$RC"
    expect_line "$WORK/err" "flaky (required: false) failed; the run goes on"
    expect_line "$WORK/out" "[worker    ] worker finished"
    grep -qE "^\[exo-launch\] flaky +[0-9]+  exit 4 .*FAILED \(optional\)$" "$WORK/out" || fail "no FAILED row for flaky"
    grep -qE "^\[exo-launch\] worker +[0-9]+  exit 0 .*ok$" "$WORK/out" || fail "worker not 'ok'"
    ;;

  sigint)
    start_launch "$HERE/interrupt.yaml" --set "marker=$MARKER"
    wait_ready 3
    t0=$(now_ms)
    kill -INT "$LAUNCHER_PID"
    wait_launch
    stop_ms=$(( $(now_ms) - t0 ))
    expect_rc 130 "$RC"   # 128 + SIGINT: interrupted, every process ended as asked
    expect_line "$WORK/out" "received SIGINT"
    expect_count "$WORK/out" "] got-INT" 3
    expect_no_line "$WORK/out" "got-TERM"
    [ "$(grep -cE '^\[exo-launch\] (one|two|three) +[0-9]+  exit 0 .* ok$' "$WORK/out")" = 3 ] ||
      fail "not every worker exited 0 after SIGINT"
    # Each worker reacts within its 0.1 s sleep; 2 s is far below the 5 s grace period.
    [ "$stop_ms" -lt 2000 ] || fail "stopping took ${stop_ms} ms"
    expect_no_orphans 200
    ;;

  sigterm)
    start_launch "$HERE/interrupt.yaml" --set "marker=$MARKER"
    wait_ready 3
    kill -TERM "$LAUNCHER_PID"
    wait_launch
    expect_rc 143 "$RC"   # 128 + SIGTERM
    expect_count "$WORK/out" "] got-TERM" 3
    expect_no_line "$WORK/out" "got-INT"
    expect_no_orphans 200
    ;;

  escalation)
    run_launch "$HERE/escalation.yaml" --set "marker=$MARKER"
    expect_rc 1 "$RC"     # a process that needed SIGKILL is a failure
    expect_line "$WORK/out" "[short     ] short done"
    expect_line "$WORK/out" "every terminal process exited: stopping the others"
    expect_line "$WORK/out" "sent SIGINT to stubborn (next step in 1 s)"
    expect_line "$WORK/out" "sent SIGTERM to stubborn (next step in 1 s)"
    expect_line "$WORK/out" "[stubborn  ] got-TERM"
    expect_line "$WORK/out" "sent SIGKILL to stubborn"
    grep -qE "^\[exo-launch\] stubborn +[0-9]+  SIGKILL .*FAILED$" "$WORK/out" || fail "no SIGKILL/FAILED row"
    grep -qE "^\[exo-launch\] short +[0-9]+  exit 0 .*ok$" "$WORK/out" || fail "short not 'ok'"
    # 0.3 s run + 1 s grace + 1 s terminate timeout = 2.3 s at least; 4 s bounds scheduling slack.
    [ "$ELAPSED_MS" -ge 2250 ] && [ "$ELAPSED_MS" -lt 4000 ] ||
      fail "took ${ELAPSED_MS} ms, expected 2300..4000 ms"
    expect_no_orphans 500
    ;;

  second_sigint)
    start_launch "$HERE/stubborn.yaml" --set "marker=$MARKER"
    wait_ready 1
    t0=$(now_ms)
    kill -INT "$LAUNCHER_PID"
    sleep 0.3
    kill -INT "$LAUNCHER_PID"
    wait_launch
    stop_ms=$(( $(now_ms) - t0 ))
    expect_rc 130 "$RC"
    expect_line "$WORK/out" "received SIGINT again: next step now"
    expect_line "$WORK/out" "[stubborn  ] got-TERM"
    # The second SIGINT must skip the 10 s grace period: done in well under 2 s.
    [ "$stop_ms" -lt 2000 ] || fail "stopping took ${stop_ms} ms (grace period 10 s)"
    expect_no_orphans 200
    ;;

  bad_files)
    count=0
    for file in "$HERE"/bad/*.yaml; do
      expected=$(sed -n 's/^# expect: //p' "$file")
      [ -n "$expected" ] || fail "$file has no '# expect:' line"
      run_launch "$file"
      [ "$RC" = 2 ] || fail "$(basename "$file"): exit code $RC, expected 2"
      grep -qF -- "exo-launch: $file" "$WORK/err" || fail "$(basename "$file"): error does not name the file"
      grep -qF -- "$expected" "$WORK/err" || fail "$(basename "$file"): expected '$expected'"
      [ ! -s "$WORK/out" ] || fail "$(basename "$file"): something ran"
      count=$((count + 1))
    done
    run_launch "$HERE/bad/missing_launch_file.yaml"
    expect_rc 2 "$RC"
    expect_line "$WORK/err" "$HERE/bad/missing_launch_file.yaml: cannot open: No such file or directory"
    run_launch "$HERE/substitution.yaml" --set nosuch=1
    expect_rc 2 "$RC"
    expect_line "$WORK/err" "substitution.yaml: --set nosuch: unknown variable (known: launch_dir, build_dir, greeting, target, combined)"
    run_launch "$HERE/substitution.yaml" --set novalue
    expect_rc 2 "$RC"
    expect_line "$WORK/err" "--set novalue: expected KEY=VALUE"
    run_launch "$HERE/substitution.yaml" --no-such-option
    expect_rc 2 "$RC"
    run_launch
    expect_rc 2 "$RC"
    echo "checked $count bad launch files"
    ;;

  substitution)
    run_launch "$HERE/substitution.yaml" --set target=exo
    expect_rc 0 "$RC"
    expect_line "$WORK/out" "[echo      ] combined=hello, exo"
    expect_line "$WORK/out" "[echo      ] env=hello!"
    expect_line "$WORK/out" "[echo      ] launch_dir=$HERE"
    expect_line "$WORK/out" "[echo      ] cwd=$HERE"
    expect_line "$WORK/out" "[echo      ] home=$HOME"
    expect_line "$WORK/out" "[echo      ] fallback=fallback-value"
    expect_line "$WORK/out" "[echo      ] literal=\${not_a_variable}"
    expect_line "$WORK/out" "[echo      ] shell_pid=N"   # a lone '$' reaches the shell
    run_launch "$HERE/substitution.yaml"
    expect_rc 0 "$RC"
    expect_line "$WORK/out" "[echo      ] combined=hello, world"
    ;;

  dry_run)
    run_launch "$HERE/substitution.yaml" --dry-run --set target=exo --set greeting=hi
    expect_rc 0 "$RC"
    expect_line "$WORK/out" "launch 'substitution' from $HERE/substitution.yaml"
    expect_line "$WORK/out" "  launch_dir = $HERE  (built-in)"
    expect_line "$WORK/out" "  build_dir = $(cd "$(dirname "$LAUNCH")" && pwd)  (built-in)"
    expect_line "$WORK/out" "  target = exo  (--set)"
    expect_line "$WORK/out" "  combined = hi, exo  (variables)"
    expect_line "$WORK/out" "  echo: host local, worker, required, starts at +0 s"
    expect_line "$WORK/out" "    cd $HERE && GREETING='hi!' /bin/sh -c 'echo \"combined=hi, exo\";"
    expect_no_line "$WORK/out" "[echo"   # nothing ran
    ;;

  local_yaml)
    # The shipped launch file, against stand-ins for the four executables. The monitor (the
    # terminal process) waits a moment: its exit stops the others with SIGINT, which would kill a
    # stand-in not yet past its echo (the run's end is the terminal process's, as it should be).
    mkdir -p "$WORK/bin"
    for exe in exo-plant exo-observer exo-controller exo-monitor; do
      printf '#!/bin/sh\n%secho "%s $*"\n' "$([ "$exe" = exo-monitor ] && echo 'sleep 1; ')" "$exe" >"$WORK/bin/$exe"
      chmod +x "$WORK/bin/$exe"
    done
    local_file="$HERE/../../../launch/local.yaml"
    run_launch "$local_file" --dry-run --set "build_dir=$WORK/bin" --set domain_id=7
    expect_rc 0 "$RC"
    for name in plant observer controller monitor; do
      expect_line "$WORK/out" "    $WORK/bin/exo-$name "
    done
    expect_line "$WORK/out" "  monitor: host local, terminal, required"
    expect_line "$WORK/out" "--domain 7"
    run_launch "$local_file" --set "build_dir=$WORK/bin" --set domain_id=7 --set device=left-leg
    expect_rc 0 "$RC"
    expect_line "$WORK/out" "[plant     ] exo-plant "
    expect_line "$WORK/out" "[monitor   ] exo-monitor "
    grep -qE '^\[monitor   \] exo-monitor .*nominal\.yaml --domain 7 --mode realtime --device left-leg --output ?$' "$WORK/out" || fail "monitor args not resolved"
    for name in plant observer controller; do
      grep -qE "^\[$name *\] exo-$name .*nominal\.yaml --domain 7 --mode realtime --device left-leg$" "$WORK/out" ||
        fail "$name args not resolved"
    done
    # live=ADDRESS:PORT reaches the monitor alone as --live.
    run_launch "$local_file" --dry-run --set "build_dir=$WORK/bin" --set live=127.0.0.1:8765
    expect_rc 0 "$RC"
    grep -qE "^    $WORK/bin/exo-monitor .* --live 127\.0\.0\.1:8765" "$WORK/out" || fail "the monitor did not get --live"
    [ "$(grep -c -- '--live' "$WORK/out")" -eq 1 ] || fail "--live given to another process than the monitor"
    run_launch "$local_file" --set "build_dir=$WORK/nonexistent"
    expect_rc 2 "$RC"
    expect_line "$WORK/err" "processes[0].command: '$WORK/nonexistent/exo-plant' does not exist"
    ;;

  domain_in_use)
    # A real exo-plant of device exo already waits on the domain: exo-launch's pre-flight
    # (exo-doctor --domain-free beside it) refuses the run before anything starts, naming it; the
    # same run for another device, or on another domain, goes ahead.
    mkdir -p "$WORK/bin"
    for exe in exo-plant exo-observer exo-controller exo-monitor; do
      printf '#!/bin/sh\necho "%s $*"\n' "$exe" >"$WORK/bin/$exe"
      chmod +x "$WORK/bin/$exe"
    done
    domain=$((100 + $$ % 100))
    bin_dir=$(dirname "$LAUNCH")
    "$bin_dir/exo-plant" "$HERE/../../../scenarios/nominal.yaml" --domain "$domain" --peer-timeout 12 \
      >"$WORK/plant.log" 2>&1 &
    plant_pid=$!
    sleep 1
    local_file="$HERE/../../../launch/local.yaml"
    run_launch "$local_file" --set "build_dir=$WORK/bin" --set domain_id="$domain"
    expect_rc 2 "$RC"
    expect_line "$WORK/err" "domain $domain is in use by device 'exo'"
    echo "refused: $(cat "$WORK/err")"
    ! grep -q '^\[plant' "$WORK/out" || fail "a process started on a domain in use"
    run_launch "$local_file" --set "build_dir=$WORK/bin" --set domain_id="$domain" --set device=other
    expect_rc 0 "$RC"
    kill "$plant_pid" 2>/dev/null; wait "$plant_pid" 2>/dev/null
    run_launch "$local_file" --set "build_dir=$WORK/bin" --set domain_id="$domain"
    expect_rc 0 "$RC"
    ;;

  transport)
    # transport / discovery_server: the options reach the exo programs (and only those), the
    # server (a stand-in fastdds) starts first and is stopped once the others have exited.
    mkdir -p "$WORK/bin"
    for exe in exo-plant exo-observer; do
      printf '#!/bin/sh\necho "%s $*"\n' "$exe" >"$WORK/bin/$exe"
      chmod +x "$WORK/bin/$exe"
    done
    printf '#!/bin/sh\ntrap "echo server got SIGINT; exit 0" INT\necho "server $* %s"\nwhile :; do sleep 0.05; done\n' \
      "$MARKER" >"$WORK/bin/fastdds"
    chmod +x "$WORK/bin/fastdds"
    cat >"$WORK/transport.yaml" <<EOF
name: transport
transport: udp
discovery_server: {port: 14999, command: $WORK/bin/fastdds}
processes:
  - {name: plant, command: $WORK/bin/exo-plant, args: ["s.yaml"]}
  - {name: observer, command: $WORK/bin/exo-observer, args: ["s.yaml"], transport: auto, start_delay_s: 0.3}
  - {name: other, command: /bin/sh, args: ["-c", "echo other \$*", "x"]}
EOF
    run_launch "$WORK/transport.yaml" --dry-run
    expect_rc 0 "$RC"
    expect_line "$WORK/out" "  discovery_server: host local, service, required, starts at +0 s"
    expect_line "$WORK/out" "    $WORK/bin/fastdds discovery -i 0 -l 127.0.0.1 -p 14999"
    run_launch "$WORK/transport.yaml"
    expect_rc 0 "$RC"
    expect_line "$WORK/out" "] server discovery -i 0 -l 127.0.0.1 -p 14999"
    expect_line "$WORK/out" "] exo-plant s.yaml --transport udp --discovery-server 127.0.0.1:14999"
    expect_line "$WORK/out" "] exo-observer s.yaml --transport auto --discovery-server 127.0.0.1:14999"
    expect_line "$WORK/out" "] other"
    expect_no_line "$WORK/out" "--transport udp --discovery-server 127.0.0.1:14999 x"
    expect_line "$WORK/out" "server got SIGINT"
    # Started first, stopped last: its start is the first, its SIGINT comes after the observer ended.
    grep -m1 "started " "$WORK/out" | grep -qF "started discovery_server" || fail "the server was not started first"
    [ "$(grep -n "sent SIGINT to discovery_server" "$WORK/out" | cut -d: -f1)" -gt \
      "$(grep -n "exo-observer s.yaml" "$WORK/out" | cut -d: -f1)" ] || fail "the server was stopped before the others ended"
    grep -qE "discovery_server +[0-9]+ +exit 0 .* ok" "$WORK/out" || fail "the server's outcome is not 'exit 0 ok'"
    expect_no_orphans 1000
    ;;

  security)
    # security: the keystore reaches every exo program (and only those) as --security; the
    # pre-flight's domain check joins with it too (a missing keystore refuses the run).
    mkdir -p "$WORK/bin"
    "$(dirname "$LAUNCH")/exo-security" create "$WORK/keys" >/dev/null
    for exe in exo-plant exo-monitor; do
      printf '#!/bin/sh\necho "%s $*"\n' "$exe" >"$WORK/bin/$exe"
      chmod +x "$WORK/bin/$exe"
    done
    cat >"$WORK/security.yaml" <<EOF
name: security
security: \${launch_dir}/keys
processes:
  - {name: plant, command: $WORK/bin/exo-plant, args: ["s.yaml"]}
  - {name: monitor, command: $WORK/bin/exo-monitor, args: ["s.yaml"]}
  - {name: other, command: /bin/sh, args: ["-c", "echo other \$*", "x"]}
EOF
    run_launch "$WORK/security.yaml"
    expect_rc 0 "$RC"
    expect_line "$WORK/out" "] exo-plant s.yaml --security $WORK/keys"
    expect_line "$WORK/out" "] exo-monitor s.yaml --security $WORK/keys"
    expect_no_line "$WORK/out" "--security $WORK/keys x"
    rm -rf "$WORK/keys"
    run_launch "$WORK/security.yaml"
    expect_rc 2 "$RC"
    expect_line "$WORK/err" "keys: no such keystore folder"
    ! grep -q '^\[plant' "$WORK/out" || fail "a process started without its keystore"
    ;;

  pdeathsig)
    start_launch "$HERE/pdeathsig.yaml" --set "marker=$MARKER"
    wait_ready 2
    [ "$(pgrep -c -P "$LAUNCHER_PID")" = 2 ] || fail "expected 2 running children, found: $(pgrep -a -P "$LAUNCHER_PID")"
    kill -KILL "$LAUNCHER_PID"
    wait "$LAUNCHER_PID" 2>/dev/null
    LAUNCHER_PID=""
    # SIGTERM from PR_SET_PDEATHSIG is immediate; 1 s covers the shell's 0.1 s sleep and scheduling.
    expect_no_orphans 1000
    ;;

  terminal)
    run_launch "$HERE/terminal.yaml" --set "marker=$MARKER"
    expect_rc 0 "$RC"
    expect_line "$WORK/out" "[monitor   ] monitor summary"
    expect_line "$WORK/out" "every terminal process exited: stopping the others (not starting: delayed)"
    expect_line "$WORK/out" "[worker    ] worker stopping"
    expect_no_line "$WORK/out" "should not run"
    grep -qE "^\[exo-launch\] monitor +[0-9]+  exit 0 .*ok$" "$WORK/out" || fail "monitor not 'ok'"
    grep -qE "^\[exo-launch\] worker +[0-9]+  exit 0 .*ok$" "$WORK/out" || fail "worker not 'ok'"
    grep -qE "^\[exo-launch\] plain +[0-9]+  SIGINT .*stopped$" "$WORK/out" || fail "plain not 'stopped'"
    grep -qE "^\[exo-launch\] delayed +-  not started" "$WORK/out" || fail "delayed not 'not started'"
    # 0.5 s monitor + one 0.1 s sleep to stop the workers; 2 s bounds scheduling slack.
    [ "$ELAPSED_MS" -lt 2000 ] || fail "took ${ELAPSED_MS} ms"
    expect_no_orphans 200
    ;;

  leftovers)
    run_launch "$HERE/leftovers.yaml" --set "marker=$MARKER"
    expect_rc 0 "$RC"
    expect_line "$WORK/out" "[spawner   ] spawned"
    # Both jobs are orphaned when 'spawner' exits (re-parented to the launcher, a subreaper); the
    # first is still in spawner's process group, the second (setsid) is not.
    expect_line "$WORK/out" "stopping what the processes left behind: process groups of [spawner], 2 orphan(s)"
    # SIGTERM ends the sleeps at once: the run must not wait for the 30 s sleeps.
    [ "$ELAPSED_MS" -lt 3000 ] || fail "took ${ELAPSED_MS} ms"
    expect_no_orphans 0
    ;;

  shm)
    old="/dev/shm/fastrtps_exotest_${MARKER}_old"
    : >"$old"   # predates the run: must survive
    sleep 0.05
    start_launch "$HERE/shm.yaml" --set "marker=$MARKER" --set "go_file=$WORK/go"
    wait_ready 1
    exec 9<"/dev/shm/fastrtps_exotest_${MARKER}_busy"   # held open by a live process: must survive
    : >"$WORK/go"   # now the process may exit
    wait_launch
    expect_rc 0 "$RC"
    for gone in fastrtps_exotest_"${MARKER}"_stale fast_datasharing_exotest_"${MARKER}"_stale \
                sem.fastrtps_exotest_"${MARKER}"_stale; do
      [ ! -e "/dev/shm/$gone" ] || fail "/dev/shm/$gone was not removed"
    done
    [ -e "$old" ] || fail "$old (older than the run) was removed"
    [ -e "/dev/shm/fastrtps_exotest_${MARKER}_busy" ] || fail "the file in use was removed"
    [ -e "/dev/shm/exotest_${MARKER}_other" ] || fail "a non-Fast DDS file was removed"
    grep -qE "removed [0-9]+ stale Fast DDS shared-memory file\(s\) from /dev/shm \([1-9][0-9]* in use by live processes kept\)" "$WORK/out" ||
      fail "the file in use is not reported as kept"
    exec 9<&-
    ;;

  *)
    echo "unknown case '$CASE'"
    exit 2
    ;;
esac
echo "PASS [$CASE]"
