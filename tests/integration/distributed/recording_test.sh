#!/usr/bin/env bash
# run.mcap and --replay: a lockstep and a real-time run of the four processes each leave run.mcap
# beside series.csv; `exo-monitor --replay run.mcap` writes a run folder whose series.csv is
# byte-identical and whose summary.json equals the live one; --record mcap writes no series.csv,
# and its replay equals exo-sim. run.mcap on a full disk is reported, the rest of the run folder
# complete. Bad recordings (a cut file, a file that is not MCAP, an MCAP file
# of another program, replay into the live folder) are refused with exit 2 and a line naming the file.
# Usage: recording_test.sh <bin-dir> <source-dir> <domain-offset>
BIN=$1 SRC=$2
source "$(dirname "$0")/lib.sh"
claim_domain "$3"
scenario="$SRC/tests/integration/distributed/nominal-6s.yaml"

# same_summary LIVE REPLAY: summary.json equal as parsed JSON (floats are shortest round trip, so
# == is bitwise), and series.csv byte for byte when the live one exists.
same_summary() {
  python3 - "$1/summary.json" "$2/summary.json" <<'PY' || fail "$2/summary.json differs from $1's"
import json, sys
live, replay = (json.load(open(p)) for p in sys.argv[1:3])
def diff(a, b, path=""):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                yield f"{path}/{k}: only in {'live' if k in a else 'replay'}"
            else:
                yield from diff(a[k], b[k], f"{path}/{k}")
    elif a != b:
        yield f"{path}: live {json.dumps(a)[:80]}, replay {json.dumps(b)[:80]}"
problems = list(diff(live, replay))
for p in problems[:20]:
    print("differs:", p)
sys.exit(1 if problems else 0)
PY
}

replay() {  # replay RUN_FOLDER OUT_FOLDER
  "$BIN/exo-monitor" --replay "$1/run.mcap" -o "$2" > "$WORK/replay-$(basename "$2").log" 2>&1 ||
    { cat "$WORK/replay-$(basename "$2").log"; fail "replay of $1/run.mcap failed"; }
}

# 1. Lockstep (zstd, the default): replay equals the live run.
start_set ls "$scenario" "$d" lockstep 0 monitor controller observer plant
wait_set ls 60 0
[ -s "$WORK/ls-run/run.mcap" ] || fail "no run.mcap in the lockstep run folder"
grep -h "wrote .*run.mcap" "$WORK/ls-monitor.log"
replay "$WORK/ls-run" "$WORK/ls-replay"
cmp "$WORK/ls-run/series.csv" "$WORK/ls-replay/series.csv" || fail "replayed series.csv differs from the live one"
same_summary "$WORK/ls-run" "$WORK/ls-replay"
log "lockstep: replay of run.mcap ($(stat -c %s "$WORK/ls-run/run.mcap") bytes) gives the same series.csv and summary.json"

# 2. Real time, lz4: the latency figures, deadline misses and lost samples come back equal too.
MONITOR_OPTS=(--mcap-compression lz4)
start_set rt "$scenario" "$d" realtime 0 monitor controller observer plant
wait_set rt 60 0
replay "$WORK/rt-run" "$WORK/rt-replay"
cmp "$WORK/rt-run/series.csv" "$WORK/rt-replay/series.csv" || fail "replayed real-time series.csv differs"
same_summary "$WORK/rt-run" "$WORK/rt-replay"
python3 -c "import json,sys; s=json.load(open(sys.argv[1])); l=s['latency']['loop_round_trip']; print(f\"real time: loop p50 {l['p50_us']:.1f} us p99 {l['p99_us']:.1f} us, misses {s['plant']['deadline_misses']}: equal in the replay\")" "$WORK/rt-run/summary.json"

