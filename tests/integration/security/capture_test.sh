#!/usr/bin/env bash
# What the network sees of a run: network namespaces a (exo-plant, exo-monitor) and b
# (exo-observer, exo-controller) on a bridge, every process with --transport udp, a 3 s real-time
# run at 1 kHz (nominal-3s.yaml), captured by tcpdump from before the first process starts until
# after the last one exited, then read by rtps_capture.py. One tcpdump per namespace on its `any`
# interface: a's and b's veth carry the hops between the namespaces, their loopbacks the hops
# within one (plant <-> monitor in a, observer -> controller in b), which no single interface on
# the bridge would see. Cases, one fresh run and domain each:
#   plain   no security: the capture must show plaintext user DATA and every forbidden string
#           (the topic names, the type names, the device's partition): the proof that the capture
#           and the analyzer see plain text where it is;
#   secure  the same run with --security KEYS on every process (KEYS made by
#           `exo-security create`): no plaintext DATA but SPDP's and the authentication
#           handshake's, none of the forbidden strings anywhere in any UDP payload, with one
#           exception, printed: the topic names may appear inside the handshake's messages only,
#           which carry each participant's permissions document signed but not encrypted, as DDS
#           Security specifies (docs/security.md, "What is still visible"). Type names, the
#           partition and every sample stay unreadable.
# Both cases: every process exits 0, the monitor writes its run folder, each process says it used
# udp, tcpdump dropped nothing, and the capture holds at least one RTPS message per sample the
# monitor logged (every sample's measurement crosses from a to b over UDP).
# Exits 77 (skipped) only without root, ip or tcpdump (or where namespaces cannot be made).
# Usage: capture_test.sh <bin-dir> <source-dir> <domain-offset>   (CAPTURE_CASES="plain": only those)
BIN=$1 SRC=$2
SECURITY_DIR=$(cd "$(dirname "$0")" && pwd)
skip() {
  echo "SKIP: $*"
  exit 77
}
[ "$(id -u)" -eq 0 ] || skip "network namespaces and captures need root"
for tool in ip tcpdump; do
  command -v "$tool" > /dev/null || skip "'$tool' is not installed (scripts/setup.sh)"
done

