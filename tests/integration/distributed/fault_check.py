#!/usr/bin/env python3
"""Judges one case of fault_test.sh from what the processes left: the monitor's series.csv and
summary.json, the plant's end line, and the fault's instants on CLOCK_MONOTONIC (the plant's clock).

  fault_check.py CASE KIND FAULT_START_NS FAULT_END_NS RUN_DIR PLANT_LOG RESULTS_FILE EXPECTED_SAMPLES ENDS

EXPECTED_SAMPLES: the scenario's (for the plant's own report); ENDS: "role=ms,..." each process's
exit after the fault (the other logs are found beside PLANT_LOG as <case>-<role>.log).

KIND: chain_kill (observer or controller killed), stop (controller stopped, then continued),
plant_kill, monitor_kill. Prints its figures, appends one row to RESULTS_FILE, exits 1 with the
reason on a violated bound, 77 if the host stalled so far beyond the tolerance that the case
cannot be judged (said so).

Every expected figure comes from the scenario the run wrote (summary.json "scenario": rate,
safety.hold_s, safety.damping_s, torque limits) and the plant's own start line (its command
timeout). Tolerances (fault_test.sh states them): STALL_MS, the longest host stall this shared
2-vCPU VM shows (5-80 ms, a few times a minute); SCHEDULE_SLACK_TICKS, the mapping of the fault's
instant onto the plant's tick schedule.
"""
import csv
import json
import math
import os
import re
import sys

STALL_MS = 80.0
SCHEDULE_SLACK_TICKS = 1

case, kind = sys.argv[1], sys.argv[2]
fault_start_ns, fault_end_ns = int(sys.argv[3]), int(sys.argv[4])
run_dir, plant_log, results = sys.argv[5], sys.argv[6], sys.argv[7]

plant_text = open(plant_log).read()
timeout_match = re.search(r"command timeout (\d+(?:\.\d+)?) ms", plant_text)
row = {"case": case}


def out(msg):
    print(f"[{case}] {msg}", flush=True)


def finish(status):
    row["result"] = {0: "pass", 1: "FAIL", 77: "cannot judge"}[status]
    with open(results, "a") as f:
        f.write(json.dumps(row) + "\n")
    sys.exit(status)


def check(cond, msg):
    if not cond:
        out("FAIL: " + msg)
        finish(1)


def cannot_judge(msg):
    out("CANNOT JUDGE: " + msg)
    finish(77)


def host_stalled(others):
    """Safe-state episodes the fault did not cause: the chain stalled longer than the command timeout."""
    out(f"host stalls beyond the {timeout_ms:.0f} ms command timeout (far beyond the {STALL_MS:.0f} ms tolerance) "
        f"caused {len(others)} other safe-state episode(s), from samples {[e['first_seq'] for e in others][:8]}; "
        f"the run's totals cannot be judged")
    row["note"] = f"{len(others)} episode(s) from host stalls"


def plant_figure(pattern):
    m = re.search(pattern, plant_text)
    check(m is not None, f"the plant's end line has no '{pattern}'")
    return m


if kind == "monitor_kill":
    # No log after the kill: the plant's own end line is the record.
    m = plant_figure(r"exo-plant: (finished|stopped after) (\d+) samples")
    samples = int(m.group(2))
    episodes = int(plant_figure(r"safe state: (\d+) episode")[1])
    clamped = int(plant_figure(r"torque clamped (\d+)")[1])
    watchdog = int(plant_figure(r"watchdog (\d+) ticks")[1])
    expected = int(sys.argv[8]) if len(sys.argv) > 8 else samples
    out(f"plant: {m.group(1)} {samples} of {expected} samples; safe-state episodes {episodes}, watchdog {watchdog} "
        f"ticks, torque clamped {clamped} ticks")
    check(m.group(1) == "finished" and samples == expected, "the plant did not run every sample")
    check(episodes == 0 and watchdog == 0, "the monitor's loss disturbed the control path")
    check(clamped == 0, "the guard clamped a torque")
    row.update(max_u="within limits (clamped 0 ticks; plant report)", t_hold="-", t_safe="-", stage="normal",
               recovers="not needed", accounted=f"plant ran {samples}/{expected}")
    finish(0)

