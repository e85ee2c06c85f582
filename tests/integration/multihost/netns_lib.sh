# Network namespaces on a bridge, for the multi-host tests (sourced after
# tests/integration/distributed/lib.sh, not run). make_hosts X...: one namespace "$TAG-X" per
# name, each with a veth pair whose far end is a port of the bridge ("${TAG}pX": the switch side
# of X's cable), the addresses in ADDRESS[X] ($SUBNET.N), multicast routed to the veth (Fast DDS
# discovery). Everything it made is removed by netns_teardown (on EXIT: netns_cleanup).
# Expects root and ip (the caller skips without them).

TAG="exonf$$"                       # <= 12 characters: interface names stay within 15
SUBNET="10.214.$(($$ % 250))"       # a /24 of its own per test run
MTU=${EXO_MULTIHOST_MTU:-1500}      # an ordinary Ethernet MTU, as multihost_test.sh explains
NAMESPACES=()
BRIDGE=""
declare -A ADDRESS=()

in_ns() {
  local x=$1
  shift
  ip netns exec "$TAG-$x" "$@"
}

# Every process of the namespaces (they share this pid namespace).
netns_pids() {
  local ns
  for ns in ${NAMESPACES[@]+"${NAMESPACES[@]}"}; do ip netns pids "$ns" 2> /dev/null || true; done
}

netns_teardown() {
  local pid ns
  for pid in $(netns_pids); do kill -KILL "$pid" 2> /dev/null || true; done
  for ns in ${NAMESPACES[@]+"${NAMESPACES[@]}"}; do ip netns del "$ns" 2> /dev/null || true; done
  NAMESPACES=()
  [ -z "$BRIDGE" ] || ip link del "$BRIDGE" 2> /dev/null || true
  BRIDGE=""
}
netns_cleanup() {
  local rc=$?
  netns_teardown
  (exit $rc)
  cleanup  # lib.sh: this test's processes and /dev/shm files, the work folder (kept on failure)
}
trap netns_cleanup EXIT

# make_hosts X...: the namespaces and the bridge; exits 77 where they cannot be made.
make_hosts() {
  local x ns n=1
  BRIDGE="${TAG}br"
  ip link add "$BRIDGE" type bridge 2> "$WORK/ip.log" || { echo "SKIP: cannot create a bridge: $(cat "$WORK/ip.log")"; exit 77; }
  ip link set "$BRIDGE" up
  for x in "$@"; do
    ns="$TAG-$x"
    ADDRESS[$x]="$SUBNET.$n"
    n=$((n + 1))
    ip netns add "$ns" 2> "$WORK/ip.log" || { echo "SKIP: cannot create a network namespace: $(cat "$WORK/ip.log")"; exit 77; }
    NAMESPACES+=("$ns")
    ip link add "$TAG$x" type veth peer name "${TAG}p$x"
    ip link set "$TAG$x" mtu "$MTU"
    ip link set "${TAG}p$x" mtu "$MTU"
    ip link set "$TAG$x" netns "$ns"
    ip link set "${TAG}p$x" master "$BRIDGE" up
    ip -n "$ns" link set lo up
    ip -n "$ns" addr add "${ADDRESS[$x]}/24" dev "$TAG$x"
    ip -n "$ns" link set "$TAG$x" up multicast on
    ip -n "$ns" route add 224.0.0.0/4 dev "$TAG$x"
  done
}
