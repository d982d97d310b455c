#!/usr/bin/env bash
# Multi-host deployment between two network namespaces joined by a veth pair, as a robot PC
# (10.77.0.1) and a planning server (10.77.0.2) would be: each side names its own address and
# its peer in a transport file; shared memory is off so that only the network can carry data.
# Runs inside tests/support/netns-run (which gives the private /dev/shm and mount namespace).
# Usage: multi_host_test.sh <felis_example_talker> <felis>
set -euo pipefail
talker=$1
felis=$2
work=$(mktemp -d)
robot=felis_robot_$$
server=felis_server_$$
cleanup() {
  [[ -n "${talker_pid:-}" ]] && kill -TERM "$talker_pid" 2>/dev/null && wait "$talker_pid" 2>/dev/null || true
  ip netns del "$robot" 2>/dev/null || true
  ip netns del "$server" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
mkdir -p /run/netns
mount -t tmpfs felis-netns /run/netns
ip netns add "$robot"
ip netns add "$server"
ip link add veth_robot type veth peer name veth_server
ip link set veth_robot netns "$robot"
ip link set veth_server netns "$server"
ip -n "$robot" addr add 10.77.0.1/24 dev veth_robot
ip -n "$server" addr add 10.77.0.2/24 dev veth_server
ip -n "$robot" link set lo up
ip -n "$server" link set lo up
ip -n "$robot" link set veth_robot up
ip -n "$server" link set veth_server up

cat > "$work/robot.yaml" <<YAML
shared_memory: false
udp_interfaces: [10.77.0.1]
peers: [10.77.0.2]
YAML
cat > "$work/server.yaml" <<YAML
shared_memory: false
udp_interfaces: [10.77.0.2]
peers: [10.77.0.1]
YAML
# The namespaces have veth interfaces: the participants must not insist on loopback only.
export -n FELIS_REQUIRE_NETNS
FELIS_TRANSPORT_CONFIG="$work/robot.yaml" ip netns exec "$robot" "$talker" --name robot_talker &
talker_pid=$!
out=$(FELIS_TRANSPORT_CONFIG="$work/server.yaml" ip netns exec "$server" \
      "$felis" topic echo /meso/behavior/walking_provision -n 3 --timeout 30 2>&1) || {
  echo "FAIL: no walking provision crossed the veth link"; echo "$out"; exit 1; }
n=$(grep -c "speed_stimulus: 0.5" <<<"$out" || true)
if [[ "$n" -ne 3 ]]; then
  echo "FAIL: expected 3 messages from the robot namespace, got $n"; echo "$out"; exit 1
fi
# And the default (loopback-only) profile in the server namespace must not see the robot.
if ip netns exec "$server" "$felis" topic echo /meso/behavior/walking_provision -n 1 --timeout 3 >/dev/null 2>&1; then
  echo "FAIL: a loopback-only participant received traffic from another host"; exit 1
fi
echo "PASS: 3 messages crossed from 10.77.0.1 to 10.77.0.2; loopback-only profile stayed isolated"