source "$SECURITY_DIR/../distributed/lib.sh"
source "$SECURITY_DIR/../multihost/netns_lib.sh"
offset=$3
SCENARIO="$SECURITY_DIR/nominal-3s.yaml"
ANALYZER="$SECURITY_DIR/rtps_capture.py"
DEVICE=capture
# The names in components/dds_transport/topics.h, the IDL's types as fastddsgen names them
# (idl/exo.idl) and the device's partition "exo.<device>".
FORBIDDEN=(
  exo/joint_measurement exo/state_estimate exo/torque_command exo/sample_log exo/process_status exo/estop
  exo_msgs::JointMeasurement exo_msgs::StateEstimate exo_msgs::TorqueCommand exo_msgs::SampleLogBatch
  exo_msgs::ProcessStatus exo_msgs::EStopRequest
  "exo.$DEVICE"
)
FORBID_ARGS=()
for s in "${FORBIDDEN[@]}"; do FORBID_ARGS+=(--forbid "$s"); done
# What the permissions documents name, in the authentication handshake only (the secure case).
HANDSHAKE_ARGS=()
for s in "${FORBIDDEN[@]}"; do [[ "$s" == exo/* ]] && HANDSHAKE_ARGS+=(--allow-in-handshake "$s"); done

make_hosts a b
log "namespaces ${NAMESPACES[*]} on bridge $BRIDGE: a ${ADDRESS[a]} (plant, monitor), b ${ADDRESS[b]} (observer, controller)"
# SCHED_FIFO for the control processes where the system grants it (as the other real-time tests).
if chrt -f 80 true 2> /dev/null; then CONTROL_OPTS=(--fifo-priority 80); fi

# start_in X LABEL EXE ARGS...: $BIN/EXE (or EXE itself if absolute) in namespace X, in the
# background, output to $WORK/LABEL.log. `ip netns exec` execs it: PID[LABEL] is its own pid.
start_in() {
  local x=$1 label=$2 exe=$3
  shift 3
  [[ "$exe" == /* ]] || exe="$BIN/$exe"
  ip netns exec "$TAG-$x" "$exe" "$@" > "$WORK/$label.log" 2>&1 &
  PID[$label]=$!
  log "started $label in $x: $(basename "$exe") $* (pid $!)"
}

# capture_start TAG: a tcpdump of every UDP packet in each namespace, to $WORK/TAG-X.pcap; returns
# once both listen. -Z root: the capture files are written in the (root-only) work folder; -B: a
# 16 MiB kernel buffer, so a loaded host drops nothing (capture_stop checks).
capture_start() {
  local x
  for x in a b; do
    start_in "$x" "$1-tcpdump-$x" "$(command -v tcpdump)" -i any -n -U -B 16384 -Z root -w "$WORK/$1-$x.pcap" udp
  done
  for x in a b; do wait_for_line "$WORK/$1-tcpdump-$x.log" "listening on" 10; done
}

# capture_stop TAG: SIGINT (tcpdump writes what it holds and its counts), exit 0, nothing dropped.
capture_stop() {
  local x dropped
  for x in a b; do
    kill -INT "${PID[$1-tcpdump-$x]}"
    wait_exit "$1-tcpdump-$x" 10
    [ "${RC[$1-tcpdump-$x]}" -eq 0 ] || fail "$1: tcpdump in $x exited ${RC[$1-tcpdump-$x]}: $(tail -n 3 "$WORK/$1-tcpdump-$x.log")"
    dropped=$(sed -n 's/^\([0-9]*\) packets\? dropped by kernel$/\1/p' "$WORK/$1-tcpdump-$x.log")
    [ "$dropped" = 0 ] || fail "$1: tcpdump in $x dropped '$dropped' packets: the capture is not the whole traffic"
    log "$1: tcpdump in $x: $(grep -m1 'captured' "$WORK/$1-tcpdump-$x.log")"
  done
}

# capture_case TAG EXPECT [PROCESS_OPTS...]: a run of the four processes under capture, judged,
# then its capture read by the analyzer expecting EXPECT (plaintext | protected).
capture_case() {
  local tag=$1 expect=$2 role samples started analyzer_args=()
  shift 2
  [ "$expect" = protected ] && analyzer_args=("${HANDSHAKE_ARGS[@]}")
  [[ -z "${CAPTURE_CASES:-}" || " $CAPTURE_CASES " == *" $tag "* ]] || return 0
  started=$SECONDS
  claim_domain "$offset"
  log "=== $tag on domain $d"
  local opts=(--domain "$d" --mode realtime --transport udp --device "$DEVICE" "$@")
  capture_start "$tag"
  start_in a "$tag-monitor" exo-monitor "$SCENARIO" "${opts[@]}" -o "$WORK/$tag-run"
  start_in b "$tag-controller" exo-controller "$SCENARIO" "${opts[@]}" ${CONTROL_OPTS[@]+"${CONTROL_OPTS[@]}"}
  start_in b "$tag-observer" exo-observer "$SCENARIO" "${opts[@]}" ${CONTROL_OPTS[@]+"${CONTROL_OPTS[@]}"}
  start_in a "$tag-plant" exo-plant "$SCENARIO" "${opts[@]}" ${CONTROL_OPTS[@]+"${CONTROL_OPTS[@]}"}
  # The plant runs once every peer matched (security: once authenticated); a process that exits
  # before then ends the wait at once.
  local deadline=$((SECONDS + 40))
  until grep -q "exo-plant: running" "$WORK/$tag-plant.log"; do
    for role in plant observer controller monitor; do
      running "${PID[$tag-$role]}" || fail "$tag: exo-$role exited before the run began: $(tail -n 3 "$WORK/$tag-$role.log")"
    done
    [ $SECONDS -lt $deadline ] || fail "$tag: no 'exo-plant: running' within 40 s"
    sleep 0.05
  done
  wait_set "$tag" 40 0
  log "$tag: every process exited 0"
  capture_stop "$tag"
  expect_run_folder "$WORK/$tag-run"
  for role in observer controller; do
    grep -q "ready on domain $d, transport udp" "$WORK/$tag-$role.log" || fail "$tag: exo-$role's ready line does not say transport udp"
  done
  grep -q "exo-plant: running .*domain $d, transport udp" "$WORK/$tag-plant.log" || fail "$tag: exo-plant's start line does not say transport udp"
  samples=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["samples"])' "$WORK/$tag-run/summary.json")
  [ "$samples" -gt 0 ] || fail "$tag: the monitor logged no sample"
  check_shm 1
  python3 "$ANALYZER" "$WORK/$tag-a.pcap" "$WORK/$tag-b.pcap" --expect "$expect" --min-rtps "$samples" \
    "${FORBID_ARGS[@]}" ${analyzer_args[@]+"${analyzer_args[@]}"} > "$WORK/$tag-capture.json" ||
    fail "$tag: the capture is not $expect (rtps_capture.py, above; $WORK/$tag-capture.json)"
  python3 - "$tag" "$WORK/$tag-capture.json" "$samples" "$((SECONDS - started))" << 'PY'
import json, sys
tag, path, samples, seconds = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
s = json.load(open(path))
security = ", ".join(f"{k} {v}" for k, v in s["security_submessages"].items())
print(f"{tag}: {s['frames']} packets, {s['rtps_messages']} RTPS messages ({samples} samples logged), "
      f"{s['ip_fragments']} IP fragments; submessages DATA {s['submessages'].get('DATA', 0)}, "
      f"DATA_FRAG {s['submessages'].get('DATA_FRAG', 0)}; {security}")
print(f"{tag}: plaintext DATA outside SPDP and the handshake: {s['plaintext_data']['exposed']} "
      f"(by design: {s['plaintext_data']['by_design']})")
for writer, entry in s["plaintext_data"]["exposed_by_writer"].items():
    print(f"  {writer} {entry['writer']}: {entry['count']}")
for text, hit in s["forbidden"].items():
    print(f"  '{text}': {hit['datagrams']} datagrams")
if s["visible_in_handshake"]:
    print(f"{tag}: visible in the authentication handshake only (the permissions documents): "
          + ", ".join(s["visible_in_handshake"]))
print(f"{tag}: verdict {s['verdict']} (expected {s['expect']}), {seconds} s")
PY
}

capture_case plain plaintext
if [ -x "$BIN/exo-security" ]; then
  KEYS="$WORK/keys"
  "$BIN/exo-security" create "$KEYS" > "$WORK/exo-security.log" 2>&1 ||
    fail "exo-security create $KEYS failed: $(cat "$WORK/exo-security.log")"
  capture_case secure protected --security "$KEYS"
else
  echo "SKIP secure: exo-security not built"
fi
echo "capture: every case as expected"