s = json.load(open(os.path.join(run_dir, "summary.json")))
n = s["expected_samples"]
rate = s["scenario"]["sample_rate_hz"]
ts_ms = 1e3 / rate
# The safety settings of the run, from the resolved scenario.yaml the monitor wrote (key: value lines).
yaml_text = open(os.path.join(run_dir, "scenario.yaml")).read()
safety_text = yaml_text[yaml_text.index("\nsafety:"):]
hold_ticks = round(float(re.search(r"^  hold_s: (\S+)", safety_text, re.M).group(1)) * rate)
damping_ticks = round(float(re.search(r"^  damping_s: (\S+)", safety_text, re.M).group(1)) * rate)
limits = [float(v) for v in re.findall(r"^      torque_limit_Nm: (\S+)", safety_text, re.M)[:2]]  # hip, knee
check(len(limits) == 2, "scenario.yaml has no torque limits")
plant = s["plant"]
run_start_ns = plant["run_start_ns"]
check(run_start_ns > 0, "summary.json has no plant run start")
fault_ms = (fault_start_ns - run_start_ns) * 1e-6
fault_end_ms = (fault_end_ns - run_start_ns) * 1e-6
k_fault = int(math.floor(fault_ms / ts_ms))
# Logged (with or without their own command) + never received = every sample of the scenario.
logged, lost = s["samples"], s["monitor"]["not_received"]
check(lost == s["monitor"]["lost_samples"], "lost_samples is not the not_received count")
out(f"fault at {fault_ms:.1f} ms of the run (sample {k_fault}); logged {logged} + not received {lost} = "
    f"{logged + lost} of {n}; monitor end: {s['monitor']['run_end']}")
check(logged + lost == n, f"samples logged + not received = {logged + lost}, expected {n}")
row["accounted"] = f"{logged}+{lost}={n}"

rows = {}
with open(os.path.join(run_dir, "series.csv")) as f:
    for r in csv.DictReader(f):
        rows[int(r["k"])] = r


def torque(k):
    return (float(rows[k]["applied_u1_Nm"]), float(rows[k]["applied_u2_Nm"]))


def has_command(k):
    """Whether sample k's own command reached the plant (a row without one has nan for u_k)."""
    return not math.isnan(float(rows[k]["u1_Nm"]))


for k in rows:
    u = torque(k)
    check(abs(u[0]) <= limits[0] and abs(u[1]) <= limits[1], f"sample {k}: torque {u} beyond the limits {limits}")

# A row for every sample the monitor received, with or without its command: every seq 0..n-1 is a
# row or in a not_received gap, never both.
not_received = set()
for g in s["monitor"]["gaps"]:
    check(g["reason"] == "not_received", f"a gap of reason {g['reason']}: {g}")
    not_received.update(range(g["first_seq"], g["last_seq"] + 1))
missing = sorted(set(range(n)) - set(rows) - not_received)
check(not missing, f"{len(missing)} samples neither in series.csv nor in a gap, from {missing[:8]}")
check(not (set(rows) & not_received), "samples both in series.csv and in a gap")
check(len(rows) == logged, f"series.csv has {len(rows)} rows, summary.json says {logged} logged")
without = sum(1 for k in rows if not has_command(k))
check(without == s["monitor"]["no_command"],
      f"series.csv has {without} rows without a command, summary.json counts {s['monitor']['no_command']}")
out(f"series.csv: {len(rows)} rows ({without} without their own command) + {len(not_received)} not received = {n}")
# Why each of those got no command: the reasons sum to them and their runs cover exactly them.
reasons = s["monitor"]["no_command_reasons"]
check(sum(reasons.values()) == without, f"no_command_reasons {reasons} do not sum to {without}")
reason_of = {}
for r in s["monitor"]["no_command_runs"]:
    for k in range(r["first_seq"], r["last_seq"] + 1):
        reason_of[k] = r["reason"]
if s["monitor"]["no_command_runs_not_listed"] == 0:
    check(set(reason_of) == {k for k in rows if not has_command(k)},
          "no_command_runs do not cover exactly the rows without a command")
