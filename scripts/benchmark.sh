#!/usr/bin/env bash
# The distributed system's benchmark: from one run each, the real-time loop latency
# percentiles and deadline misses at 1 kHz and 10 kHz, next to a bare Fast DDS 3-hop chain with
# the same QoS, transport and real-time options measured in the same invocation (the floor), as
# ratios; and lockstep throughput next to the same chain run back to back (its floor) and exo-sim.
# With --veth (root and ip needed) also 1 kHz with --transport udp on every process twice: on one
# host, and with the plant in one network namespace and the observer, controller and monitor in
# another, joined by veth pairs on a bridge (tests/integration/multihost/netns_lib.sh; MTU 1500,
# EXO_MULTIHOST_MTU overrides), so every hop crosses the "network"; printed side by side as ratios.
# With --live also what watching and recording cost: 1 kHz real time with exo-monitor --live and
# two Foxglove clients (the npm reference client, tests/live/foxglove) subscribed to every channel
# against the same run without the live server, twice each, alternating; and exo-monitor's writers
# on the lockstep run's samples: series.csv against run.mcap (none, zstd, lz4), records/s, MB/s,
# sizes (exo-recording-benchmark).
# Usage: scripts/benchmark.sh [--untuned] [--duration S] [--veth] [--live]
#   (builds first; ~2 minutes, +25 s with --veth, +45 s with --live)
set -euo pipefail
cd "$(dirname "$0")/.."
rt_flags=(--fifo-priority 80 --cpus 0 --lock-memory)
monitor_flags=(--cpus 1)  # the monitor stays off the control CPU, at normal priority
floor_flags=(--fifo-priority 80 --cpus 0 --lock-memory)
label="tuned (plant, observer, controller at SCHED_FIFO 80 on CPU 0 with mlockall; monitor on CPU 1)"
duration=10
veth=0
live=0
while [ $# -gt 0 ]; do
  case "$1" in
    --untuned) rt_flags=(); monitor_flags=(); floor_flags=(); label="untuned (default scheduling)"; shift ;;
    --duration) duration=$2; shift 2 ;;
    --veth) veth=1; shift ;;
    --live) live=1; shift ;;
    *) echo "usage: $0 [--untuned] [--duration S] [--veth] [--live]" >&2; exit 2 ;;
  esac
done
if [ "$veth" -eq 1 ]; then
  [ "$(id -u)" -eq 0 ] || { echo "$0: --veth makes network namespaces: it needs root" >&2; exit 2; }
  command -v ip > /dev/null || { echo "$0: --veth needs ip (iproute2)" >&2; exit 2; }
fi
if [ "$live" -eq 1 ] && [ ! -d tests/live/foxglove/node_modules ]; then
  echo "$0: --live needs the npm reference client in tests/live/foxglove (scripts/setup.sh installs it)" >&2
  exit 2
fi
scripts/setup.sh > /dev/null
bin=${EXO_BUILD_DIR:-build/release}/bin
out=$(mktemp -d)
on_exit() {
  kill $(jobs -p) 2>/dev/null || true
  ! declare -F netns_teardown > /dev/null || netns_teardown  # --veth: the namespaces, their processes, the bridge
  rm -rf "$out"
}
trap on_exit EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
domain=$((150 + $$ % 50))
plant_in=()  # command prefixes: where the plant and its peers run (a network namespace with --veth)
peers_in=()
transport=()
monitor_extra=()  # --live: the monitor's live server
if [ "$veth" -eq 1 ]; then
  WORK=$out  # netns_lib.sh writes ip's errors there
  source tests/integration/multihost/netns_lib.sh
  trap on_exit EXIT  # netns_lib.sh sets its own (for the tests); on_exit tears the namespaces down
  TAG="exobm$$"
  MTU=${EXO_MULTIHOST_MTU:-1500}  # what a user's network has
fi

# A benchmark scenario: the nominal one at the given rate and duration.
make_scenario() {  # <rate_hz> <file>
  local substeps=10
  printf 'name: bench-%s\ndescription: nominal load, benchmark length\nduration_s: %s\nsample_rate_hz: %s\nplant:\n  substeps: %s\n  step_load: {enabled: true, start_s: 7.0, torque_Nm: [3.0, 2.0]}\nmetrics:\n  windows:\n    - {name: all, start_s: 0.0, end_s: %s}\n' \
    "$1" "$duration" "$1" "$substeps" "$duration" > "$2"
}