# 3. --record mcap: no series.csv live; the replay's equals exo-sim's.
MONITOR_OPTS=(--record mcap --mcap-compression none)
start_set mc "$scenario" "$d" lockstep 0 monitor controller observer plant
wait_set mc 60 0
[ ! -e "$WORK/mc-run/series.csv" ] || fail "--record mcap wrote series.csv"
[ -s "$WORK/mc-run/summary.json" ] || fail "--record mcap wrote no summary.json"
replay "$WORK/mc-run" "$WORK/mc-replay"
run_sim "$scenario" "$WORK/sim"
cmp "$WORK/sim/series.csv" "$WORK/mc-replay/series.csv" || fail "the replay of a --record mcap run differs from exo-sim"
same_summary "$WORK/mc-run" "$WORK/mc-replay"
MONITOR_OPTS=()

# 4. run.mcap on a full disk (a link to /dev/full): reported once naming it, the run goes on,
# series.csv and summary.json complete, the monitor exits 7 and the others 0.
mkdir -p "$WORK/fd-run"
ln -s /dev/full "$WORK/fd-run/run.mcap"
start_set fd "$scenario" "$d" lockstep 0 monitor controller observer plant
wait_set fd 60 0 7
[ "${RC[fd-monitor]}" -eq 7 ] || fail "the monitor exited ${RC[fd-monitor]} with run.mcap on a full disk, expected 7"
for role in plant observer controller; do [ "${RC[fd-$role]}" -eq 0 ] || fail "fd-$role exited ${RC[fd-$role]}"; done
reports=$(grep -c "error: $WORK/fd-run/run.mcap: No space left on device" "$WORK/fd-monitor.log" || true)
[ "$reports" -eq 1 ] || fail "the full disk under run.mcap was reported $reports times (expected once)"
cmp "$WORK/ls-run/series.csv" "$WORK/fd-run/series.csv" || fail "series.csv is not complete when run.mcap's disk is full"
[ -s "$WORK/fd-run/summary.json" ] || fail "no summary.json when run.mcap's disk is full"
log "full disk under run.mcap: $(grep -m1 'run.mcap: No space' "$WORK/fd-monitor.log")"

# 5. Bad recordings.
refused() {  # refused WHAT EXPECTED_TEXT ARGS...
  local what=$1 text=$2 rc=0
  shift 2
  "$BIN/exo-monitor" "$@" > "$WORK/bad.log" 2>&1 || rc=$?
  [ "$rc" -eq 2 ] || { cat "$WORK/bad.log"; fail "$what: exit $rc, expected 2"; }
  grep -q -- "$text" "$WORK/bad.log" || { cat "$WORK/bad.log"; fail "$what: no '$text' in the message"; }
  log "refused $what: $(grep -m1 error "$WORK/bad.log")"
}
size=$(stat -c %s "$WORK/ls-run/run.mcap")
head -c $((size / 2)) "$WORK/ls-run/run.mcap" > "$WORK/cut.mcap"
refused "a cut recording" "cut.mcap: not a complete MCAP file" --replay "$WORK/cut.mcap" -o "$WORK/bad1"
head -c 5000 "$WORK/ls-run/series.csv" > "$WORK/text.mcap"
refused "a text file" "text.mcap: not a complete MCAP file" --replay "$WORK/text.mcap" -o "$WORK/bad2"
if [ -x "$BIN/exo-mcap-sample-writer" ]; then
  "$BIN/exo-mcap-sample-writer" "$WORK/other.mcap" "$WORK/other.json" none > /dev/null
  refused "another program's MCAP" "not a recording of exo-monitor" --replay "$WORK/other.mcap" -o "$WORK/bad3"
fi
refused "replay into the live folder" "would overwrite" --replay "$WORK/ls-run/run.mcap" -o "$WORK/ls-run"
refused "a missing file" "missing.mcap: cannot read" --replay "$WORK/missing.mcap" -o "$WORK/bad4"
cmp "$WORK/ls-run/series.csv" "$WORK/ls-replay/series.csv" || fail "a refused replay touched the live folder"
check_shm 0
echo "recording: lockstep, real-time and mcap-only runs replay to the same run folder; a full disk under run.mcap reported; 5 bad recordings refused"