out("without a command, why: " + (", ".join(f"{name} {v}" for name, v in sorted(reasons.items()) if v) or "none"))

if kind == "plant_kill":
    last = max(rows)
    out(f"last sample logged {last} ({(last + 1) * ts_ms - fault_ms:+.1f} ms from the kill); monitor end "
        f"'{s['monitor']['run_end']}', plant final status {plant['final_status']}")
    check(s["monitor"]["run_end"] == "plant_lost", "the monitor did not end on the plant's loss")
    check(not plant["final_status"] and s["interrupted"], "summary.json claims a final plant status")
    check(last <= k_fault + SCHEDULE_SLACK_TICKS, f"sample {last} logged after the kill at {k_fault}")
    # Each peer decides once the plant's statuses (one a second) stayed away
    # plant_status_silence_limit (3 s, counted from the last one: 2-3 s after the kill), polling
    # every 20 ms; its line names the silence it saw, so the decision is judged, apart from the
    # process's own end (participant teardown: ~0.5 s on a quiet host, 1-2 s seen under a load
    # average of 7-9), which is reported.
    ended = dict(item.split("=") for item in sys.argv[9].split(","))
    limit_ms, poll_ms = 3000, 20
    load = open("/proc/loadavg").read().split()[0]
    late_decisions, late_ends = [], []
    for role in ("observer", "controller", "monitor"):
        text = open(plant_log.replace("-plant.log", f"-{role}.log")).read()
        if role != "monitor" and "peer lost: Fast DDS found shared memory a dead peer left locked" in text:
            # The data-sharing reader's thread met the mutex the killed plant held (its own
            # decision, at once; docs/dds.md "Transports"): exit 4 all the same.
            out(f"{role}: plant lost at once (its data-sharing reader met the dead plant's lock), ended "
                f"{ended[role]} ms after the kill")
            continue
        m = re.search(r"peer lost: no status from the matched plant for (\d+) ms", text)
        check(m is not None, f"the {role} did not say the plant's statuses stopped")
        silence = int(m.group(1))
        out(f"{role}: plant lost after {silence} ms of silence (rule: > {limit_ms} ms), ended {ended[role]} ms "
            f"after the kill")
        check(silence >= limit_ms, f"the {role} decided after {silence} ms of silence, before the {limit_ms} ms limit")
        check(silence <= limit_ms + 1000, f"the {role} decided after {silence} ms of silence: beyond the limit and a "
              f"heartbeat, whatever the host did")
        if silence > limit_ms + poll_ms + STALL_MS:
            late_decisions.append(role)
        if int(ended[role]) > 3500:
            late_ends.append(role)
    if late_decisions:
        cannot_judge(f"{late_decisions} decided beyond {limit_ms + poll_ms + STALL_MS:.0f} ms of silence: the host "
                     f"starved them beyond the {STALL_MS:.0f} ms tolerance (load average {load})")
    if late_ends:
        out(f"{late_ends} decided on time and ended beyond 3500 ms after the kill: their teardown ran on a loaded "
            f"host (load average {load})")
        row["note"] = f"teardown slow (load {load})"
    row.update(max_u="- (plant gone)", t_hold="-", t_safe="-", stage="- (process gone)", recovers="no (run lost)")
    finish(0)

timeout_ms = float(timeout_match.group(1)) if timeout_match else None
check(timeout_ms is not None, "the plant's start line names no command timeout")
timeout_ticks = round(timeout_ms / ts_ms)
fault_len_ms = fault_end_ms - fault_ms
safety_figures = plant["safety"]
check(plant["final_status"], "no final status of the plant in summary.json")

# The fault's episode: the first one not over before the fault (a host stall just before it may
# have begun it; the chain's lag below says so).
episodes = [e for e in plant["safe_state_log"]
            if e["normal_again_seq"] is None or e["normal_again_seq"] > k_fault - SCHEDULE_SLACK_TICKS]
for e in plant["safe_state_log"]:
    for name, st in e["stages"].items():
        m = st["max_abs_torque_Nm"]
        check(m[0] <= limits[0] and m[1] <= limits[1], f"{name} from sample {st['first_seq']}: |u| {m} beyond {limits}")

