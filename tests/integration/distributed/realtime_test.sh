#!/usr/bin/env bash
# Realtime at 1 kHz, the full 20 s nominal run through the four processes: the error metrics stay
# within a stated tolerance of the lockstep run's (= exo-sim's, bit for bit: lockstep_* tests),
# both satisfy the physics bound on the settled tracking error, and the loop latency percentiles
# and deadline misses are reported, misses below a justified bound. The plant, the observer and the
# controller run at SCHED_FIFO 80 (the monitor does not): with default scheduling they share the
# 2 vCPUs with the monitor and this host's other work and miss ~10 % of periods (measured 4-13 %).
# A run the host stalled beyond the loop's premise (a torque hold over 25 ms, or holds covering
# more than half the settled window) is not judged: exit 77 (skipped), saying why.
# With `secure` every process runs with DDS Security (a keystore made here): the same bounds and
# tolerances hold (docs/security.md, "Cost").
# Usage: realtime_test.sh <bin-dir> <source-dir> <domain-offset> [secure]
BIN=$1 SRC=$2
source "$(dirname "$0")/lib.sh"
d=$(pick_domain "$3")
DOMAINS+=("$d")
scenario="$SRC/scenarios/nominal.yaml"
use_fifo 80
if [ "${4:-}" = secure ]; then
  "$BIN/exo-security" create "$WORK/keys" > /dev/null || fail "exo-security create failed"
  SET_OPTS=(--security "$WORK/keys")
fi

run_sim "$scenario" "$WORK/sim"
# The floor on this host right now: the bare 3-hop chain, same QoS, transport and scheduling, 10 s.
floor_json=$("$BIN/exo-dds-floor" --rate-hz 1000 --duration-s 10 --fifo-priority 80 --domain "$d" 2>/dev/null |
  grep '^{"benchmark":"dds_floor"' | tail -1)
floor_miss_percent=$(python3 -c 'import json,sys; print(json.loads(sys.argv[1])["miss_percent"])' "$floor_json") ||
  fail "the floor benchmark gave no result"
log "floor (bare chain, same settings): ${floor_miss_percent} % of periods missed"
log "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
start_set rt "$scenario" "$d" realtime 0 monitor controller observer plant
wait_for_line "$WORK/rt-plant.log" "exo-plant: running" 40
[ "${4:-}" != secure ] || grep -q "secure as plant" "$WORK/rt-plant.log" || fail "the plant did not run secure"
snapshot_shm "${PID[@]}"
wait_set rt 40 0
log "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
expect_run_folder "$WORK/rt-run"
grep -h "exo-plant: finished\|exo-monitor: .*samples logged\|loop round trip p50" "$WORK"/rt-*.log
judged=0
python3 - "$WORK/sim/summary.json" "$WORK/rt-run/summary.json" $(plant_misses "$WORK/rt-plant.log") \
  "$WORK/rt-run/series.csv" "$floor_miss_percent" <<'PY' || judged=$?
import csv, json, math, os, sys
lock, rt = (json.load(open(p)) for p in sys.argv[1:3])
samples, misses = int(sys.argv[3]), int(sys.argv[4])
loop = rt["latency"]["loop_round_trip"]
print("loop round trip (plant clock, µs): " + ", ".join(
    f"{k[:-3]} {loop[k]:.0f}" for k in ("p50_us", "p90_us", "p99_us", "p99_9_us", "max_us")) + f" ({loop['samples']} samples)")
for hop in ("plant_to_observer", "observer_to_controller", "controller_to_plant"):
    h = rt["latency"][hop]
    print(f"  hop {hop:<23} p50 {h['p50_us']:7.1f}  p99 {h['p99_us']:7.1f}  max {h['max_us']:8.1f} µs")
print("real-time settings:", rt.get("realtime_settings"))
plant = rt["plant"]
print(f"deadline misses (plant): {misses} of {samples} ({100 * misses / samples:.2f} %); summary.json: "
      f"{plant['deadline_misses']} of {plant['samples']}; monitor lost {rt['monitor']['lost_samples']} in "
      f"{len(rt['monitor']['gaps'])} gap(s)")
