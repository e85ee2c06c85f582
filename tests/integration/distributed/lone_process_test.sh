#!/usr/bin/env bash
# A process whose peers never come up does not hang: each of the four, started alone with
# --peer-timeout 1, exits 3 within a few seconds with one error line naming what it waited for
# and the domain, and leaves nothing in /dev/shm.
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
check_shm 0
echo "lone processes: each exited 3 naming its peers"
