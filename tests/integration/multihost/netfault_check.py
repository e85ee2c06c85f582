#!/usr/bin/env python3
"""Judges one run of netfault_test.sh from the monitor's run folder (series.csv, summary.json,
scenario.yaml) and the processes' logs, prints its figures and appends one row to RESULTS.

  netfault_check.py link_down  CASE RUN_DIR RESULTS --fault-start-ns N --fault-end-ns N --rematch-s S --logs PREFIX
  netfault_check.py delay_loss CASE RUN_DIR RESULTS --logs PREFIX --delayer-logs A B --loss P --delay-ms D
  netfault_check.py table RESULTS

PREFIX: the logs are PREFIX-<role>.log. Times on CLOCK_MONOTONIC (the plant's clock; the
namespaces share it). Every expected figure comes from the run's own scenario.yaml (rate, hold_s,
damping_s, reengage_s, torque limits) and the plant's start line (its command timeout). Exits 1
with the reason on a violated bound.

Bounds:
- Tracking: |x - x_ref| <= (Ts·K·λmax(M⁻¹) + 2·ρ·Ts)/β, the physics bound on the settled SMC
  tracking error (tests/unit/closed_loop/closed_loop_test.cpp, settled_tracking_bound();
  summary.json's loop_design.settled_tracking_bound_rad, 0.0989 rad at 1 kHz: the bound
  realtime_test.sh holds a faultless run to), from reset + reengage_s (the blend's end,
  docs/safety.md "Bumpless return to control") to the end for a link-down. Under delay the
  command a tick applies answers a measurement a round trip older, not one period: the same
  bound with Ts replaced by Ts + the run's loop round trip p50 (summary.json's latency), over the
  settled window (from 2 s).
- Fault -> hold: at most the command timeout + one period + STALL_MS (fault_check.py: the host's
  stalls); hold -> damping exactly hold_s, damping -> off exactly damping_s (tick counts).
- Torque: |applied u| within the scenario's limits at every row.
- Samples: rows + not received == expected; a row without its own command has a reason: a safe
  stage (the watchdog's), or, in normal, a command late or lost within the command timeout of the
  last one that came (the plant holds it: zero-order hold); any other is a failure.
"""
import argparse
import csv
import json
import math
import os
import re
import sys

STALL_MS = 80.0
STAGES = {0: "normal", 1: "hold", 2: "damping", 3: "off"}


def fail(case, msg):
    print(f"[{case}] FAIL: {msg}", flush=True)
    sys.exit(1)