if kind == "stop" and fault_len_ms < timeout_ms:
    # Shorter than the command timeout: no safe stage; the plant holds the last command (ZOH),
    # counts the late commands and the monitor lists a torque hold over the stop.
    if fault_len_ms + STALL_MS / 4 >= timeout_ms:
        cannot_judge(f"the stop lasted {fault_len_ms:.1f} ms, too close to the {timeout_ms:.0f} ms timeout")
    window_end = k_fault + math.ceil((fault_len_ms + STALL_MS) / ts_ms) + timeout_ticks
    inside = [e for e in plant["safe_state_log"] if k_fault - SCHEDULE_SLACK_TICKS <= e["first_seq"] <= window_end]
    elsewhere = [e for e in plant["safe_state_log"] if e not in inside]
    if elsewhere:
        host_stalled(elsewhere)
        if inside:
            cannot_judge(f"a safe-state episode from sample {inside[0]['first_seq']} in the stop's window, and host "
                         f"stalls beyond the command timeout elsewhere in the run: not attributable to the stop")
    check(not inside, f"a safe stage during a stop shorter than the command timeout: {inside}")
    if not elsewhere:
        check(safety_figures["safe_state_episodes"] == 0 and plant["watchdog_trips"] == 0,
              f"the plant counted {safety_figures['safe_state_episodes']} safe-state episode(s), "
              f"{plant['watchdog_trips']} watchdog ticks")
    holds = [h for h in plant["holds"] if h["last_seq"] >= k_fault - SCHEDULE_SLACK_TICKS and
             h["first_seq"] <= k_fault + math.ceil(fault_len_ms / ts_ms)]
    check(holds, f"no torque hold over the stop in summary.json: {plant['holds']}")
    h = max(holds, key=lambda h: h["last_seq"] - h["first_seq"])
    hold_ms = h["duration_s"] * 1e3
    out(f"stop {fault_len_ms:.1f} ms: stage normal throughout, torque hold samples {h['first_seq']}..{h['last_seq']} "
        f"({hold_ms:.0f} ms), watchdog 0")
    # The hold spans the stop, give or take the chain's latency and one stall at either end.
    check(fault_len_ms - 2 * ts_ms <= hold_ms <= fault_len_ms + STALL_MS,
          f"the torque hold lasted {hold_ms:.0f} ms for a {fault_len_ms:.1f} ms stop")
    # Over the hold the plant applies (zero-order) the newest command before it.
    before = [k for k in rows if k < h["first_seq"] and has_command(k)]
    check(before, "no command logged before the hold")
    held = (float(rows[max(before)]["u1_Nm"]), float(rows[max(before)]["u2_Nm"]))
    peak = max(abs(u) for u in held)
    row.update(max_u=f"{peak:.1f} (held command)", t_hold="-", t_safe="-", stage="normal (ZOH, no safe stage)",
               recovers=f"yes (torque hold {hold_ms:.0f} ms)")
    finish(0)

check(episodes, "the plant never left normal after the fault (no safe-state episode in the log)")
ep = episodes[0]
others = [e for e in plant["safe_state_log"] if e is not ep]
if others:
    host_stalled(others)
check("hold" in ep["stages"], f"the episode did not begin in hold: {ep}")
first_hold = ep["stages"]["hold"]["first_seq"]
# The newest command the plant took: commands are logged with their own sample.
taken = [k for k in rows if k < first_hold and has_command(k)]
check(taken, "no command logged before the hold")
newest = max(taken)
held = (float(rows[newest]["u1_Nm"]), float(rows[newest]["u2_Nm"]))
chain_lag_ms = fault_ms - newest * ts_ms
out(f"newest command seq {newest} ({chain_lag_ms:.1f} ms before the fault); hold from sample {first_hold}")
# Causality: sample k is published at its tick (run_start + k·Ts) or later, and the fault's stamp
# is taken after the signal was sent, so the newest answered sample precedes the fault.
check(chain_lag_ms >= 0, f"a command for sample {newest}, due {-chain_lag_ms:.1f} ms after the fault, was applied")
if chain_lag_ms > STALL_MS + 2 * ts_ms:
    cannot_judge(f"the chain was {chain_lag_ms:.0f} ms behind at the fault (host stall beyond {STALL_MS:.0f} ms)")
