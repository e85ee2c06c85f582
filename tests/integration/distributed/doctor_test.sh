#!/usr/bin/env bash
# exo-doctor against the real thing: on a free domain it sees nobody; with a plant waiting on the
# domain it names it with its device (same build: no version finding) and warns that the domain
# is in use, but not for a run of another device (--device); a bad --device is refused; a
# stale Fast DDS file planted in /dev/shm is named with its fix; the local checks all print.
# Usage: doctor_test.sh <bin-dir> <source-dir> <domain-offset>
BIN=$1 SRC=$2
source "$(dirname "$0")/lib.sh"
claim_domain "$3"
scenario="$HERE/nominal-6s.yaml"

rc=0
"$BIN/exo-doctor" --domain "$d" --listen-ms 1000 > "$WORK/free.txt" 2>&1 || rc=$?
cat "$WORK/free.txt"
for check in realtime memlock shm multicast clock firewall domain; do
  grep -q "^\[.*\] $check: " "$WORK/free.txt" || fail "no '$check' finding"
done
grep -q "domain $d: no other participant" "$WORK/free.txt" || fail "a free domain was not reported free"
[ $rc -eq 0 ] || grep -q "^\[FAIL\]" "$WORK/free.txt" || fail "exit $rc without a failed finding"

start plant exo-plant "$scenario" --domain "$d" --mode lockstep --peer-timeout 30
stale="fastrtps_port$((7400 + 250 * d + 240))"   # a port of this domain no process has
: > "/dev/shm/$stale"
# The plant says nothing until its peers come; its participant is up within a second of the start.
for attempt in 1 2 3; do
  rc=0
  "$BIN/exo-doctor" --domain "$d" --listen-ms 1500 > "$WORK/busy.txt" 2>&1 || rc=$?
  grep -q "domain $d is in use" "$WORK/busy.txt" && break
done
snapshot_shm "${PID[plant]}"
rm -f "/dev/shm/$stale"
cat "$WORK/busy.txt"
grep -q "^\[warn\] domain: domain $d is in use: 'plant' of device 'exo' (host id [0-9a-f]*, pid [0-9]*.*exo [0-9.]* idl [0-9a-f]*)" "$WORK/busy.txt" ||
  fail "the waiting plant was not named with its device"
! grep -q "^\[FAIL\] version" "$WORK/busy.txt" || fail "the same build was reported as another version"
grep -q "^\[warn\] shm: .*$stale" "$WORK/busy.txt" || fail "the planted stale file was not named"
grep -q "fix: exo-launch --clean-shm" "$WORK/busy.txt" || fail "no fix for the stale file"
[ $rc -eq 0 ] || fail "exo-doctor exited $rc with only warnings"
# For a run of another device the plant is no conflict (another DDS partition).
"$BIN/exo-doctor" --domain "$d" --device right --listen-ms 1500 > "$WORK/right.txt" 2>&1 || true
grep -q "^\[ ok \] domain: domain $d: no exo process of device 'right'; other devices' (no conflict): 'plant' of device 'exo'" \
  "$WORK/right.txt" || fail "exo-doctor --device right did not list the plant of device 'exo' as no conflict: $(cat "$WORK/right.txt")"
rc=0
"$BIN/exo-doctor" --device "bad name" --no-scan > "$WORK/bad.txt" 2>&1 || rc=$?
[ $rc -eq 2 ] && grep -q "device.*must be 1..32 letters, digits, '-' or '_', got 'bad name'" "$WORK/bad.txt" ||
  fail "exo-doctor --device 'bad name' exited $rc: $(cat "$WORK/bad.txt")"
kill -INT "${PID[plant]}"
wait_exit plant 20
log "plant exited ${RC[plant]} after SIGINT"
[ "${RC[plant]}" -eq 130 ] || fail "the plant exited ${RC[plant]} after SIGINT, expected 130"
check_shm 0
echo "doctor: a free domain, a waiting plant and a stale file reported as they are"