class Run:
    def __init__(self, case, run_dir, logs):
        self.case = case
        self.s = json.load(open(os.path.join(run_dir, "summary.json")))
        self.rate = self.s["scenario"]["sample_rate_hz"]
        self.ts_ms = 1e3 / self.rate
        yaml_text = open(os.path.join(run_dir, "scenario.yaml")).read()
        safety = yaml_text[yaml_text.index("\nsafety:"):]
        self.hold_ticks = round(float(re.search(r"^  hold_s: (\S+)", safety, re.M).group(1)) * self.rate)
        self.damping_ticks = round(float(re.search(r"^  damping_s: (\S+)", safety, re.M).group(1)) * self.rate)
        self.limits = [float(v) for v in re.findall(r"^      torque_limit_Nm: (\S+)", safety, re.M)[:2]]
        m = re.search(r"^  reengage_s: (\S+)", yaml_text[yaml_text.index("\ncontroller:"):], re.M)
        self.reengage_s = float(m.group(1)) if m else 0.0
        self.logs = {role: open(f"{logs}-{role}.log").read() for role in ("plant", "observer", "controller", "monitor")}
        t = re.search(r"command timeout (\d+(?:\.\d+)?) ms", self.logs["plant"])
        self.check(t is not None, "the plant's start line has no command timeout")
        self.timeout_ms = float(t.group(1))
        self.timeout_ticks = round(self.timeout_ms / self.ts_ms)
        self.rows = {int(r["k"]): r for r in csv.DictReader(open(os.path.join(run_dir, "series.csv")))}
        self.row = {"case": case}
        self.bound_rad = self.s["loop_design"]["settled_tracking_bound_rad"]

    def out(self, msg):
        print(f"[{self.case}] {msg}", flush=True)

    def check(self, cond, msg):
        if not cond:
            fail(self.case, msg)

    def has_command(self, k):
        return not math.isnan(float(self.rows[k]["u1_Nm"]))

    def stage(self, k):
        return int(self.rows[k]["safe_stage"])

    def accounted(self):
        """Rows + not received == expected; every command-less row's reason, counted."""
        n, logged, lost = self.s["expected_samples"], self.s["samples"], self.s["monitor"]["not_received"]
        self.check(len(self.rows) == logged, f"series.csv has {len(self.rows)} rows, summary.json says {logged}")
        self.check(logged + lost == n, f"rows {logged} + not received {lost} != expected {n}")
        reasons = {"safe stage (watchdog)": 0, "late or lost command, previous held": 0, "before the first command": 0}
        last_command = None
        for k in sorted(self.rows):
            if self.has_command(k):
                last_command = k
                continue
            if self.stage(k) != 0:
                reasons["safe stage (watchdog)"] += 1
            elif last_command is None:
                reasons["before the first command"] += 1
            else:
                self.check(k - last_command <= self.timeout_ticks,
                           f"sample {k}: no command for {k - last_command} ticks yet in normal "
                           f"(the watchdog trips at {self.timeout_ticks})")
                reasons["late or lost command, previous held"] += 1
        without = sum(reasons.values())
        self.check(without == self.s["monitor"]["no_command"],
                   f"{without} command-less rows, summary.json counts {self.s['monitor']['no_command']}")
        text = ", ".join(f"{v} {k}" for k, v in reasons.items() if v)
        self.out(f"samples: {logged} rows ({without} without their own command: {text or 'none'}) + {lost} not "
                 f"received = {n} expected")
        self.row["accounted"] = f"{logged}+{lost}={n} ({without} w/o command)"

    def torque_within_limits(self):
        peak = [0.0, 0.0]
        for r in self.rows.values():
            for j, c in enumerate(("applied_u1_Nm", "applied_u2_Nm")):
                peak[j] = max(peak[j], abs(float(r[c])))
        self.out(f"max |applied u| hip {peak[0]:.1f} knee {peak[1]:.1f} N·m (limits {self.limits[0]:g}, {self.limits[1]:g})")
        self.check(all(p <= lim + 1e-9 for p, lim in zip(peak, self.limits)), "a torque beyond its limit was applied")
        self.row["max_u"] = f"{peak[0]:.1f}/{peak[1]:.1f}"

    def tracking(self, first_k, what, bound_rad):
        err, sq, n = [0.0, 0.0], [0.0, 0.0], 0
        for k in sorted(self.rows):
            if k < first_k:
                continue
            r = self.rows[k]
            n += 1
            for j, (x, ref) in enumerate((("x1_rad", "x1_ref_rad"), ("x3_rad", "x3_ref_rad"))):
                e = abs(float(r[x]) - float(r[ref]))
                err[j] = max(err[j], e)
                sq[j] += e * e
        self.check(n > 0, f"no row {what}")
        rms = [math.sqrt(v / n) for v in sq]
        self.out(f"tracking {what} ({n} rows): max |x - x_ref| hip {err[0]:.4f} knee {err[1]:.4f} rad, rms hip "
                 f"{rms[0]:.4f} knee {rms[1]:.4f} rad (bound {bound_rad:.4f} rad)")
        self.check(max(err) <= bound_rad, f"tracking error {what} beyond {bound_rad:.4f} rad")
        self.row["tracking"] = f"max {err[0]:.3f}/{err[1]:.3f}, rms {rms[0]:.4f}/{rms[1]:.4f}"

    def plant_misses(self):
        m = re.search(r"exo-plant: finished (\d+) samples.*?deadline misses (\d+) \(([0-9.]+) %\)", self.logs["plant"])
        self.check(m is not None, "the plant's end line has no deadline misses")
        return int(m.group(2)), float(m.group(3))

    def episodes(self):
        """Runs of consecutive rows in a safe stage: (first k, last k, deepest stage)."""
        out, start, deepest = [], None, 0
        for k in sorted(self.rows):
            st = self.stage(k)
            if st != 0 and start is None:
                start, deepest = k, st
            elif st != 0:
                deepest = max(deepest, st)
            elif start is not None:
                out.append((start, k - 1, deepest))
                start = None
        if start is not None:
            out.append((start, max(self.rows), deepest))
        return out

    def finish(self, results):
        self.row["result"] = "pass"
        with open(results, "a") as f:
            f.write(json.dumps(self.row) + "\n")


