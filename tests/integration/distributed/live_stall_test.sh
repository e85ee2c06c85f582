#!/usr/bin/env bash
# A stalled live-view client cannot touch the run. Two real-time runs of 14 s in one test, both
# with exo-monitor --live: one without clients, one where a client connects, subscribes to every
# channel and then never reads, for 10 s. The second run's loop round trip (p50, p99) and deadline
# misses must stay within the run-to-run spread of the first, the monitor must log every sample,
# and its live server must show it met the stall (backpressure drops or the stalled client
# disconnected). The control processes run at SCHED_FIFO 80, as in realtime_test.sh.
# Usage: live_stall_test.sh <bin-dir> <source-dir> <domain-offset>
BIN=$1 SRC=$2
source "$(dirname "$0")/lib.sh"
source "$SRC/tests/live/live_lib.sh"
claim_domain "$3"
scenario="$HERE/nominal-14s.yaml"
use_fifo 80
MONITOR_OPTS=(--live 127.0.0.1:0)

# run TAG [stall]: one run; with `stall` the stalled client runs through 10 s of it.
run() {
  local tag=$1 port
  start_set "$tag" "$scenario" "$d" realtime 0 monitor
  port=$(live_port "$WORK/$tag-monitor.log")
  start_set "$tag" "$scenario" "$d" realtime 0 controller observer plant
  wait_for_line "$WORK/$tag-plant.log" "exo-plant: running" 20
  if [ "${2:-}" = stall ]; then
    python3 - "$port" > "$WORK/$tag-stalled-client.log" 2>&1 <<'PY' || fail "the stalled client could not connect"
import base64, json, os, socket, struct, sys, time
port = int(sys.argv[1])
s = socket.socket()
s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)  # before connect: a small window, so the stall shows fast
s.connect(("127.0.0.1", port))
key = base64.b64encode(os.urandom(16)).decode()
s.sendall((f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
           f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n").encode())
# Every channel the monitor advertises (ids 0..19), subscribed blind: this client reads nothing.
payload = json.dumps({"op": "subscribe", "subscriptions": [{"id": i, "channelId": i} for i in range(20)]}).encode()
mask = os.urandom(4)
header = bytes([0x81, 0x80 | 126]) + struct.pack(">H", len(payload)) + mask
s.sendall(header + bytes(b ^ mask[i % 4] for i, b in enumerate(payload)))
print("subscribed; not reading for 10 s", flush=True)
time.sleep(10)
s.close()
print("closed", flush=True)
PY
  fi
  wait_set "$tag" 60 0
}

run base
run stall stall
grep -h "live view:" "$WORK/stall-monitor.log"
python3 - "$WORK/base-run/summary.json" "$WORK/stall-run/summary.json" "$WORK/stall-monitor.log" <<'PY' || fail "the stalled client changed the run"
import json, re, sys
base, stall = (json.load(open(p)) for p in sys.argv[1:3])
line = [l for l in open(sys.argv[3]) if "live view:" in l][-1]
def loop(s):
    l = s["latency"]["loop_round_trip"]
    return l["p50_us"], l["p99_us"], s["plant"]["deadline_misses"]
(b50, b99, bm), (s50, s99, sm) = loop(base), loop(stall)
n = stall["expected_samples"]
print(f"without a client: loop p50 {b50:.1f} µs, p99 {b99:.1f} µs, misses {bm}")
print(f"stalled client:   loop p50 {s50:.1f} µs, p99 {s99:.1f} µs, misses {sm}; logged {stall['samples']} of {n}, lost {stall['monitor']['lost_samples']}")
# The spread of two plain runs on this 2-vCPU VM (realtime_test.sh, docs): p50 within 25 %, p99
# within a factor 1.5 (+100 µs at this scale), misses within 0.2 % of the samples.
assert stall["samples"] == n and stall["monitor"]["lost_samples"] == 0, "the monitor did not log every sample"
assert s50 <= 1.25 * b50 + 20, f"p50 {s50:.1f} µs against {b50:.1f} µs without a client"
assert s99 <= 1.5 * b99 + 100, f"p99 {s99:.1f} µs against {b99:.1f} µs without a client"
assert sm <= bm + max(10, 0.002 * n), f"misses {sm} against {bm} without a client"
backpressure = int(re.search(r"(\d+) to backpressure", line).group(1))
stalled = int(re.search(r"(\d+) stalled client\(s\) disconnected", line).group(1))
assert backpressure > 0 or stalled > 0, f"the server never met the stall: {line.strip()}"
print(f"the server met the stall: {backpressure} messages dropped to backpressure, {stalled} stalled client(s) disconnected")
PY
echo "stalled live client for 10 s of a real-time run: loop and misses within the plain run's spread, every sample logged"