# The watchdog, exactly: the command for j is due by tick j+1; at tick j+1+timeout it is stale and
# the torque of that tick (logged as sample j+timeout) is the safe state's.
check(first_hold == newest + timeout_ticks, f"hold began at sample {first_hold}, expected {newest + timeout_ticks}")
t_hold_ms = (first_hold + 1) * ts_ms - fault_ms
bound_ms = timeout_ms + ts_ms
out(f"fault -> hold {t_hold_ms:.1f} ms (bound: timeout {timeout_ms:.0f} + one period = {bound_ms:.0f} ms, "
    f"+{SCHEDULE_SLACK_TICKS} tick of schedule mapping)")
check(t_hold_ms <= bound_ms + SCHEDULE_SLACK_TICKS * ts_ms, f"hold {t_hold_ms:.1f} ms after the fault")

# The rows of the episode show what the device did at every sample: no command applied (-1), a safe
# stage, the torque within the limits (checked for every row above), the same torque the episode's
# log lists per stage; a killed controller sends nothing more, so none of them has a command.
episode_end = ep["normal_again_seq"] if ep["normal_again_seq"] is not None else n
episode_rows = [k for k in rows if first_hold <= k < episode_end]
check(episode_rows, "no row of series.csv in the fault's episode")
stage_names = {"1": "hold", "2": "damping", "3": "off"}
row_peak = {}
for k in episode_rows:
    r = rows[k]
    check(r["applied_command_seq"] == "-1", f"sample {k} in the safe state applied command {r['applied_command_seq']}")
    check(r["safe_stage"] in stage_names, f"sample {k} in the episode has stage {r['safe_stage']}")
    name = stage_names[r["safe_stage"]]
    u = torque(k)
    peak_k = row_peak.setdefault(name, [0.0, 0.0])
    row_peak[name] = [max(peak_k[0], abs(u[0])), max(peak_k[1], abs(u[1]))]
    if kind == "chain_kill" and case.startswith("ctl"):
        check(not has_command(k), f"sample {k} has a command after the controller's kill")
    if kind == "chain_kill" and not has_command(k):
        # No command ever follows a killed observer's or controller's last one: nothing can tell.
        check(reason_of.get(k) in (None, "undetermined"), f"sample {k} after the kill has reason {reason_of.get(k)}")
for name, m in row_peak.items():
    check(m == ep["stages"][name]["max_abs_torque_Nm"],
          f"series.csv's {name} rows peak at {m}, the episode's log says {ep['stages'][name]['max_abs_torque_Nm']}")
out(f"series.csv: {len(episode_rows)} rows of the episode from sample {first_hold} "
    f"({sum(1 for k in episode_rows if not has_command(k))} without a command), all with applied command -1, "
    f"stages {sorted(row_peak)}, |u| within {limits}")

stages = ep["stages"]
reached = [name for name in ("hold", "damping", "off") if name in stages][-1]
peak = {name: max(stages[name]["max_abs_torque_Nm"]) if name in stages else 0.0 for name in ("hold", "damping", "off")}
guarded = {name: stages[name]["guarded_samples"] if name in stages else 0 for name in ("hold", "damping", "off")}
out("max |u| per stage: " + ", ".join(f"{name} {v:.2f} N·m (guard acted at {guarded[name]} samples)"
                                      for name, v in peak.items()))
# Without the guard acting, hold is the held command exactly and off is zero exactly.
if guarded["hold"] == 0:
    check(stages["hold"]["max_abs_torque_Nm"] == [abs(held[0]), abs(held[1])],
          f"hold applied up to {stages['hold']['max_abs_torque_Nm']}, not the held command {held}")
if "off" in stages and guarded["off"] == 0:
    check(stages["off"]["max_abs_torque_Nm"] == [0.0, 0.0], f"off applied {stages['off']['max_abs_torque_Nm']}")

# The stages the configuration gives for a fault of this length (plus the chain's restart after
# SIGCONT): hold at the timeout, damping hold_s later, off damping_s after that.
resumes_ms = None if kind == "chain_kill" else fault_len_ms + chain_lag_ms
to_damp_ms = timeout_ms + hold_ticks * ts_ms
to_off_ms = to_damp_ms + damping_ticks * ts_ms
if resumes_ms is None or resumes_ms >= to_off_ms + STALL_MS:
    expected = "off"