def outages(run):
    """Each process's lost / back lines: the outage it saw."""
    seen = {}
    for role, text in run.logs.items():
        back = re.findall(r"is back \(.*?\) after an outage of ([0-9.]+) s", text)
        lost = len(re.findall(r"warning: lost the ", text))
        seen[role] = (lost, back)
    return seen


def link_down(args):
    run = Run(args.case, args.run_dir, args.logs)
    run_start_ns = run.s["plant"]["run_start_ns"]
    run.check(run_start_ns > 0, "summary.json has no plant run start")
    fault_ms = (args.fault_start_ns - run_start_ns) * 1e-6
    up_ms = (args.fault_end_ns - run_start_ns) * 1e-6
    k_fault = int(fault_ms / run.ts_ms)
    run.out(f"link down at {fault_ms / 1e3:.3f} s of the run (sample {k_fault}), up at {up_ms / 1e3:.3f} s "
            f"({(up_ms - fault_ms) / 1e3:.2f} s)")
    eps = [e for e in run.episodes() if e[1] >= k_fault - run.timeout_ticks]
    run.check(eps, "no safe-state episode after the link went down")
    first, last, deepest = eps[0]
    run.check(deepest == 3, f"the fault's episode reached {STAGES[deepest]}, not off")
    t = {}
    if args.monitor_ns == "a":
        # The monitor is with the plant: every row of the episode is there to time it.
        k_hold = first
        k_damp = next(k for k in range(first, last + 1) if run.stage(k) >= 2)
        k_off = next(k for k in range(first, last + 1) if run.stage(k) == 3)
        t = {name: k * run.ts_ms - fault_ms for name, k in (("hold", k_hold), ("damping", k_damp), ("off", k_off))}
        window_ms = (args.fault_start_ns - args.fault_before_ns) * 1e-6
        run.out(f"(the link went down within the {window_ms:.1f} ms of `ip link set`: the times below are from its "
                f"end, at most that much longer from its start)")
        run.out(f"fault -> hold {t['hold']:.1f} ms, -> damping {t['damping']:.1f} ms, -> off {t['off']:.1f} ms "
                f"(timeout {run.timeout_ms:g} ms, hold_s {run.hold_ticks} ticks, damping_s {run.damping_ticks} ticks)")
        run.check(t["hold"] <= run.timeout_ms + run.ts_ms + STALL_MS,
                  f"hold {t['hold']:.1f} ms after the fault: beyond timeout + one period + {STALL_MS:g} ms")
        run.check(k_damp - k_hold == run.hold_ticks, f"hold lasted {k_damp - k_hold} ticks, hold_s is {run.hold_ticks}")
        run.check(k_off - k_damp == run.damping_ticks,
                  f"damping lasted {k_off - k_damp} ticks, damping_s is {run.damping_ticks}")
        k_off_seen = k_off
    else:
        # The monitor is across the link: the episode's start is in its gap; the plant's own
        # figures (its end line) time it, the rows show off from the link's return to the reset.
        m = re.search(r"time to safe state first ([0-9.]+) ms", run.logs["plant"])
        run.check(m is not None, "the plant's end line has no time to safe state")
        gaps = run.s["monitor"]["gaps"]
        run.check(gaps, "the monitor across the link received every sample through the outage")
        for g in gaps:
            run.check(g["reason"] == "not_received", f"a gap with the reason {g['reason']}")
            run.check(g["first_seq"] * run.ts_ms >= fault_ms - 1000.0 and g["last_seq"] * run.ts_ms <= up_ms + 5000.0,
                      f"a gap {g['first_seq']}..{g['last_seq']} outside the outage")
        missing = sum(g["last_seq"] - g["first_seq"] + 1 for g in gaps)
        run.out(f"monitor across the link: {missing} samples not received in {len(gaps)} gap(s), from "
                f"{gaps[0]['first_seq'] * run.ts_ms / 1e3:.3f} s to {gaps[-1]['last_seq'] * run.ts_ms / 1e3:.3f} s; the "
                f"plant's own hold -> damping {m.group(1)} ms")
        k_off_seen = next(k for k in sorted(run.rows) if first <= k <= last and run.stage(k) == 3)
    run.check(all(run.stage(k) == 3 for k in range(k_off_seen, last + 1) if k in run.rows), "left off before the reset")
    k_back = last + 1
    run.check(k_back in run.rows, "the plant never came back to normal (the reset)")
    run.check(k_back * run.ts_ms > up_ms, "back in normal before the link came back")
    run.out(f"off until the reset at {k_back * run.ts_ms / 1e3:.3f} s "
            f"({(k_back * run.ts_ms - up_ms) / 1e3:.2f} s after the link's return; rematch {args.rematch_s} s after it)")
    later = [e for e in eps[1:]]
    run.check(not later, f"more safe-state episodes after the reset: {later[:4]}")
    seen = outages(run)
    for role in ("observer", "controller") + (() if args.monitor_ns == "a" else ("monitor",)):
        lost, back = seen[role]
        run.check(lost == 1 and len(back) == 1, f"exo-{role}: {lost} lost and {len(back)} back lines, expected one each")
    run.out("outage seen: " + ", ".join(f"{role} {seen[role][1][0]} s" if seen[role][1] else f"{role} none"
                                        for role in ("plant", "monitor", "observer", "controller")))
    run.accounted()
    run.torque_within_limits()
    blend_end = k_back + round(run.reengage_s * run.rate)
    run.tracking(blend_end, f"from the reset + reengage_s {run.reengage_s:g} s", run.bound_rad)
    misses, pct = run.plant_misses()
    run.out(f"plant deadline misses {misses} ({pct:.1f} %)")
    if t:
        run.row.update(t_hold=f"{t['hold']:.1f}", t_damping=f"{t['damping']:.1f}", t_off=f"{t['off']:.1f}")
    run.row.update(outage=", ".join(f"{role[:3]} {seen[role][1][0]}" for role in ("observer", "controller", "monitor")
                                    if seen[role][1]) + " s",
                   rematch=f"{args.rematch_s} s", misses=f"{misses} ({pct:.1f} %)")
    run.finish(args.results)


