#!/usr/bin/env bash
# DDS Security with real processes (docs/security.md). One keystore (exo-security create), cases:
#   keystore      check lists every file usable (exit 0); export gives a host only its roles' files
#                 and no CA key; an expired role makes check exit 1 naming its file; a missing
#                 keystore exit 2
#   refusals      each process refuses to start (exit 2, before joining the domain) naming the
#                 file: an expired certificate, permissions re-signed by another CA (openssl smime,
#                 as a forger would), another role's identity, a missing keystore
#   permissions   a participant with the monitor's valid identity: its command writer is refused
#                 (the error names the role), and so are its readers of the control topics, while
#                 the sample-log reader its role grants is created
#   rogue         a lockstep run, secure, while a participant with no certificate writes NaN,
#                 ±100 N·m and 3 N·m torque commands at 3 kHz and reads the control topics and the
#                 sample log for the whole run: no exo reader ever matches it, it reads nothing, the plant
#                 counts no foreign command, and series.csv equals exo-sim's byte for byte
#   estop         a secure real-time run: exo-estop without a certificate reaches no plant (exit 3),
#                 with the operator's identity it latches the plant (acknowledged, exit 0); the
#                 plant ends latched (exit 5), the others 0
#   rogue-insecure the same rogue (but its command reader) against the same run without security: the plant counts its
#                 commands as foreign and the rogue reads the run (so the secure case's zeros are
#                 the security's doing)
# Usage: security_test.sh <bin-dir> <source-dir> <domain-offset> [CASE...]   (default: every case)
BIN=$1 SRC=$2
source "$(dirname "$0")/../distributed/lib.sh"
offset=$3
shift 3
cases=("$@")
[ ${#cases[@]} -gt 0 ] || cases=(keystore refusals permissions rogue rogue-insecure estop)
command -v openssl > /dev/null || { echo "SKIP: openssl is not installed"; exit 77; }
scenario="$SRC/tests/integration/distributed/nominal-6s.yaml"
KEYS="$WORK/keys"
"$BIN/exo-security" create "$KEYS" > "$WORK/create.log" || fail "exo-security create failed"
cat "$WORK/create.log"

case_keystore() {
  "$BIN/exo-security" check "$KEYS" > "$WORK/check.log" || { cat "$WORK/check.log"; fail "check of a fresh keystore failed"; }
  grep -q "keystore usable" "$WORK/check.log" || fail "check did not say usable"
  [ "$(grep -c '^ok ' "$WORK/check.log")" -eq 15 ] || { cat "$WORK/check.log"; fail "check: not 15 files ok"; }
  "$BIN/exo-security" export "$KEYS" --roles observer,controller --to "$WORK/host-b" > /dev/null || fail "export failed"
  local files
  files=$(cd "$WORK/host-b" && find . -type f | sort | tr '\n' ' ')
  [ "$files" = "./controller/cert.pem ./controller/key.pem ./controller/permissions.p7s ./controller/permissions.xml ./governance.p7s ./governance.xml ./identity_ca.pem ./observer/cert.pem ./observer/key.pem ./observer/permissions.p7s ./observer/permissions.xml ./permissions_ca.pem " ] ||
    fail "export gave: $files"
  [ "$(stat -c %a "$WORK/host-b/controller/key.pem")" = 600 ] || fail "the exported key is not 0600"
  cp -r "$KEYS" "$WORK/keys-expired"
  "$BIN/exo-security" renew "$WORK/keys-expired" controller --not-before 2020-01-01 --not-after 2020-01-02 > /dev/null
  local rc=0
  "$BIN/exo-security" check "$WORK/keys-expired" > "$WORK/check-expired.log" || rc=$?
  [ $rc -eq 1 ] || fail "check of an expired role exited $rc, not 1"
  grep -q "^FAIL  controller/cert.pem .*expired on 2020-01-02" "$WORK/check-expired.log" ||
    { cat "$WORK/check-expired.log"; fail "check did not name the expired certificate"; }
  rc=0
  "$BIN/exo-security" check "$WORK/nowhere" > "$WORK/check-nowhere.log" 2>&1 || rc=$?
  [ $rc -eq 2 ] && grep -q "nowhere: no such keystore folder" "$WORK/check-nowhere.log" ||
    fail "check of a missing keystore exited $rc: $(cat "$WORK/check-nowhere.log")"
  log "keystore: check 15 files ok; export observer,controller: 12 files, no CA key; expired controller: check exit 1 naming controller/cert.pem"
}

# refused LABEL EXE KEYSTORE PATTERN: EXE with --security KEYSTORE exits 2 at once, saying PATTERN.
refused() {
  local label=$1 exe=$2 keystore=$3 pattern=$4 rc=0 extra=()
  [ "$exe" = exo-monitor ] && extra=(-o "$WORK/$label-run")
  claim_domain "$offset"
  timeout 20 "$BIN/$exe" "$scenario" --domain "$d" --mode lockstep --security "$keystore" ${extra[@]+"${extra[@]}"} \
    > "$WORK/$label.log" 2>&1 || rc=$?
  [ $rc -eq 2 ] || fail "$label: $exe exited $rc, not 2"
  grep -q -- "$pattern" "$WORK/$label.log" || fail "$label: no '$pattern' in $exe's error"
  log "$label: $(grep -m1 'error' "$WORK/$label.log")"
}

case_refusals() {
  cp -r "$KEYS" "$WORK/k-expired"
  "$BIN/exo-security" renew "$WORK/k-expired" controller --not-before 2020-01-01 --not-after 2020-01-02 > /dev/null
  refused expired exo-controller "$WORK/k-expired" "k-expired/controller/cert.pem: the certificate expired on 2020-01-02"

  # A forger's CA re-signs the plant's permissions, granting it the command topic too.
  "$BIN/exo-security" create "$WORK/forger" > /dev/null
  cp -r "$KEYS" "$WORK/k-tampered"
  sed -i 's|<topic>exo/joint_measurement</topic>|&<topic>exo/torque_command</topic>|' "$WORK/k-tampered/plant/permissions.xml"
  openssl smime -sign -text -in "$WORK/k-tampered/plant/permissions.xml" -out "$WORK/k-tampered/plant/permissions.p7s" \
    -signer "$WORK/forger/permissions_ca.pem" -inkey "$WORK/forger/private/permissions_ca.key" || fail "openssl smime -sign failed"
  refused tampered exo-plant "$WORK/k-tampered" "k-tampered/plant/permissions.p7s: its signature does not verify"

  cp -r "$KEYS" "$WORK/k-swapped"
  cp "$WORK/k-swapped/monitor/cert.pem" "$WORK/k-swapped/monitor/key.pem" "$WORK/k-swapped/observer/"
  refused wrong-role exo-observer "$WORK/k-swapped" "is the certificate of 'exo-monitor', not of role observer"
  refused missing exo-monitor "$WORK/nowhere" "no such keystore folder"
}

case_permissions() {
  claim_domain "$offset"
  local rc=0
  "$BIN/security_probe" --domain "$d" --security "$KEYS" --role monitor --try publish-commands --seconds 0.5 \
    > "$WORK/probe-monitor-write.log" 2> "$WORK/probe-monitor-write.err" || rc=$?
  cat "$WORK/probe-monitor-write.log"
  [ $rc -eq 7 ] || fail "the monitor's identity: publish-commands exited $rc, not 7 (refused)"
  grep -q "exo/torque_command writer refused: .*role monitor may not publish it" "$WORK/probe-monitor-write.log" ||
    fail "the command writer's refusal does not name the role"
  rc=0
  "$BIN/security_probe" --domain "$d" --security "$KEYS" --role monitor --try read-control --seconds 0.5 \
    > "$WORK/probe-monitor-read.log" 2> "$WORK/probe-monitor-read.err" || rc=$?
  [ $rc -eq 7 ] || fail "the monitor's identity: read-control exited $rc, not 7"
  for topic in joint_measurement state_estimate torque_command; do
    grep -q "exo/$topic reader refused: .*role monitor may not read it" "$WORK/probe-monitor-read.log" ||
      fail "the monitor's identity could read exo/$topic"
  done
  grep -q "exo/sample_log reader: " "$WORK/probe-monitor-read.log" || fail "the monitor's own sample-log reader was refused"
  log "permissions: monitor identity refused a command writer and readers of the 3 control topics; its sample-log reader created"
}

# rogue_run TAG SECURE [PROBE_OPTS...]: a lockstep run with the rogue writing and reading all along.
rogue_run() {
  local tag=$1 secure=$2
  shift 2
  claim_domain "$offset"
  SET_OPTS=()
  [ "$secure" -eq 1 ] && SET_OPTS=(--security "$KEYS")
  start_set "$tag" "$scenario" "$d" lockstep 0 monitor controller observer plant
  # Without security, a rogue there before the plant matched would be pinned as a peer and refused
  # for its silence (the start rule): the insecure case starts it once the run is under way.
  [ "$secure" -eq 1 ] || wait_for_line "$WORK/$tag-plant.log" "exo-plant: running" 40
  start "$tag-rogue" security_probe --domain "$d" --try read-control --try publish-commands --seconds 8 "$@"
  wait_set "$tag" 60 0
  wait_exit "$tag-rogue" 30
  [ "${RC[$tag-rogue]}" -eq 0 ] || fail "$tag: the rogue failed"
  grep -h "security_probe: exo" "$WORK/$tag-rogue.log"
  grep -h "rejected commands" "$WORK/$tag-plant.log" | sed 's/.*\(rejected commands: [^;]*\);.*/plant: \1/'
}

case_rogue() {
  run_sim "$scenario" "$WORK/sim"
  rogue_run sec 1
  grep -q "secure as plant" "$WORK/sec-plant.log" || fail "the plant did not run secure"
  grep -q "writer: [1-9][0-9]* commands written .* at most 0 reader(s) matched" "$WORK/sec-rogue.log" ||
    fail "the rogue's command writer matched a reader (or wrote nothing)"
  [ "$(grep -c ": 0 samples, at most 0 writer(s) matched" "$WORK/sec-rogue.log")" -eq 4 ] ||
    fail "the rogue read something of the secure run"
  grep -q "rejected commands: non-finite 0, stale 0, future 0, ancient 0, foreign 0;" "$WORK/sec-plant.log" ||
    fail "the secure plant counted rejected commands"
  same_as_sim "$WORK/sim" "$WORK/sec-run"
  log "rogue: secure run equals exo-sim byte for byte; the rogue matched nothing, read nothing; plant: foreign 0"
}

case_rogue-insecure() {
  # Its command reader stays out: without security the controller would take it for a plant-side
  # reader of its commands (the start rule's own defence against it is not under test here).
  rogue_run open 0 --no-command-reader
  local foreign
  foreign=$(sed -n 's/.*rejected commands: .*foreign \([0-9]*\);.*/\1/p' "$WORK/open-plant.log")
  [ "${foreign:-0}" -gt 0 ] || fail "without security the plant counted no foreign command: the rogue never reached it"
  grep -q "writer: .* at most [1-9][0-9]* reader(s) matched" "$WORK/open-rogue.log" ||
    fail "without security the rogue's writer matched no reader"
  grep -q "exo/joint_measurement reader: [1-9][0-9]* samples" "$WORK/open-rogue.log" ||
    fail "without security the rogue read no measurement"
  log "rogue-insecure: without security the rogue's commands reach the plant ($foreign refused as foreign by admission)"
}

case_estop() {
  claim_domain "$offset"
  SET_OPTS=(--security "$KEYS")
  start_set es "$scenario" "$d" realtime 0 monitor controller observer plant
  wait_for_line "$WORK/es-plant.log" "exo-plant: running" 40
  local rc=0
  "$BIN/exo-estop" engage --domain "$d" --timeout-s 2 > "$WORK/estop-rogue.log" 2>&1 || rc=$?
  [ $rc -eq 3 ] || { cat "$WORK/estop-rogue.log"; fail "exo-estop without a certificate exited $rc, not 3"; }
  grep -q "no plant of device 'exo' subscribed to the e-stop" "$WORK/estop-rogue.log" || fail "the rogue e-stop's error"
  rc=0
  "$BIN/exo-estop" engage --domain "$d" --security "$KEYS" --reason "security test" --timeout-s 5 \
    > "$WORK/estop-operator.log" 2>&1 || rc=$?
  cat "$WORK/estop-operator.log"
  [ $rc -eq 0 ] || fail "the operator's exo-estop exited $rc, not 0 (acknowledged)"
  grep -q "the plant acknowledged: e-stop latched" "$WORK/estop-operator.log" || fail "no acknowledgement"
  wait_exit es-plant 30
  [ "${RC[es-plant]}" -eq 5 ] || fail "the plant exited ${RC[es-plant]}, not 5 (ended with the e-stop latched)"
  for label in es-observer es-controller es-monitor; do
    wait_exit "$label" 30
    [ "${RC[$label]}" -eq 0 ] || fail "$label exited ${RC[$label]}, not 0"
  done
  grep -q "e-stop: 1 engagement(s)" "$WORK/es-plant.log" || fail "the plant did not count one engagement"
  log "estop: without a certificate no plant reached (exit 3); the operator's identity latched it (acknowledged), plant exit 5"
}

for c in "${cases[@]}"; do
  log "case $c"
  "case_$c"
done
echo "security: ${cases[*]}: passed"
