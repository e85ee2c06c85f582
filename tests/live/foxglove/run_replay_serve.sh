#!/usr/bin/env bash
# exo-monitor --replay run.mcap --serve: a real-time run recorded, then played at 1x to the live
# server; the reference Foxglove client records both subprotocol sessions of the playback and
# every message must equal the run's series.csv at its k (the same check as a live run). At
# --speed max the playback ends at once and the server stays up until SIGINT, which ends the
# replay with exit 0. The replayed run folder equals the live one in both.
# Usage: tests/live/foxglove/run_replay_serve.sh <bin-dir> <source-dir> <domain-offset>
BIN=$1 SRC=$2
here="$(cd "$(dirname "$0")" && pwd)"
source "$SRC/tests/integration/distributed/lib.sh"
source "$here/../live_lib.sh"
need_node_packages "$here" @foxglove/ws-protocol @foxglove/rosmsg @foxglove/rosmsg2-serialization ws
claim_domain "$3"
scenario="$SRC/tests/integration/distributed/nominal-6s.yaml"

start_set rs "$scenario" "$d" realtime 0 monitor controller observer plant
wait_set rs 60 0

serve() {  # serve TAG SPEED: the replay in the background, its port in $port
  start "$1" exo-monitor --replay "$WORK/rs-run/run.mcap" -o "$WORK/$1-folder" --serve --live 127.0.0.1:0 --speed "$2"
  port=$(live_port "$WORK/$1.log")
}
stop_replay() {  # stop_replay TAG: SIGINT once the playback ended; exit 0 and the same run folder
  wait_for_line "$WORK/$1.log" "the replay has ended; still serving" 20
  kill -INT "${PID[$1]}"
  wait_exit "$1" 10
  [ "${RC[$1]}" -eq 0 ] || fail "$1 exited ${RC[$1]} on SIGINT after the playback, expected 0"
  cmp "$WORK/rs-run/series.csv" "$WORK/$1-folder/series.csv" || fail "$1: the replayed series.csv differs"
}

serve paced 1
node "$here/run_client.mjs" record "$port" "$WORK/sessions.json" || fail "the client could not record the replay"
stop_replay paced
node "$here/run_client.mjs" check "$WORK/rs-run" "$WORK/sessions.json" || fail "replayed live messages differ from series.csv"
grep -h "live view:" "$WORK/paced.log"

t0=$SECONDS
serve fast max
stop_replay fast
[ $((SECONDS - t0)) -lt 10 ] || fail "--speed max took $((SECONDS - t0)) s for a 6 s run"
echo "replay --serve: the 1x playback's messages equal series.csv; --speed max ends at once; SIGINT ends the serving with 0"
