#!/usr/bin/env bash
# exo-launch across hosts, with a real OpenSSH server: three network namespaces (a, b, c) on a
# bridge (MTU 1500: see MTU below), one sshd in b and one in c (a throwaway host key, user key and
# authorized_keys), and exo-launch in a with three_hosts.yaml: the plant local in a, the observer
# and the controller over ssh in b, the monitor in c; b and c run the installed layout (cmake
# --install into a prefix), a the build tree. Checks, in order:
#   - --dry-run prints each host's pre-flight, what each host offers (real-time rights, clock source,
#     NTP, the same clock as this host) and each process's exact ssh command, starts nothing;
#   - lockstep: the monitor's series.csv (written in c) equals exo-sim's byte for byte, and c
#     reassembled no IP fragment (the QoS's datagrams fit a 1500-byte frame);
#   - real time at 1 kHz, a 3 s copy of nominal: exit 0, the figures printed;
#   - DDS Security: the keystore with the launcher, b and c each an export of their roles only
#     (hosts[].security): lockstep of the 3 s copy equals exo-sim, every process secure;
#   - SIGINT to exo-launch: SIGINT, SIGTERM and SIGKILL reach two shells on b, which report them;
#   - exo-launch SIGKILLed with those shells running: the one ignoring SIGTERM is gone within 5 s;
#   - a key the host refuses: the error names host and user, exit 2, nothing started;
#   - a host whose bin folder holds another build (a stub exo-monitor): refused naming both builds;
#   - exo-launch SIGKILLed mid-run: no exo process is left in any namespace within 5 s
#     (ssh dies by PDEATHSIG, sshd closes the session, the remote wrapper sends SIGTERM and, 2 s
#     later, SIGKILL: docs/launch.md, "Remote hosts");
#   - multicast blocked in every namespace (iptables): without a discovery server the start rule
#     gives up (exit 3); with `discovery_server` on b and `transport: udp`, lockstep = exo-sim;
#   - no process left in the namespaces after each run; the namespaces, the bridge, the sshds,
#     the temp files and this test's /dev/shm files are removed at the end, also on failure.
# Exits 77 (skipped) only where network namespaces or sshd are not available (not root, no ip,
# no /usr/sbin/sshd).
# Usage: multihost_test.sh <bin-dir> <source-dir> <domain-offset>
BIN=$1 SRC=$2
skip() {
  echo "SKIP: $*"
  exit 77
}
[ "$(id -u)" -eq 0 ] || skip "network namespaces need root"
for tool in ip nsenter ssh ssh-keygen setsid iptables fastdds; do
  command -v "$tool" > /dev/null || skip "'$tool' is not installed"
done
SSHD=/usr/sbin/sshd
[ -x "$SSHD" ] || skip "$SSHD is not installed (scripts/setup.sh installs openssh-server)"

source "$(dirname "$0")/../distributed/lib.sh"
LAUNCH_FILE="$(cd "$HERE/../multihost" && pwd)/three_hosts.yaml"
claim_domain "$3"

# The namespaces a, b, c on a bridge (netns_lib.sh: make_hosts, netns_teardown). An ordinary
# Ethernet MTU (EXO_MULTIHOST_MTU overrides, e.g. 9000): the QoS caps every UDP datagram at 1400
# bytes (idl/qos_profiles.xml), so the 64 KB lockstep sample-log batches go as RTPS fragments,
# never IP-fragmented (checked after the lockstep run: docs/launch.md, "Network").
source "$(dirname "$0")/netns_lib.sh"
TAG="exomh$$"                       # <= 12 characters: interface names stay within 15
SUBNET="10.213.$(($$ % 250))"       # a /24 of its own per test run
SSHD_PIDS=()

# Those processes of the namespaces that are exo programs, as "pid comm".
exo_in_namespaces() {
  local pid comm
  for pid in $(netns_pids); do
    comm=$(cat "/proc/$pid/comm" 2> /dev/null) || continue
    case $comm in exo-*) echo "$pid $comm" ;; esac
  done
}