assert samples == 20000, f"the plant ran {samples} samples"
# Physics bound on the settled tracking error (tests/unit/closed_loop/closed_loop_test.cpp,
# settled_tracking_bound() for nominal): |x̃| <= (Ts·K·λmax(M⁻¹) + 2·ρ·Ts)/β = 0.0989 rad.
bound_rad = 0.0989
failures = []
# Misses: the untuned bare 3-hop chain misses ~1.5 % of periods on this VM (docs/dds.md). The full
# system with the control processes at SCHED_FIFO measured 0.98-2.71 % over 20 s while other
# engineers compiled on both vCPUs (load average 3-6). 3 % is twice the untuned floor; default
# scheduling gives ~10 % here, and a loop missing that much is not the one designed (the settled
# knee error left the physics bound below in 2 of 6 such runs).
# The host's own state moves this a lot (unpaused 10 s runs measured 1.8-6.6 % in one hour), so
# the bound also follows the floor measured in this test, on this host, just before the run: the
# system may miss at most 3x what the bare chain missed (it does more per period on the same
# 2 vCPUs: the physics, the observers, the SMC, the sample log), and never less than the 3 % above.
floor_miss_percent = float(sys.argv[6])
MISS_BOUND_PERCENT = max(3.0, 3.0 * floor_miss_percent)
print(f"floor misses {floor_miss_percent:.2f} % -> bound {MISS_BOUND_PERCENT:.2f} %")
if not 100 * misses / samples < MISS_BOUND_PERCENT:
    failures.append(f"{misses} deadline misses = {100 * misses / samples:.2f} % >= {MISS_BOUND_PERCENT} %")
# Host stalls. The loop's premise is a torque updated every period; a host stall breaks it: the
# plant then holds one extreme of the chattering torque (±K) for the whole stall. Measured: a 16 ms
# hold took the knee error to 0.116 rad (0.023 rad elsewhere in that run), two 22 ms holds took it
# to 0.160 rad and the d̂2 error RMS to +18.7 % over the settled window (-1.9 % outside them).
# What is compared below is therefore the loop where it ran as designed: the samples outside
# every hold the monitor reports (>= 5 samples without an on-time command, summary.json
# plant.holds) and the 0.3 s after it (back on the sliding surface the error decays as
# exp(−β·t), 1/β = 0.1 s: 0.3 s is a 20x decay), the same samples of both runs. The holds are
# printed, with the whole-window figures. Measured here: 5-6 holds of 7-22 ms in a 20 s run,
# 1.55-1.87 s left out; on the CI host (2 shared vCPUs, floor 1.4 %), 20 holds of <= 10 ms, 6.1 s
# left out, every figure below within its tolerance.
# The 0.3 s recovery is what was measured after holds of up to 22 ms; a 47 ms hold (a 39 ms host
# stall under a parallel build) took the knee error to 0.76 rad and kept the d̂ errors above their
# tolerance well past 0.3 s. So the run is judged only where the premise held for long enough: no
# hold over 25 ms, and at least half the settled window (9 of 18 s, 9000 paired samples) outside
# the holds. Otherwise the host, not the loop, was under test: the checks above still apply (they
# failed the run if they failed), the comparison is not made, and the test exits 77 (skipped)
# saying why. The loop's own handling of a long stall is under test elsewhere (the watchdog and
# fault tests: safe state, time to it, torque bounds).
if failures:
    sys.exit("\n".join(failures))
holds = rt["plant"]["holds"]
print(f"torque holds >= 5 samples: {len(holds)}" + "".join(
    f"; {h['duration_s'] * 1e3:.0f} ms at {h['start_s']:.3f} s" for h in sorted(holds, key=lambda h: -h["duration_s"])[:3]))
excluded = [(h["start_s"], h["start_s"] + h["duration_s"] + 0.3) for h in holds]
excluded_s = sum(b - a for a, b in excluded)
longest_hold_s = max((h["duration_s"] for h in holds), default=0.0)
if longest_hold_s > 0.025 or excluded_s > 9.0:
    print(f"SKIP: not judged: the host stalled the loop beyond its premise (longest hold "
          f"{longest_hold_s * 1e3:.0f} ms, limit 25 ms; holds cover {excluded_s:.2f} s, limit 9 s; "
          f"floor before the run {floor_miss_percent:.2f} % misses)")
    sys.exit(77)
errors = {"tracking_x1_rad": ("x1_rad", "x1_ref_rad"), "tracking_x3_rad": ("x3_rad", "x3_ref_rad"),
          "cascade_d1_Nm": ("cascade_d1_Nm", "d1_Nm"), "cascade_d2_Nm": ("cascade_d2_Nm", "d2_Nm")}