run_system() {  # <scenario> <mode> <run folder>   (plant_in, peers_in, transport: above)
  local args=("$1" --domain "$domain" --mode "$2" "${transport[@]}")
  "${peers_in[@]}" "$bin/exo-observer" "${args[@]}" "${rt_flags[@]}" > "$out/observer.log" 2>&1 &
  "${peers_in[@]}" "$bin/exo-controller" "${args[@]}" "${rt_flags[@]}" > "$out/controller.log" 2>&1 &
  "${peers_in[@]}" "$bin/exo-monitor" "${args[@]}" "${monitor_flags[@]}" ${monitor_extra[@]+"${monitor_extra[@]}"} \
    -o "$3" > "$out/monitor.log" 2>&1 &
  local monitor=$!
  if [ ${#monitor_extra[@]} -gt 0 ]; then  # two Foxglove clients on every channel, for the whole run
    local port="" i
    for ((i = 0; i < 200; ++i)); do
      sleep 0.05
      port=$(sed -n 's|.*live view on http://127.0.0.1:\([0-9]*\)/.*|\1|p' "$out/monitor.log" | head -1)
      [ -z "$port" ] || break
    done
    [ -n "$port" ] || { echo "$0: the monitor did not start its live server" >&2; exit 1; }
    for i in 1 2; do
      node tests/live/foxglove/run_client.mjs watch "$port" "$((duration + 2))" > "$out/client-$i-$(basename "$3").log" 2>&1 &
    done
  fi
  # In the background, so that a signal's trap (and the clean-up on exit) need not wait for the run.
  "${plant_in[@]}" "$bin/exo-plant" "${args[@]}" "${rt_flags[@]}" > "$out/plant.log" 2>&1 &
  wait $!
  wait "$monitor"
  wait
}

floor() {  # <rate>
  "$bin/exo-dds-floor" --rate-hz "$1" --duration-s "$duration" --domain "$domain" "${floor_flags[@]}" 2>/dev/null | grep '^{"benchmark":"dds_floor"' | tail -1
}

echo "exo benchmark: $label, $duration s per run, domain $domain"
for rate in 1000 10000; do
  make_scenario "$rate" "$out/bench-$rate.yaml"
  floor "$rate" > "$out/floor-$rate.json"
  run_system "$out/bench-$rate.yaml" realtime "$out/rt-$rate"
done
"$bin/exo-sim" scenarios/nominal.yaml -o "$out/sim" -q
# Lockstep's floor: the same bare chain back to back (the plant writes y_{k+1} from the listener
# of command k), as many samples as the nominal run.
"$bin/exo-dds-floor" --back-to-back --rate-hz 1000 --duration-s 20 --domain "$domain" "${floor_flags[@]}" 2>/dev/null |
  grep '^{"benchmark":"dds_floor"' | tail -1 > "$out/floor-lockstep.json"
start=$(date +%s.%N)
run_system scenarios/nominal.yaml lockstep "$out/lockstep"
end=$(date +%s.%N)
if [ "$veth" -eq 1 ]; then
  # The same 1 kHz scenario, UDPv4 only on every process: on one host, then across the bridge.
  transport=(--transport udp)
  run_system "$out/bench-1000.yaml" realtime "$out/udp-one-host"
  make_hosts p o  # p: the plant; o: the observer, the controller, the monitor
  plant_in=(ip netns exec "$TAG-p")
  peers_in=(ip netns exec "$TAG-o")
  run_system "$out/bench-1000.yaml" realtime "$out/udp-veth"
  # What crossed the plant's cable: evidence that the loop went over the veth.
  in_ns p cat "/sys/class/net/${TAG}p/statistics/tx_packets" "/sys/class/net/${TAG}p/statistics/rx_packets" |
    paste -sd' ' > "$out/veth-packets"
  netns_teardown
  plant_in=() peers_in=() transport=()
fi

if [ "$live" -eq 1 ]; then
  for round in 1 2; do
    run_system "$out/bench-1000.yaml" realtime "$out/live-off-$round"
    monitor_extra=(--live 127.0.0.1:0)
    run_system "$out/bench-1000.yaml" realtime "$out/live-on-$round"
    monitor_extra=()
  done
fi

python3 - "$out" "$start" "$end" "$veth" "${MTU:-}" <<'PY'
import json, sys
out, start, end, veth, mtu = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4] == "1", sys.argv[5]
print(f"\n{'loop round trip (plant clock)':<34}{'p50 µs':>9}{'p90':>9}{'p99':>9}{'p99.9':>9}{'max':>10}{'missed':>10}")
for rate in (1000, 10000):
    f = json.load(open(f"{out}/floor-{rate}.json"))
    s = json.load(open(f"{out}/rt-{rate}/summary.json"))
    fl = f["loop_us"]
    sl = s["latency"]["loop_round_trip"]
    fmiss = f["miss_percent"]
    smiss = s["plant"]["deadline_miss_percent"]
    def row(name, p50, p90, p99, p999, mx, miss):
        print(f"{name:<34}{p50:>9.1f}{p90:>9.1f}{p99:>9.1f}{p999:>9.1f}{mx:>10.1f}{miss:>9.2f}%")
    row(f"floor, bare 3-hop chain, {rate//1000} kHz", fl["p50"], fl["p90"], fl["p99"], fl["p99.9"], fl["max"], fmiss)
    row(f"exo system, {rate//1000} kHz", sl["p50_us"], sl["p90_us"], sl["p99_us"], sl["p99_9_us"], sl["max_us"], smiss)
    print(f"{'  ratio system / floor':<34}{sl['p50_us']/fl['p50']:>9.2f}{sl['p90_us']/fl['p90']:>9.2f}{sl['p99_us']/fl['p99']:>9.2f}"
          f"{sl['p99_9_us']/fl['p99.9']:>9.2f}{sl['max_us']/fl['max']:>10.2f}")
veth_figures = {}
if veth:
    one = json.load(open(f"{out}/udp-one-host/summary.json"))
    net = json.load(open(f"{out}/udp-veth/summary.json"))
    print(f"\n1 kHz, --transport udp on every process (veth MTU {mtu}){'p50 µs':>9}{'p90':>9}{'p99':>9}{'p99.9':>9}{'max':>10}{'missed':>10}")
    for name, s in (("one host", one), ("veth: plant | obs, ctrl, monitor", net)):
        l = s["latency"]["loop_round_trip"]
        print(f"{'  ' + name:<43}{l['p50_us']:>9.1f}{l['p90_us']:>9.1f}{l['p99_us']:>9.1f}{l['p99_9_us']:>9.1f}{l['max_us']:>10.1f}"
              f"{s['plant']['deadline_miss_percent']:>9.2f}%")
    lo, ln = one["latency"]["loop_round_trip"], net["latency"]["loop_round_trip"]
    mo, mn = one["plant"]["deadline_miss_percent"], net["plant"]["deadline_miss_percent"]
    miss_ratio = f"{mn / mo:.2f}" if mo > 0 else f"{mn:.2f} % vs 0"
    print(f"{'  ratio veth / one host':<43}{ln['p50_us']/lo['p50_us']:>9.2f}{ln['p90_us']/lo['p90_us']:>9.2f}{ln['p99_us']/lo['p99_us']:>9.2f}"
          f"{ln['p99_9_us']/lo['p99_9_us']:>9.2f}{ln['max_us']/lo['max_us']:>10.2f}   missed: {miss_ratio}")
    tx, rx = open(f"{out}/veth-packets").read().split()
    print(f"  (the plant's veth: {int(tx):,} packets sent, {int(rx):,} received)")
    veth_figures = {"veth_1khz_p50_us": ln["p50_us"], "veth_1khz_p99_us": ln["p99_us"], "veth_1khz_miss_percent": mn,
                    "udp_one_host_1khz_p50_us": lo["p50_us"], "udp_one_host_1khz_p99_us": lo["p99_us"],
                    "udp_one_host_1khz_miss_percent": mo}
sim = json.load(open(f"{out}/sim/summary.json"))
lock = json.load(open(f"{out}/lockstep/summary.json"))
floor_lock = json.load(open(f"{out}/floor-lockstep.json"))
sim_rate = sim["samples"] / sim["wall_time_s"]
run_rate = lock["plant"]["samples_per_s"]  # the plant's clock, y_0 written .. last sample complete
wall_rate = lock["samples"] / (end - start)
floor_rate = floor_lock["samples_per_s"]
loop = lock["latency"]["loop_round_trip"]
print(f"\nlockstep, nominal (20 000 samples, monitor logging all):")
print(f"  exo system          {run_rate:>9,.0f} samples/s over the run ({lock['plant']['run_wall_s']:.2f} s), "
      f"loop p50 {loop['p50_us']:.1f} µs; {wall_rate:,.0f} samples/s with start-up and shutdown ({end - start:.2f} s)")
print(f"  floor, back to back {floor_rate:>9,.0f} samples/s, loop p50 {floor_lock['loop_us']['p50']:.1f} µs")
print(f"  ratio system / floor {run_rate / floor_rate:.2f}; exo-sim (one process) {sim_rate:,.0f} samples/s")
print(json.dumps({"benchmark": "exo_system", "lockstep_samples_per_s": run_rate, "lockstep_wall_samples_per_s": wall_rate,
                  "floor_back_to_back_samples_per_s": floor_rate, "sim_samples_per_s": sim_rate, **veth_figures}))
PY

if [ "$live" -eq 1 ]; then
  python3 - "$out" <<'PY'
import glob, json, sys
out = sys.argv[1]
print(f"\n1 kHz real time, live server off vs on with 2 Foxglove clients on every channel (alternating):")
print(f"{'':<34}{'p50 µs':>9}{'p99':>9}{'max':>10}{'missed':>10}{'lost':>7}")
figures = {}
for state in ("off", "on"):
    for round_ in (1, 2):
        s = json.load(open(f"{out}/live-{state}-{round_}/summary.json"))
        l = s["latency"]["loop_round_trip"]
        figures.setdefault(state, []).append((l["p50_us"], l["p99_us"]))
        print(f"{f'  live {state}, run {round_}':<34}{l['p50_us']:>9.1f}{l['p99_us']:>9.1f}{l['max_us']:>10.1f}"
              f"{s['plant']['deadline_miss_percent']:>9.2f}%{s['monitor']['lost_samples']:>7}")
mean = lambda state, i: sum(f[i] for f in figures[state]) / len(figures[state])
print(f"{'  ratio on / off (means)':<34}{mean('on', 0) / mean('off', 0):>9.2f}{mean('on', 1) / mean('off', 1):>9.2f}")
for log in sorted(glob.glob(f"{out}/client-*-live-on-*.log")):
    print("  client:", open(log).read().strip())
PY
  echo
  "$bin/exo-recording-benchmark" "$out/lockstep/run.mcap"
fi