# The sshds (in this shell's job table), then what netns_lib.sh made.
teardown() {
  local pid
  for pid in ${SSHD_PIDS[@]+"${SSHD_PIDS[@]}"}; do
    kill -TERM "$pid" 2> /dev/null || true
    wait "$pid" 2> /dev/null || true
  done
  SSHD_PIDS=()
  netns_teardown
}
multihost_cleanup() {
  local rc=$?
  teardown
  (exit $rc)
  netns_cleanup  # also lib.sh's cleanup: this test's /dev/shm files, the work folder (kept on failure)
}
trap multihost_cleanup EXIT

make_hosts a b c
log "namespaces ${NAMESPACES[*]} on bridge $BRIDGE ($SUBNET.0/24): a ${ADDRESS[a]} (launcher, plant), b ${ADDRESS[b]} (observer, controller), c ${ADDRESS[c]} (monitor)"

# --- keys and the sshds ----------------------------------------------------------------------
KEYS="$WORK/keys"
mkdir -m 700 "$KEYS"
ssh-keygen -q -t ed25519 -N '' -C "exo multihost test host" -f "$KEYS/host_key"
ssh-keygen -q -t ed25519 -N '' -C "exo multihost test user" -f "$KEYS/id_user"
ssh-keygen -q -t ed25519 -N '' -C "exo multihost test, not authorized" -f "$KEYS/id_refused"
cp "$KEYS/id_user.pub" "$KEYS/authorized_keys"
: > "$KEYS/known_hosts"
for x in b c; do echo "${ADDRESS[$x]} $(cut -d' ' -f1,2 "$KEYS/host_key.pub")" >> "$KEYS/known_hosts"; done
mkdir -p /run/sshd  # sshd's privilege-separation directory (the package creates it at boot)
USER_NAME=$(id -un)
for x in b c; do
  cat > "$WORK/sshd-$x.conf" << EOF
ListenAddress ${ADDRESS[$x]}
Port 22
HostKey $KEYS/host_key
AuthorizedKeysFile $KEYS/authorized_keys
AllowUsers $USER_NAME
PermitRootLogin prohibit-password
PubkeyAuthentication yes
PasswordAuthentication no
KbdInteractiveAuthentication no
UsePAM no
StrictModes no
PidFile none
EOF
  in_ns "$x" "$SSHD" -D -e -f "$WORK/sshd-$x.conf" > "$WORK/sshd-$x.log" 2>&1 &
  SSHD_PIDS+=($!)
done
for x in b c; do
  wait_for_line "$WORK/sshd-$x.log" "Server listening on ${ADDRESS[$x]}" 10
done
for x in b c; do  # across the bridge: a TCP connection from a to each sshd
  in_ns a timeout 5 bash -c "exec 3<> /dev/tcp/${ADDRESS[$x]}/22" ||
    fail "namespace a cannot reach ${ADDRESS[$x]}:22 over the bridge $BRIDGE"
done
log "sshd listening in b and c (pids ${SSHD_PIDS[*]}), reachable from a"

IDENTITY=$("$BIN/exo-launch" --version)
# The remote hosts run the installed layout (cmake --install: bin/, share/exo/ with the QoS file),
# as a host set up from the Debian package does; the launcher's host runs the build tree.
PREFIX="$WORK/installed"
cmake --install "$BIN/.." --prefix "$PREFIX" > "$WORK/install.log" 2>&1 || { cat "$WORK/install.log"; fail "cmake --install failed"; }
[ -x "$PREFIX/bin/exo-observer" ] && [ -f "$PREFIX/share/exo/qos_profiles.xml" ] ||
  fail "cmake --install left no bin/exo-observer or share/exo/qos_profiles.xml under $PREFIX"
log "installed layout for the remote hosts: $PREFIX ($(ls "$PREFIX/bin" | wc -l) programs)"
SETS=(--set "address_b=${ADDRESS[b]}" --set "address_c=${ADDRESS[c]}" --set "user=$USER_NAME"
  --set "identity_file=$KEYS/id_user" --set "known_hosts_file=$KEYS/known_hosts" --set "work_dir=$WORK"
  --set "bin_dir=$PREFIX/bin" --set "build_dir=$BIN" --set "domain_id=$d")