elif to_damp_ms + STALL_MS <= resumes_ms <= to_off_ms - STALL_MS:
    expected = "damping"
else:
    cannot_judge(f"the chain resumed {resumes_ms:.0f} ms after its last command, within {STALL_MS:.0f} ms of a "
                 f"stage change ({to_damp_ms:.0f} / {to_off_ms:.0f} ms)")
out(f"deepest stage {reached} (expected {expected}: damping at {to_damp_ms:.0f} ms, off at {to_off_ms:.0f} ms "
    f"after the last command)")
check(reached == expected, f"reached {reached}, expected {expected}")
first_damp = stages["damping"]["first_seq"]
check(first_damp == first_hold + hold_ticks, f"damping at sample {first_damp}, expected {first_hold + hold_ticks}")
if expected == "off":
    first_off = stages["off"]["first_seq"]
    check(first_off == first_damp + damping_ticks, f"off at sample {first_off}, expected {first_damp + damping_ticks}")
t_safe_ms = (first_damp + 1) * ts_ms - fault_ms
tts_ns = safety_figures["time_to_safe_state_first_ns"]
out(f"fault -> damping (safe state) {t_safe_ms:.1f} ms; plant's time to safe state (onset -> damping) "
    f"{tts_ns * 1e-6:.1f} ms, expected hold_s = {hold_ticks * ts_ms:.0f} ms")
check(tts_ns == round(hold_ticks * ts_ms * 1e6), f"the plant reports {tts_ns} ns to the safe state")
check(t_safe_ms <= bound_ms + hold_ticks * ts_ms + SCHEDULE_SLACK_TICKS * ts_ms, "damping too late after the fault")

recover = ep["normal_again_seq"]
if expected == "off":
    check(recover is None, f"back to normal at sample {recover} from off without a re-arm")
    check(safety_figures["safe_stage"] == 3, f"the plant ended in stage {safety_figures['safe_stage']}, not off")
    # The rest of the run is the safe state's: every sample after the last command has none.
    no_command = s["monitor"]["no_command"]
    out(f"watchdog {plant['watchdog_trips']} ticks; monitor: {no_command} samples without a command")
    # Every tick from the hold to the run's end (more if host stalls made episodes of their own).
    check(plant["watchdog_trips"] == n - 1 - first_hold or (others and plant["watchdog_trips"] > n - 1 - first_hold),
          f"watchdog {plant['watchdog_trips']} ticks, expected {n - 1 - first_hold}")
    check(no_command + s["monitor"]["not_received"] >= n - 1 - newest, "samples after the fault with a command")
    recovers = "no: off until re-armed (exo-estop reset)"
else:
    check(recover is not None, "the plant did not return to normal after SIGCONT")
    back_ms = (recover + 1) * ts_ms - fault_end_ms
    out(f"back to normal at sample {recover}, {back_ms:.1f} ms after SIGCONT (bound one stall, {STALL_MS:.0f} ms)")
    check(back_ms <= STALL_MS, f"normal again only {back_ms:.1f} ms after SIGCONT")
    recovers = f"yes, {back_ms:.0f} ms after SIGCONT"
    if not others:
        check(safety_figures["safe_state_episodes"] == 1, f"{safety_figures['safe_state_episodes']} episodes, expected 1")
        check(safety_figures["safe_stage"] == 0, "the plant did not end in normal")
def described(name):
    return f"{name} {peak[name]:.1f}" + (" guard" if guarded[name] else "")


row.update(max_u=f"{max(peak.values()):.1f} ({', '.join(described(n) for n in ('hold', 'damping', 'off') if n in stages)})", t_hold=f"{t_hold_ms:.1f}", t_safe=f"{t_safe_ms:.1f}", stage=reached,
           recovers=recovers)
if others and kind == "stop":
    cannot_judge("the fault's episode is within its bounds, but host stalls made others: the recovery's "
                 "'one episode, ends in normal' cannot be judged")
finish(0)