def delay_loss(args):
    run = Run(args.case, args.run_dir, args.logs)
    from_s = (args.fault_start_ns - run.s["plant"]["run_start_ns"]) * 1e-9
    run.out(f"delay and loss from {from_s:.3f} s of the run")
    run.check(from_s < 2.0, "the delay began after the settled window's start (2 s): the host held this script up")
    misses, pct = run.plant_misses()
    eps = run.episodes()
    deepest = max((e[2] for e in eps), default=0)
    held = sum(1 for k in run.rows if not run.has_command(k) and run.stage(k) == 0)
    run.out(f"plant deadline misses {misses} ({pct:.1f} %); rows in normal on a held command {held}; safe-state "
            f"episodes {len(eps)} (deepest {STAGES[deepest]})")
    for role in ("observer", "controller", "monitor"):
        run.check("warning: lost the" not in run.logs[role], f"exo-{role} lost a peer under delay and loss")
    delayed = dropped = 0
    for path in args.delayer_logs:
        text = open(path).read()
        m = re.search(r"(\d+) packets: (\d+) delayed, (\d+) dropped.*?delay p50 ([0-9.]+) ms, max ([0-9.]+) ms", text)
        run.check(m is not None, f"{path} has no counters line")
        total, d, x, p50, mx = int(m[1]), int(m[2]), int(m[3]), float(m[4]), float(m[5])
        run.check(total == d + x, f"{path}: {total} packets != {d} delayed + {x} dropped")
        run.check(p50 >= args.delay_ms, f"{path}: achieved delay p50 {p50} ms below {args.delay_ms} ms")
        delayed, dropped = delayed + d, dropped + x
    total = delayed + dropped
    run.check(total > 0, "no packet went through the delayers")
    frac = dropped / total
    sigma = math.sqrt(args.loss * (1 - args.loss) / total)
    run.out(f"delayers: {total} packets, {dropped} dropped ({100 * frac:.2f} %, asked {100 * args.loss:g} % "
            f"± {500 * sigma:.2f} % at 5 sigma)")
    run.check(abs(frac - args.loss) <= 5 * sigma, "the drop fraction is not the one asked for")
    run.accounted()
    run.torque_within_limits()
    round_trip_ms = run.s["latency"]["loop_round_trip"]["p50_us"] * 1e-3
    bound = run.bound_rad * (run.ts_ms + round_trip_ms) / run.ts_ms
    run.out(f"loop round trip p50 {round_trip_ms:.2f} ms: tracking bound {run.bound_rad:.4f} rad x "
            f"({run.ts_ms:g} + {round_trip_ms:.2f}) / {run.ts_ms:g} = {bound:.4f} rad")
    run.tracking(round(2.0 * run.rate), "over the settled window (from 2 s)", bound)
    run.row.update(misses=f"{misses} ({pct:.1f} %)", t_hold="-" if not eps else f"{len(eps)} episode(s)",
                   stage=STAGES[deepest], packets=f"{total} ({dropped} dropped)")
    run.finish(args.results)