# launch NAME ARGS...: exo-launch in namespace a, output to $WORK/NAME.out/.err, exit code in RC_LAUNCH.
launch() {
  local name=$1
  shift
  RC_LAUNCH=0
  in_ns a "$BIN/exo-launch" "$LAUNCH_FILE" --color never "${SETS[@]}" "$@" > "$WORK/$name.out" 2> "$WORK/$name.err" ||
    RC_LAUNCH=$?
  cat "$WORK/$name.out" "$WORK/$name.err" > "$WORK/$name.all"  # the processes write to both
}
show() { sed "s/^/  $1| /" "$WORK/$1.out" "$WORK/$1.err"; }
# The kernel's drop counters per namespace (UDP receive-buffer overflows, IP reassembly failures):
# what a stalled reliable stream across the bridge comes from.
drop_counters() {
  local x
  for x in a b c; do
    in_ns "$x" awk -v ns="$x" '
      $1 == "Ip:" && !ip_names { for (i = 2; i <= NF; ++i) ipn[i] = $i; ip_names = 1; next }
      $1 == "Ip:" { for (i = 2; i <= NF; ++i) if (ipn[i] == "ReasmFails" || ipn[i] == "ReasmReqds") ipv = ipv " " ipn[i] " " $i; next }
      $1 == "Udp:" && !udp_names { for (i = 2; i <= NF; ++i) un[i] = $i; udp_names = 1; next }
      $1 == "Udp:" { for (i = 2; i <= NF; ++i) if (un[i] == "RcvbufErrors" || un[i] == "InErrors") uv = uv " " un[i] " " $i }
      END { print "  " ns ": IP" ipv "; UDP" uv }' /proc/net/snmp
  done
}
expect_no_exo_left() {
  local left
  left=$(exo_in_namespaces)
  [ -z "$left" ] || fail "exo processes left in the namespaces after $1: $left"
}
# kill_launcher_and_time PID GIVE_UP_S WHAT LEFT_FN: SIGKILLs exo-launch PID and sets GONE_S to the
# seconds until LEFT_FN prints nothing; fails naming WHAT if it still does GIVE_UP_S after the kill.
kill_launcher_and_time() {
  local launcher=$1 give_up_s=$2 what=$3 left_fn=$4 t_kill
  kill -KILL "$launcher"
  t_kill=$(date +%s.%N)
  wait "$launcher" 2> /dev/null || true
  while [ -n "$($left_fn)" ]; do
    python3 -c "import sys; sys.exit(float(sys.argv[2]) - float(sys.argv[1]) > float(sys.argv[3]))" \
      "$t_kill" "$(date +%s.%N)" "$give_up_s" || fail "$what still run $give_up_s s after exo-launch was killed: $($left_fn)"
    sleep 0.05
  done
  GONE_S=$(python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.2f}')" "$t_kill" "$(date +%s.%N)")
}

# --- dry run -------------------------------------------------------------------------------------
launch dry-run --dry-run
[ "$RC_LAUNCH" -eq 0 ] || { show dry-run; fail "--dry-run exited $RC_LAUNCH"; }
for x in b c; do
  grep -q "^pre-flight of host $x:" "$WORK/dry-run.out" || { show dry-run; fail "--dry-run prints no pre-flight of host $x"; }
  # What each host offers (real-time rights, clock); the namespaces share this machine's boot.
  line=$(grep "^exo-launch: host '$x' " "$WORK/dry-run.out") || { show dry-run; fail "the pre-flight reports nothing of host $x"; }
  log "$line"
  case $line in
    *"real time: root"*"clock source "*"this host's clock (the same boot)"*) ;;
    *) fail "host $x's report does not give root, its clock source and the shared clock: $line" ;;
  esac
done
for p in observer controller monitor; do
  grep -A1 "^  $p: host " "$WORK/dry-run.out" | grep -q "^    ssh -o BatchMode=yes -o StrictHostKeyChecking=yes " ||
    { show dry-run; fail "--dry-run prints no ssh command for $p"; }
done
! grep -q "^\[" "$WORK/dry-run.out" || fail "--dry-run started something"
log "dry run: pre-flight of b and c passed; the observer's command:"
grep -A1 "^  observer: host " "$WORK/dry-run.out" | tail -1 | cut -c1-400