def settled_stats(path, keep):
    """RMS and max |error| per channel over the settled samples whose k is in `keep` (all if None)."""
    acc = {c: [0.0, 0, 0.0] for c in errors}
    ks = set()
    for r in csv.DictReader(open(path)):
        t, k = float(r["t_s"]), int(r["k"])
        if t < 2.0 or any(a <= t < b for a, b in excluded) or (keep is not None and k not in keep):
            continue
        ks.add(k)
        for c, (x, ref) in errors.items():
            e = float(r[x]) - float(r[ref])
            if math.isnan(e):
                continue  # a row without its command has no estimate (nan): only tracking covers it
            acc[c][0] += e * e
            acc[c][1] += 1
            acc[c][2] = max(acc[c][2], abs(e))
    return {c: (math.sqrt(v[0] / v[1]) if v[1] else float("nan"), v[2]) for c, v in acc.items()}, ks
rt_stats, rt_ks = settled_stats(sys.argv[5], None)
lock_stats, _ = settled_stats(os.path.join(os.path.dirname(sys.argv[1]), "series.csv"), rt_ks)
# Tolerance on the settled RMS figures. The SMC chatters at the Nyquist rate (its boundary layer
# is unstable at 1 kHz, closed_loop_test), so the trajectory is sensitive to any perturbation: a
# seeded ensemble of exo-sim on nominal with 1 µrad measurement noise (variance 1e-12 rad², seeds
# 1-10; physically nothing) gives settled RMS relative to the unperturbed (= lockstep) run of hip
# tracking -15.5..+0.8 %, knee -7.3..+7.7 %, d̂1 error -7.3..+1.8 %, d̂2 -5.0..+4.4 %. A real-time
# run perturbs more: each miss holds the previous torque for 2·Ts. Measured, SCHED_FIFO, misses
# 1.0-2.7 %, whole window: hip -14..0 %, knee -14..+34 % (the +34 % with a 20 ms stall in the
# run), d̂1 -4..0 %, d̂2 -2..+6 %. Tolerances: 50 % on tracking RMS (1.5x the worst seen), 15 % on
# the d̂ error RMS (2x the ensemble's widest, > 2x the worst seen): the estimate must not drift.
tolerance = {"tracking_x1_rad": 0.50, "tracking_x3_rad": 0.50, "cascade_d1_Nm": 0.15, "cascade_d2_Nm": 0.15}
print(f"{'settled, outside the holds':<26}{'lockstep':>12}{'realtime':>12}{'rel. diff':>11}{'tolerance':>11}"
      f"{'whole window: lockstep, realtime':>36}")
for c, tol in tolerance.items():
    a, b = lock_stats[c][0], rt_stats[c][0]
    whole = [s["metrics"]["windows"]["settled"]["channels"][c]["rms"] for s in (lock, rt)]
    print(f"{c + ' rms':<26}{a:12.4e}{b:12.4e}{(b - a) / a:+10.1%}{tol:>10.0%}{whole[0]:>18.4e}{whole[1]:>12.4e}")
    if abs(b - a) > tol * a:
        failures.append(f"{c} settled rms {b:.4e} not within {tol:.0%} of lockstep's {a:.4e} (outside the holds)")
# Max |error|: not compared (one long miss dominates it), but held to the physics bound, the
# real-time run outside the holds, the lockstep run everywhere.
for c in ("tracking_x1_rad", "tracking_x3_rad"):
    v = rt_stats[c][1]
    print(f"realtime settled max |{c}| outside the holds ({excluded_s:.2f} s left out): {v:.4f} (bound {bound_rad})")
    if not v < bound_rad:
        failures.append(f"realtime settled max |{c}| {v:.4f} outside holds >= physics bound {bound_rad}")
    v = lock["metrics"]["windows"]["settled"]["channels"][c]["max_abs"]
    if not v < bound_rad:
        failures.append(f"lockstep settled max |{c}| {v:.4f} >= physics bound {bound_rad}")
if failures:
    # Where the worst error was, and the monitor's longest gaps (a host stall shows as one: the
    # plant then holds one extreme of the chattering torque, ±K, for the whole stall).
    worst = max(((abs(float(r["x3_rad"]) - float(r["x3_ref_rad"])), float(r["t_s"])) for r in csv.DictReader(
        open(sys.argv[5])) if float(r["t_s"]) >= 2.0), default=(0, 0))
    gaps = sorted(rt["monitor"]["gaps"], key=lambda g: -g["duration_s"])[:3]
    print(f"settled max |knee error| {worst[0]:.4f} rad at t = {worst[1]:.3f} s; longest monitor gaps: "
          + ", ".join(f"{g['duration_s'] * 1e3:.0f} ms at {g['start_s']:.3f} s" for g in gaps))
    sys.exit("\n".join(failures))
PY
case $judged in
  0) ;;
  77) check_shm 0; exit 77 ;;  # the reason is printed above; the processes still ended cleanly
  *) fail "realtime metrics" ;;
esac
check_shm 0
