#!/usr/bin/env bash
# A monitor stopped with SIGSTOP for 2 s during a realtime run does not delay the control path:
# the plant's deadline misses are not worse than in the same run unpaused (run first, in this
# test) beyond the run-to-run spread; and the monitor, once resumed, reports the gap it missed.
# The control processes run at SCHED_FIFO 80 (as in realtime_test.sh), which keeps the spread of
# the miss count between runs small enough to see a blocked control path.
# Usage: monitor_pause_test.sh <bin-dir> <source-dir> <domain-offset>
BIN=$1 SRC=$2
source "$(dirname "$0")/lib.sh"
d=$(pick_domain "$3")
DOMAINS+=("$d")
scenario="$HERE/nominal-10s.yaml"
pause_at_s=3
pause_s=2
use_fifo 80

start_set free "$scenario" "$d" realtime 0 monitor controller observer plant
wait_for_line "$WORK/free-plant.log" "exo-plant: running" 40
snapshot_shm "${PID[@]}"
wait_set free 30 0

start_set paused "$scenario" "$d" realtime 0 monitor controller observer plant
wait_for_line "$WORK/paused-plant.log" "exo-plant: running" 40
snapshot_shm "${PID[paused-plant]}" "${PID[paused-observer]}" "${PID[paused-controller]}" "${PID[paused-monitor]}"
sleep "$pause_at_s"
log "SIGSTOP to the monitor for $pause_s s"
stop_ns=$(date +%s%N)
kill -STOP "${PID[paused-monitor]}"
sleep "$pause_s"
kill -CONT "${PID[paused-monitor]}"
cont_ns=$(date +%s%N)
log "SIGCONT"
wait_set paused 30 0
grep -h "exo-plant: finished" "$WORK/free-plant.log" "$WORK/paused-plant.log"
python3 - "$WORK/free-run/summary.json" "$WORK/paused-run/summary.json" "$(((cont_ns - stop_ns) / 1000))" \
  $(plant_misses "$WORK/free-plant.log") $(plant_misses "$WORK/paused-plant.log") <<'PY' || fail "monitor pause"
import json, sys
free, paused = (json.load(open(p)) for p in sys.argv[1:3])
pause_s = float(sys.argv[3]) * 1e-6  # as the test timed it (kill -STOP .. kill -CONT)
free_samples, free_misses, paused_samples, paused_misses = (int(x) for x in sys.argv[4:8])
n = paused["expected_samples"]
for name, s in (("unpaused", free), ("paused", paused)):
    loop = s["latency"]["loop_round_trip"]
    m = free_misses if s is free else paused_misses
    print(f"{name:>8}: deadline misses {m} ({100 * m / n:.2f} %; summary.json {s['plant']['deadline_misses']}), "
          f"loop p50 {loop['p50_us']:.0f} p99 {loop['p99_us']:.0f} max {loop['max_us']:.0f} µs, "
          f"monitor lost {s['monitor']['lost_samples']}, gaps {[(g['first_seq'], round(g['duration_s'], 3)) for g in s['monitor']['gaps']]}")
assert free_samples == paused_samples == n, "a run did not complete"
# If the control path waited for the stopped monitor, the plant would miss every period of the
# pause (~2000). The monitor's only stream is the plant's sample log, written by a background
# thread of the plant into a best-effort pool (docs/dds.md, "One writer per hop"), so nothing on
# the loop can wait for it: paused-minus-unpaused measured +9 with this design. The two runs still
# differ by host noise: back-to-back unpaused 10 s runs here missed 94-663 periods (host stalls of
# 5-80 ms, docs/dds.md). The bound is half the misses of a control path blocked for the whole
# pause, which separates the two cases with margin on both sides.
extra = paused_misses - free_misses
print(f"paused - unpaused deadline misses: {extra:+d} (bound +1000, half of a blocked 2 s pause)")
assert extra <= 1000, f"the paused run missed {extra} more periods than the unpaused one"
# The monitor resumed and reports the gap: its longest gap is the pause. What the monitor never
# got is what was published while it was stopped, less what the plant's data-sharing pool still
# held for it at SIGCONT: the newest 64 batches (sample_log_writer's depth) of ~10 ms each
# (SampleLogPublisher's period), ~0.64 s (measured gap 1.32 s for a 2.0 s pause). So the gap lies
# in [pause - 0.8 s, pause + 0.1 s]: 0.16 s for batches a late publisher thread made longer, 0.1 s
# for the signals' and the monitor's wake-up latency.
gaps = paused["monitor"]["gaps"]
assert gaps, "the paused monitor reports no gap"
g = max(gaps, key=lambda g: g["duration_s"])
lost = paused["monitor"]["lost_samples"]
print(f"pause {pause_s:.3f} s; longest gap: k {g['first_seq']}..{g['last_seq']} ({g['duration_s']:.3f} s from t = "
      f"{g['start_s']:.3f} s), lost {lost} samples in {len(gaps)} gap(s)")
assert pause_s - 0.8 <= g["duration_s"] <= pause_s + 0.1, f"gap of {g['duration_s']:.3f} s for a {pause_s:.3f} s pause"
gap_samples = g["last_seq"] - g["first_seq"] + 1
assert gap_samples <= lost, (gap_samples, lost)
assert paused["samples"] + lost == n, "rows + lost samples do not add up to the run"
# The monitor was logging again after the pause: rows after the gap up to the end.
assert g["last_seq"] + 1 < n - 1000, "no samples logged after the pause"
PY
check_shm 0