# --- lockstep equals exo-sim ---------------------------------------------------------------------
scenario="$SRC/scenarios/nominal.yaml"
run_sim "$scenario" "$WORK/sim"
t0=$SECONDS
launch lockstep --set "scenario=$scenario" --set mode=lockstep --set "run_folder=$WORK/lockstep-run"
[ "$RC_LAUNCH" -eq 0 ] || { show lockstep; drop_counters; fail "the lockstep run exited $RC_LAUNCH (MTU $MTU)"; }
expect_run_folder "$WORK/lockstep-run"
same_as_sim "$WORK/sim" "$WORK/lockstep-run"
for p in observer controller monitor; do
  grep -q "^\[$p *\]! exo-launch: remote pid [0-9]* (its own process group)" "$WORK/lockstep.err" ||
    { show lockstep; fail "$p did not run through the remote wrapper"; }
done
for p in plant observer controller monitor; do  # each ends on its own at the run's end
  grep -q "^\[exo-launch\] $p  *[0-9]*  exit 0 .* ok$" "$WORK/lockstep.out" ||
    { show lockstep; fail "$p did not end with exit 0"; }
done
expect_no_exo_left "the lockstep run"
# The sample log reached the monitor in c in whole frames: no datagram needed IP reassembly.
reassemblies=$(in_ns c awk '$1 == "Ip:" && !n { for (i = 2; i <= NF; ++i) if ($i == "ReasmReqds") f = i; n = 1; next }
  $1 == "Ip:" { print $f }' /proc/net/snmp)
[ "$reassemblies" = 0 ] || { drop_counters; fail "the monitor's namespace reassembled $reassemblies IP fragments at MTU $MTU: a datagram larger than the frame (the QoS's maxMessageSize)"; }
log "lockstep through three hosts: series.csv, chattering files and metrics equal exo-sim's ($(wc -l < "$WORK/sim/series.csv") lines, $((SECONDS - t0)) s)"
grep -E "exo-plant: finished|loop round trip p50" "$WORK/lockstep.all" | sed 's/^/  /'
drop_counters

# --- real time, 1 kHz, 3 s ---------------------------------------------------------------------
"$BIN/exo-sim" "$scenario" --print-scenario --duration 3 > "$WORK/short.yaml" 2> "$WORK/short.log" ||
  fail "cannot shorten $scenario: $(cat "$WORK/short.log")"
# SCHED_FIFO 80 for the control processes, as realtime_test.sh (default scheduling misses most
# periods here once UDP carries every hop).
fifo=0
if chrt -f 80 true 2> /dev/null; then fifo=80; fi
launch realtime --set "scenario=$WORK/short.yaml" --set mode=realtime --set "run_folder=$WORK/realtime-run" \
  --set "fifo_priority=$fifo"
[ "$RC_LAUNCH" -eq 0 ] || { show realtime; fail "the real-time run exited $RC_LAUNCH"; }
expect_run_folder "$WORK/realtime-run"
read -r samples misses <<< "$(plant_misses "$WORK/realtime.all")"
[ "${samples:-0}" -eq 3000 ] || { show realtime; fail "the plant ran ${samples:-no} samples, expected 3000"; }
expect_no_exo_left "the real-time run"
log "real time at 1 kHz through three hosts (SCHED_FIFO priority $fifo, 0 = refused here; figures only):"
grep -E "exo-plant: (finished|stopped)|samples logged|loop round trip p50" "$WORK/realtime.all" | sed 's/^/  /'
python3 - "$WORK/realtime-run/summary.json" << 'PY' || fail "summary.json of the real-time run is incomplete"
import json, sys
s = json.load(open(sys.argv[1]))
loop = s["latency"]["loop_round_trip"]
print(f"  loop round trip p50 {loop['p50_us']:.0f} µs, p99 {loop['p99_us']:.0f} µs; plant deadline misses "
      f"{s['plant']['deadline_misses']} of {s['plant']['samples']}; monitor lost {s['monitor']['lost_samples']}")
# The namespaces share this machine's clock (one boot id): the hops are exact. The two-way
# exchange through the statuses (over the bridge) must agree: its bound contains the true 0.
for name in ("observer", "controller"):
    c = s["clocks"][name]
    if not c["known"] or not c["same_clock_as_plant"]:
        sys.exit(f"clocks.{name}: {c}: the namespaces share one clock")
    off, unc = c["exchanged_offset_ns"], c["exchanged_uncertainty_ns"]
    if off is None:
        sys.exit(f"clocks.{name}: no status exchange in the run")
    print(f"  {name}'s clock against the plant's from the status exchange: {off / 1e3:+.1f} ± {unc / 1e3:.1f} µs "
          f"(true: 0, one clock)")
    if abs(off) > unc:
        sys.exit(f"clocks.{name}: the exchange puts the offset at {off} ± {unc} ns, which excludes the true 0")
PY

# --- DDS Security across the hosts: each host holds only its roles' identities ------------------
# The keystore stays with the launcher (a); b gets an export of the observer's and the
# controller's identities, c of the monitor's (no CA key anywhere but a): hosts[].security, through
# three_hosts.yaml's security variables.
"$BIN/exo-security" create "$WORK/keystore" > /dev/null || fail "exo-security create failed"
"$BIN/exo-security" export "$WORK/keystore" --roles observer,controller --to "$WORK/host-b-keys" > /dev/null
"$BIN/exo-security" export "$WORK/keystore" --roles monitor --to "$WORK/host-c-keys" > /dev/null
[ ! -e "$WORK/host-b-keys/private" ] && [ ! -e "$WORK/host-c-keys/controller" ] || fail "an export holds more than its roles"
SECURE_SETS=(--set "security=$WORK/keystore" --set "security_b=$WORK/host-b-keys" --set "security_c=$WORK/host-c-keys")
run_sim "$WORK/short.yaml" "$WORK/sim-short"
launch secure-dry-run --dry-run "${SECURE_SETS[@]}"
# command_of P: the dry run's (multi-line) command of process P.
command_of() { awk -v p="  $1: host " 'index($0, p) == 1 { on = 1; next } /^  [a-z_]+: host / { on = 0 } on' "$WORK/secure-dry-run.out"; }
for p in observer:b controller:b monitor:c; do
  command_of "${p%:*}" | grep -qF -- "--security $WORK/host-${p#*:}-keys" ||
    { show secure-dry-run; fail "${p%:*}'s command on ${p#*:} does not give ${p#*:}'s keys"; }
done
launch secure --set "scenario=$WORK/short.yaml" --set mode=lockstep --set "run_folder=$WORK/secure-run" \
  "${SECURE_SETS[@]}"
[ "$RC_LAUNCH" -eq 0 ] || { show secure; fail "the secure lockstep run exited $RC_LAUNCH"; }
for p in plant observer controller monitor; do
  grep -q "secure as $p" "$WORK/secure.all" || { show secure; fail "$p did not run secure"; }
done
same_as_sim "$WORK/sim-short" "$WORK/secure-run"
expect_no_exo_left "the secure run"
log "DDS Security across three hosts (each with its roles' identities only): lockstep equals exo-sim"

# --- the stop sequence reaches the remote process ----------------------------------------------
# Two shells on host b: one ends at SIGINT, one ignores SIGINT and SIGTERM (it reports each), so
# the launcher's Ctrl-C must go SIGINT -> SIGTERM -> SIGKILL, each through ssh to b.
marker="exo-multihost-stop-$$"
cat > "$WORK/stop.yaml" << EOF
name: remote-stop
hosts:
  - name: b
    address: ${ADDRESS[b]}
    user: $USER_NAME
    identity_file: $KEYS/id_user
    known_hosts_file: $KEYS/known_hosts
    working_dir: $WORK
    bin_dir: /bin
processes:
  - name: polite
    host: b
    command: sh
    args: ["-c", "trap 'echo got SIGINT; exit 0' INT; echo ready; while :; do sleep 0.1; done", "$marker"]
  - name: stubborn
    host: b
    command: sh
    args: ["-c", "trap 'echo got SIGINT' INT; trap 'echo got SIGTERM' TERM; echo ready; while :; do sleep 0.1; done", "$marker"]
shutdown: {grace_period_s: 1, terminate_timeout_s: 1}
EOF
in_b_left() {
  local pid
  for pid in $(ip netns pids "$TAG-b"); do tr '\0' ' ' < "/proc/$pid/cmdline" 2> /dev/null; echo; done | grep "$marker" || true
}
nsenter "--net=/run/netns/$TAG-a" -- "$BIN/exo-launch" "$WORK/stop.yaml" --color never > "$WORK/stop.log" 2>&1 &
launcher=$!
wait_for_line "$WORK/stop.log" "^\[polite *\] ready" 15
wait_for_line "$WORK/stop.log" "^\[stubborn *\] ready" 15
[ "$(in_b_left | wc -l)" -ge 2 ] || fail "the two shells are not running in namespace b"
kill -INT "$launcher"
rc=0
wait "$launcher" || rc=$?
[ $rc -eq 1 ] || { cat "$WORK/stop.log"; fail "exo-launch exited $rc after a stubborn remote process, expected 1"; }
for line in "^\[polite *\] got SIGINT" "^\[stubborn *\] got SIGINT" "^\[stubborn *\] got SIGTERM" \
  "sent SIGKILL to stubborn" "polite  *[0-9]*  exit 0 .* ok" "stubborn  *[0-9]*  exit 137 .* FAILED"; do
  grep -q "$line" "$WORK/stop.log" || { cat "$WORK/stop.log"; fail "no '$line' in the remote stop run"; }
done
[ -z "$(in_b_left)" ] || fail "processes of the remote stop run are left in namespace b"
log "stop sequence over ssh: polite ended at SIGINT (exit 0), stubborn reported SIGINT and SIGTERM and was SIGKILLed (exit 137); nothing left in b"

# The same two shells, and exo-launch SIGKILLed: the stubborn one ignores the wrapper's SIGTERM,
# so this is the wrapper's SIGKILL, 2 s after ssh died.
nsenter "--net=/run/netns/$TAG-a" -- "$BIN/exo-launch" "$WORK/stop.yaml" --color never > "$WORK/stop-killed.log" 2>&1 &
launcher=$!
wait_for_line "$WORK/stop-killed.log" "^\[polite *\] ready" 15
wait_for_line "$WORK/stop-killed.log" "^\[stubborn *\] ready" 15
kill_launcher_and_time "$launcher" 7 "the shells in b" in_b_left
stubborn_gone_s=$GONE_S
python3 -c "import sys; sys.exit(not float(sys.argv[1]) <= 5)" "$stubborn_gone_s" ||
  fail "a process ignoring SIGTERM in b ended ${stubborn_gone_s} s after exo-launch was killed (bound 5 s)"
log "exo-launch SIGKILLed with a SIGTERM-ignoring process on b: gone after ${stubborn_gone_s} s (the wrapper's SIGKILL; bound 5 s)"

# --- a refused key -------------------------------------------------------------------------------
launch refused --set "identity_file=$KEYS/id_refused"
[ "$RC_LAUNCH" -eq 2 ] || { show refused; fail "a refused key gave exit $RC_LAUNCH, expected 2"; }
for x in b c; do
  grep -qF "ssh refused the key $KEYS/id_refused for user '$USER_NAME' on host '$x' ($USER_NAME@${ADDRESS[$x]}:22)" \
    "$WORK/refused.err" || { show refused; fail "no clear refused-key error for host $x"; }
done
! grep -q "started" "$WORK/refused.out" || fail "something started despite the refused key"
log "refused key: $(grep -m1 "host 'b'" "$WORK/refused.err")"

# --- another build on host c -------------------------------------------------------------------
mkdir "$WORK/stub-bin"
printf '#!/bin/sh\necho "exo 0.0.0 idl 000000000000"\n' > "$WORK/stub-bin/exo-monitor"
chmod +x "$WORK/stub-bin/exo-monitor"
launch mismatch --set "bin_dir_c=$WORK/stub-bin"
[ "$RC_LAUNCH" -eq 2 ] || { show mismatch; fail "another build gave exit $RC_LAUNCH, expected 2"; }
grep -qF "processes[3].command: '$WORK/stub-bin/exo-monitor' on host 'c' ($USER_NAME@${ADDRESS[c]}:22) is another build: it reports 'exo 0.0.0 idl 000000000000', this exo-launch is '$IDENTITY'" \
  "$WORK/mismatch.err" || { show mismatch; fail "no clear version-mismatch error"; }
! grep -q "started" "$WORK/mismatch.out" || fail "something started despite the other build"
log "another build: $(cat "$WORK/mismatch.err")"

# --- exo-launch SIGKILLed mid-run --------------------------------------------------------------
KILL_BOUND_S=5
# nsenter execs exo-launch itself (ip netns exec would wait for it as its parent).
nsenter "--net=/run/netns/$TAG-a" -- "$BIN/exo-launch" "$LAUNCH_FILE" --color never "${SETS[@]}" \
  --set "scenario=$scenario" --set mode=realtime --set "run_folder=$WORK/killed-run" > "$WORK/killed.log" 2>&1 &
launcher=$!
for _ in $(seq 100); do
  [ "$(cat "/proc/$launcher/comm" 2> /dev/null)" = exo-launch ] && break
  sleep 0.02
done
[ "$(cat "/proc/$launcher/comm" 2> /dev/null)" = exo-launch ] || fail "pid $launcher is not exo-launch"
wait_for_line "$WORK/killed.log" "exo-plant: running" 40
running=$(exo_in_namespaces)
for p in exo-plant exo-observer exo-controller exo-monitor; do
  echo "$running" | grep -q " $p$" || fail "$p is not running in the namespaces before the kill"
done
snapshot_shm $(echo "$running" | cut -d' ' -f1)
for x in a b c; do
  log "  in $x: $(for pid in $(ip netns pids "$TAG-$x"); do cat "/proc/$pid/comm" 2> /dev/null; done | grep '^exo-' | tr '\n' ' ')"
done
# Whether Fast DDS uses data sharing across the namespaces (they share /dev/shm, unlike hosts):
# data-sharing segments mapped by both the plant (a) and the observer (b).
ds_files() { grep -o 'fast_datasharing_[^ ]*' "/proc/$1/maps" 2> /dev/null | sort -u; }
plant_pid=$(echo "$running" | awk '$2 == "exo-plant" {print $1}')
observer_pid=$(echo "$running" | awk '$2 == "exo-observer" {print $1}')
shared_segments=$(comm -12 <(ds_files "$plant_pid") <(ds_files "$observer_pid") | wc -l)
log "data-sharing segments mapped by both the plant (a) and the observer (b): $shared_segments"
kill_launcher_and_time "$launcher" $((KILL_BOUND_S + 2)) "exo processes" exo_in_namespaces
gone_s=$GONE_S
python3 -c "import sys; sys.exit(not float(sys.argv[1]) <= $KILL_BOUND_S)" "$gone_s" ||
  fail "the last exo process ended ${gone_s} s after exo-launch was killed (bound ${KILL_BOUND_S} s)"
log "exo-launch SIGKILLed: every exo process in a, b and c gone after ${gone_s} s (bound ${KILL_BOUND_S} s)"

# The killed run's Fast DDS files: its processes exited at the wrapper's or PDEATHSIG's SIGTERM
# and removed their own; what is left may only be lock-less port files (lib.sh check_shm).
left=$("$SHM_TOOL" leftovers --seen "$SEEN" --domains "${DOMAINS[@]}" --pids $(echo "$running" | cut -d' ' -f1))
if [ -n "$left" ]; then
  echo "$left" | sed 's/^/  left in \/dev\/shm: /'
  unexpected=$(echo "$left" | awk '$1 != "port" || $2 != "unused"')
  [ -z "$unexpected" ] || fail "Fast DDS files of the killed run other than lock-less ports remain: $unexpected"
fi
log "/dev/shm after the killed run: $(echo -n "$left" | grep -c . || true) lock-less port file(s) left (removed at the end)"

# --- multicast blocked: discovery only through a Discovery Server -------------------------------
# Every namespace drops multicast both ways, as a network that carries none: the processes'
# SIMPLE discovery (multicast 239.255.0.1) finds no one and each start rule gives up (exit 3);
# with `discovery_server` (fastdds discovery on b, started over ssh before the processes and
# stopped after them) and `transport: udp` added to the launch file, the run is exo-sim's again.
for x in a b c; do
  for chain in OUTPUT INPUT; do
    in_ns "$x" iptables -A "$chain" -d 224.0.0.0/4 -j DROP 2> "$WORK/iptables.log" ||
      fail "cannot block multicast in namespace $x: $(cat "$WORK/iptables.log")"
  done
done
"$BIN/exo-sim" "$scenario" --print-scenario --duration 2 > "$WORK/short-ls.yaml" 2> "$WORK/short-ls.log" ||
  fail "cannot shorten $scenario: $(cat "$WORK/short-ls.log")"
run_sim "$WORK/short-ls.yaml" "$WORK/sim-ds"
t0=$SECONDS
launch no-server --set "scenario=$WORK/short-ls.yaml" --set mode=lockstep --set "run_folder=$WORK/no-server-run" \
  --set peer_timeout=2
[ "$RC_LAUNCH" -ne 0 ] || { show no-server; fail "with multicast blocked and no discovery server the run succeeded"; }
grep -Eq "exo-(plant|observer|controller|monitor): error: .*(did not match|did not come up) within 2 s" \
  "$WORK/no-server.all" || { show no-server; fail "no start-rule error with multicast blocked"; }
grep -Eq "^\[exo-launch\] (plant|observer|controller|monitor)  *[0-9]*  exit 3 " "$WORK/no-server.out" ||
  { show no-server; fail "no process exited 3 with multicast blocked"; }
! grep -q "exo-plant: running" "$WORK/no-server.all" || fail "the plant ran with multicast blocked and no server"
expect_no_exo_left "the run without a discovery server"
log "multicast blocked, no discovery server: $(grep -Em1 "error: .*(did not match|did not come up) within" "$WORK/no-server.all") ($((SECONDS - t0)) s)"

ds_port=11811
{ cat "$LAUNCH_FILE"; printf 'transport: udp\ndiscovery_server: {host: b, port: %s}\n' "$ds_port"; } > "$WORK/ds.yaml"
t0=$SECONDS
RC_LAUNCH=0
in_ns a "$BIN/exo-launch" "$WORK/ds.yaml" --color never "${SETS[@]}" --set "scenario=$WORK/short-ls.yaml" \
  --set mode=lockstep --set "run_folder=$WORK/ds-run" > "$WORK/ds.out" 2> "$WORK/ds.err" || RC_LAUNCH=$?
cat "$WORK/ds.out" "$WORK/ds.err" > "$WORK/ds.all"
[ "$RC_LAUNCH" -eq 0 ] || { show ds; drop_counters; fail "the run through the discovery server exited $RC_LAUNCH"; }
expect_run_folder "$WORK/ds-run"
same_as_sim "$WORK/sim-ds" "$WORK/ds-run"
grep -q "^\[exo-launch *\] started discovery_server " "$WORK/ds.out" || { show ds; fail "the discovery server was not started"; }
grep -q "^\[discovery_server *\] .*Server is running" "$WORK/ds.all" || { show ds; fail "fastdds discovery did not run on b"; }
for p in observer controller; do
  grep -q "exo-$p: ready on domain $d, transport udp, discovery server ${ADDRESS[b]}:$ds_port" "$WORK/ds.all" ||
    { show ds; fail "exo-$p's ready line does not name udp and the discovery server"; }
done
grep -q "^\[exo-launch *\] discovery_server  *[0-9]*  exit 0 .* ok$" "$WORK/ds.out" ||
  { show ds; fail "the discovery server did not end cleanly at the launcher's SIGINT"; }
# Stopped after the others: its SIGINT is the launcher's last stop signal, sent to it alone.
[ "$(grep "sent SIGINT to" "$WORK/ds.out" | tail -1 | sed 's/.*sent SIGINT to \([^ ]*\).*/\1/')" = discovery_server ] ||
  { show ds; fail "the discovery server was not stopped after the processes"; }
expect_no_exo_left "the run through the discovery server"
log "multicast blocked, discovery server on b (${ADDRESS[b]}:$ds_port), transport udp: series.csv, chattering files and metrics equal exo-sim's ($(wc -l < "$WORK/sim-ds/series.csv") lines, $((SECONDS - t0)) s)"

# --- teardown, checked ---------------------------------------------------------------------------
namespaces=("${NAMESPACES[@]}")
bridge=$BRIDGE
teardown
for ns in "${namespaces[@]}"; do
  ! ip netns list | grep -qw "$ns" || fail "namespace $ns is still there"
done
! ip link show "$bridge" > /dev/null 2>&1 || fail "bridge $bridge is still there"
log "namespaces, bridge and sshds removed; the work folder and /dev/shm files go with lib.sh's cleanup"
echo "multihost: dry run, lockstep = exo-sim, real time, remote stop sequence, refused key, other build, launcher SIGKILL (${gone_s} s), discovery server without multicast: all passed"