def table(results):
    rows = [json.loads(line) for line in open(results)]
    cols = [("case", "case"), ("t_hold", "fault -> hold, ms"), ("t_damping", "-> damping, ms"), ("t_off", "-> off, ms"),
            ("outage", "outage seen"), ("rematch", "rematch after link up"), ("tracking", "tracking |e| max, rms (rad)"),
            ("max_u", "max |u| N·m"), ("misses", "plant misses"), ("packets", "packets"), ("accounted", "samples"),
            ("result", "result")]
    print("| " + " | ".join(t for _, t in cols) + " |")
    print("|" + "---|" * len(cols))
    for r in rows:
        print("| " + " | ".join(str(r.get(k, "")) for k, _ in cols) + " |")


def main():
    if sys.argv[1] == "table":
        table(sys.argv[2])
        return
    p = argparse.ArgumentParser()
    p.add_argument("kind", choices=["link_down", "delay_loss"])
    p.add_argument("case")
    p.add_argument("run_dir")
    p.add_argument("results")
    p.add_argument("--logs", required=True)
    p.add_argument("--fault-start-ns", type=int)
    p.add_argument("--fault-before-ns", type=int)
    p.add_argument("--fault-end-ns", type=int)
    p.add_argument("--rematch-s")
    p.add_argument("--monitor-ns", default="a")
    p.add_argument("--delayer-logs", nargs=2)
    p.add_argument("--loss", type=float)
    p.add_argument("--delay-ms", type=float)
    args = p.parse_args()
    (link_down if args.kind == "link_down" else delay_loss)(args)


if __name__ == "__main__":
    main()
