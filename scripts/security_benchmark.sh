#!/usr/bin/env bash
# What DDS Security costs the loop (docs/security.md, "Cost"): 1 kHz real-time runs of the nominal
# load, each secure (--security, a keystore made here) and not, in the same invocation and
# alternating (insecure, secure, insecure, ...), over
#   shm   one host, --transport shm on every process (insecure: data-sharing, as the profiles
#         allow; secure: Fast DDS turns data-sharing off for protected topics, so the encrypted
#         samples go through the shared-memory transport)
#   udp   (with --veth: root and ip) --transport udp, the plant in one network namespace and the
#         observer, controller and monitor in another, on a bridge (MTU 1500)
# Per run: the loop round trip p50/p99 and the plant's deadline misses (summary.json), and the
# discovery time: from starting the four processes to the plant's "running" line (every peer
# matched; with security, authenticated). Printed per configuration as medians, secure / insecure
# ratios, and one JSON line.
# Usage: scripts/security_benchmark.sh [--duration S] [--repeat N] [--veth]   (builds first; ~1 min per 4 runs)
set -euo pipefail
cd "$(dirname "$0")/.."
rt_flags=(--fifo-priority 80 --cpus 0 --lock-memory)
monitor_flags=(--cpus 1)
duration=10
repeat=2
veth=0
while [ $# -gt 0 ]; do
  case "$1" in
    --duration) duration=$2; shift 2 ;;
    --repeat) repeat=$2; shift 2 ;;
    --veth) veth=1; shift ;;
    *) echo "usage: $0 [--duration S] [--repeat N] [--veth]" >&2; exit 2 ;;
  esac
done
if [ "$veth" -eq 1 ]; then
  [ "$(id -u)" -eq 0 ] || { echo "$0: --veth makes network namespaces: it needs root" >&2; exit 2; }
  command -v ip > /dev/null || { echo "$0: --veth needs ip (iproute2)" >&2; exit 2; }
fi
scripts/setup.sh > /dev/null
bin=${EXO_BUILD_DIR:-build/release}/bin
out=$(mktemp -d)
on_exit() {
  kill $(jobs -p) 2>/dev/null || true
  ! declare -F netns_teardown > /dev/null || netns_teardown
  rm -rf "$out"
}
trap on_exit EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
domain=$((100 + $$ % 50))
"$bin/exo-security" create "$out/keys" > /dev/null
printf 'name: security-bench\ndescription: nominal load, benchmark length\nduration_s: %s\nsample_rate_hz: 1000\nplant:\n  substeps: 10\n  step_load: {enabled: true, start_s: 7.0, torque_Nm: [3.0, 2.0]}\nmetrics:\n  windows:\n    - {name: all, start_s: 0.0, end_s: %s}\n' \
  "$duration" "$duration" > "$out/bench.yaml"

plant_in=()
peers_in=()
# run NAME TRANSPORT SECURE: one run; its summary in $out/NAME, its discovery seconds in $out/NAME.discovery.
run() {
  local name=$1 args=("$out/bench.yaml" --domain "$domain" --mode realtime --transport "$2") t0 t1
  [ "$3" -eq 1 ] && args+=(--security "$out/keys")
  domain=$((domain + 1))  # a fresh domain: no participant of the previous run is still in discovery
  t0=$(date +%s.%N)
  "${peers_in[@]}" "$bin/exo-observer" "${args[@]}" "${rt_flags[@]}" > "$out/$name-observer.log" 2>&1 &
  "${peers_in[@]}" "$bin/exo-controller" "${args[@]}" "${rt_flags[@]}" > "$out/$name-controller.log" 2>&1 &
  "${peers_in[@]}" "$bin/exo-monitor" "${args[@]}" "${monitor_flags[@]}" -o "$out/$name" > "$out/$name-monitor.log" 2>&1 &
  "${plant_in[@]}" "$bin/exo-plant" "${args[@]}" "${rt_flags[@]}" > "$out/$name-plant.log" 2>&1 &
  local plant=$!
  until grep -q "exo-plant: running" "$out/$name-plant.log" 2> /dev/null; do
    kill -0 "$plant" 2> /dev/null || { cat "$out/$name"-*.log >&2; echo "$0: $name: the plant ended before running" >&2; exit 1; }
    sleep 0.005
  done
  t1=$(date +%s.%N)
  python3 -c "import sys; print(float(sys.argv[2]) - float(sys.argv[1]))" "$t0" "$t1" > "$out/$name.discovery"
  local rc=0
  wait || rc=$?
  [ "$rc" -eq 0 ] && [ -s "$out/$name/summary.json" ] || { tail -n 3 "$out/$name"-*.log >&2; echo "$0: $name failed" >&2; exit 1; }
}

configurations=(shm)
echo "exo security benchmark: 1 kHz, $duration s per run, $repeat pair(s) per configuration, plant/observer/controller SCHED_FIFO 80 on CPU 0"
for ((i = 1; i <= repeat; ++i)); do
  run "shm-insecure-$i" shm 0
  run "shm-secure-$i" shm 1
done
if [ "$veth" -eq 1 ]; then
  WORK=$out
  source tests/integration/multihost/netns_lib.sh
  trap on_exit EXIT
  TAG="exosb$$"
  MTU=1500
  make_hosts p o
  plant_in=(ip netns exec "$TAG-p")
  peers_in=(ip netns exec "$TAG-o")
  configurations+=(udp)
  for ((i = 1; i <= repeat; ++i)); do
    run "udp-insecure-$i" udp 0
    run "udp-secure-$i" udp 1
  done
fi

python3 - "$out" "$repeat" "${configurations[@]}" <<'PY'
import json, statistics, sys
out, repeat, configurations = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
def figures(name):
    s = json.load(open(f"{out}/{name}/summary.json"))
    loop = s["latency"]["loop_round_trip"]
    return {"p50_us": loop["p50_us"], "p99_us": loop["p99_us"], "miss_percent": s["plant"]["deadline_miss_percent"],
            "discovery_s": float(open(f"{out}/{name}.discovery").read())}
where = {"shm": "one host, --transport shm", "udp": "veth, --transport udp, plant apart"}
result = {"benchmark": "exo_security"}
print(f"\n{'(medians of ' + str(repeat) + ' runs)':<44}{'p50 µs':>9}{'p99 µs':>9}{'missed':>9}{'discovery s':>13}")
for c in configurations:
    rows = {}
    for kind in ("insecure", "secure"):
        runs = [figures(f"{c}-{kind}-{i}") for i in range(1, repeat + 1)]
        rows[kind] = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
        r = rows[kind]
        print(f"{where[c] + ', ' + kind:<44}{r['p50_us']:>9.1f}{r['p99_us']:>9.1f}{r['miss_percent']:>8.2f}%{r['discovery_s']:>13.2f}")
        result.update({f"{c}_{kind}_{k}": v for k, v in r.items()})
    i, s = rows["insecure"], rows["secure"]
    miss = f"{s['miss_percent'] / i['miss_percent']:>8.2f}x" if i["miss_percent"] > 0 else f"{s['miss_percent']:>6.2f}% vs 0"
    print(f"{'  ratio secure / insecure':<44}{s['p50_us'] / i['p50_us']:>9.2f}{s['p99_us'] / i['p99_us']:>9.2f}{miss:>9}"
          f"{s['discovery_s'] / i['discovery_s']:>13.2f}")
print(json.dumps(result))
PY
