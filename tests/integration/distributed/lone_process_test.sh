#!/usr/bin/env bash
# A process whose peers never come up does not hang: each of the four, started alone with
# --peer-timeout 1, exits 3 within a few seconds with one error line naming what it waited for
# and the domain, and leaves nothing in /dev/shm. A match alone does not start one either: a monitor
# whose only "plant" is a silent sample-log writer (exo-intruder --silent: no status, no sample)
# exits 3 saying the matched plant sent no status.
# Usage: lone_process_test.sh <bin-dir> <source-dir> <domain-offset>
BIN=$1 SRC=$2
source "$(dirname "$0")/lib.sh"
claim_domain "$3"
scenario="$HERE/nominal-6s.yaml"
declare -A waits_for=([plant]="exo-observer, exo-controller, exo-monitor" [observer]="exo-plant and exo-controller"
                      [controller]="exo-observer and exo-plant" [monitor]="exo-plant")
for role in plant observer controller monitor; do
  args=("$scenario" --domain "$d" --peer-timeout 1)
  [ "$role" = monitor ] && args+=(-o "$WORK/$role-run")
  start "lone-$role" "exo-$role" "${args[@]}"
  wait_exit "lone-$role" 10
  [ "${RC[lone-$role]}" -eq 3 ] || fail "exo-$role alone exited ${RC[lone-$role]}, expected 3"
  line=$(grep "error:" "$WORK/lone-$role.log") || fail "exo-$role alone printed no error line"
  case "$line" in
    *"${waits_for[$role]}"*"domain $d"*) log "exo-$role: $line" ;;
    *) fail "exo-$role's error line does not name '${waits_for[$role]}' and domain $d: $line" ;;
  esac
done
start silent-plant exo-intruder --domain "$d" --seconds 12 --silent
start matched-alone exo-monitor "$scenario" --domain "$d" --peer-timeout 5 -o "$WORK/matched-alone-run"
wait_exit matched-alone 20
[ "${RC[matched-alone]}" -eq 3 ] || fail "exo-monitor matched to a silent writer exited ${RC[matched-alone]}, expected 3"
line=$(grep "error:" "$WORK/matched-alone.log") || fail "exo-monitor matched to a silent writer printed no error"
case "$line" in
  *"the matched plant sent no status within"*) log "exo-monitor: $line" ;;
  *) fail "exo-monitor's error does not say the matched plant sent no status: $line" ;;
esac
grep -q "exo-monitor: logging" "$WORK/matched-alone.log" && fail "exo-monitor matched to a silent writer started logging"
wait_exit silent-plant 20
check_shm 0
echo "lone processes: each exited 3 naming its peers; a match alone started nothing"
