#!/usr/bin/env bash
# A lockstep run (zstd) and a real-time run (lz4) of the four processes, each run.mcap checked by
# the reference readers against the same run's series.csv (check_run.mjs).
# Usage: tests/live/mcap/run_recorded_runs.sh <bin-dir> <source-dir> <domain-offset>
# Exit 77 (skipped) only if node or the installed node_modules are missing.
BIN=$1 SRC=$2
here="$(cd "$(dirname "$0")" && pwd)"
source "$SRC/tests/integration/distributed/lib.sh"
source "$here/../live_lib.sh"
need_node_packages "$here" @mcap/core @mcap/nodejs @mcap/support @foxglove/omgidl-parser @foxglove/omgidl-serialization \
  @foxglove/rosmsg @foxglove/rosmsg2-serialization
claim_domain "$3"
scenario="$SRC/tests/integration/distributed/nominal-6s.yaml"

MONITOR_OPTS=(--mcap-compression zstd)
start_set ls "$scenario" "$d" lockstep 0 monitor controller observer plant
wait_set ls 60 0
node "$here/check_run.mjs" "$WORK/ls-run" || fail "the lockstep run.mcap disagrees with its series.csv"

MONITOR_OPTS=(--mcap-compression lz4)
start_set rt "$scenario" "$d" realtime 0 monitor controller observer plant
wait_set rt 60 0
node "$here/check_run.mjs" "$WORK/rt-run" || fail "the real-time run.mcap disagrees with its series.csv"
echo "run.mcap of a lockstep (zstd) and a real-time (lz4) run: read and decoded by @mcap/core and omgidl, equal to series.csv"
