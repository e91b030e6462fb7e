#!/bin/sh
# Two hosts on one machine: two network namespaces joined by a veth pair (10.x.y.1 and
# 10.x.y.2, names unique per run), a DDS publisher in one and a subscriber in the other,
# talking UDP only. Asserts that every sample crossed and that the traffic went over the
# veth pair (its packet counters). Runs twice: on one link with multicast discovery,
# then on two subnets joined by a router namespace, where multicast cannot cross and
# discovery goes through unicast initial peers ($VTP_DDS_PEERS, dds/README.md).
#
#   netns_test.sh NETNS_PEER [NETNS_GRAPH]
#
# With NETNS_GRAPH (tests/dds/netns_graph.cpp) a middle run has the sensor half of a
# graph (TactileSim -> TaxelCalibration -> ContactFeatures -> DdsPublish, UDP) in A and
# a vtp.v1.ContactSet subscriber in B.
#
# Exit 77 (ctest SKIP_RETURN_CODE) when not root, without `ip`, or when namespaces or
# veth pairs cannot be made (e.g. a container without CAP_NET_ADMIN / CAP_SYS_ADMIN).
# Everything made is removed by the EXIT trap, whatever happens.
set -u
PEER=${1:?usage: netns_test.sh NETNS_PEER [NETNS_GRAPH]}
GRAPH_RUNNER=${2:-}

skip() { echo "SKIP: $*"; exit 77; }
[ "$(id -u)" = 0 ] || skip "needs root to create network namespaces"
command -v ip >/dev/null 2>&1 || skip "needs the 'ip' tool (iproute2)"

id=$$
tag=$(printf '%x' "$id")
NS_A="vtp_a_$tag"
NS_B="vtp_b_$tag"
VETH_A="vtpa$tag"   # interface names are at most 15 characters
VETH_B="vtpb$tag"
NS_R="vtp_r_$tag"      # router namespace of the second run
VETH_AR="vtpar$tag"
VETH_RA="vtpra$tag"
VETH_BR="vtpbr$tag"
VETH_RB="vtprb$tag"
NET="10.$(( (id >> 8) & 255 )).$(( id & 255 ))"
ADDR_A="$NET.1"
ADDR_B="$NET.2"
DOMAIN=$(( id % 200 + 10 ))
WORK=$(mktemp -d "${TMPDIR:-/tmp}/vtp_netns.XXXXXX")

cleanup() {
  [ -n "${SUB_PID:-}" ] && kill "$SUB_PID" 2>/dev/null
  ip netns del "$NS_A" 2>/dev/null
  ip netns del "$NS_B" 2>/dev/null   # deleting a namespace removes its veth ends
  ip netns del "$NS_R" 2>/dev/null
  for veth in "$VETH_A" "$VETH_AR" "$VETH_BR"; do ip link del "$veth" 2>/dev/null; done
  rm -rf "$WORK"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

ip netns add "$NS_A" 2>"$WORK/err" || skip "cannot create a network namespace: $(cat "$WORK/err")"
ip netns add "$NS_B" 2>"$WORK/err" || skip "cannot create a network namespace: $(cat "$WORK/err")"
ip link add "$VETH_A" type veth peer name "$VETH_B" 2>"$WORK/err" ||
  skip "cannot create a veth pair: $(cat "$WORK/err")"
ip link set "$VETH_A" netns "$NS_A" && ip link set "$VETH_B" netns "$NS_B" || exit 1
for side in A B; do
  eval ns=\$NS_$side veth=\$VETH_$side addr=\$ADDR_$side
  ip -n "$ns" addr add "$addr/24" dev "$veth" || exit 1
  ip -n "$ns" link set lo up || exit 1
  ip -n "$ns" link set "$veth" up || exit 1
done
echo "namespaces $NS_A ($ADDR_A) and $NS_B ($ADDR_B), veth $VETH_A-$VETH_B, domain $DOMAIN"

rx_packets() { ip netns exec "$NS_B" cat "/sys/class/net/$VETH_B/statistics/rx_packets"; }

# run_pair LABEL SUB_MODE TOPIC COUNT PUB_CMD... : netns_peer SUB_MODE in B, PUB_CMD in A.
run_pair() {
  label=$1 sub_mode=$2 topic=$3 count=$4
  shift 4
  before=$(rx_packets)
  ip netns exec "$NS_B" env $PEER_ENV_B "$PEER" "$sub_mode" "$topic" "$count" "$DOMAIN" \
    >"$WORK/sub.out" 2>&1 &
  SUB_PID=$!
  ip netns exec "$NS_A" env $PEER_ENV_A "$@" >"$WORK/pub.out" 2>&1
  pub_rc=$?
  wait "$SUB_PID"
  sub_rc=$?
  SUB_PID=
  after=$(rx_packets)
  cat "$WORK/pub.out" "$WORK/sub.out"
  echo "$label: $VETH_B received $((after - before)) packets"
  if [ "$pub_rc" != 0 ] || [ "$sub_rc" != 0 ]; then
    echo "FAIL ($label): publisher exit $pub_rc, subscriber exit $sub_rc"
    exit 1
  fi
  # COUNT samples, plus discovery: at least COUNT packets must have crossed.
  if [ $((after - before)) -lt "$count" ]; then
    echo "FAIL ($label): the samples did not cross the veth pair"
    exit 1
  fi
  echo "PASS ($label)"
}

# 1. Multicast discovery: a multicast route on each veth.
ip -n "$NS_A" route add 224.0.0.0/4 dev "$VETH_A" || exit 1
ip -n "$NS_B" route add 224.0.0.0/4 dev "$VETH_B" || exit 1
PEER_ENV_A="VTP_DDS_PEERS=" PEER_ENV_B="VTP_DDS_PEERS="
run_pair multicast sub vtp/netns/multicast 50 "$PEER" pub vtp/netns/multicast 50 "$DOMAIN"

# 1b. The sensor half of a graph publishing ContactSet with DdsPublish over UDP.
if [ -n "$GRAPH_RUNNER" ]; then
  cat >"$WORK/sensor_half.yaml" <<YAML
name: netns_sensor_half
clock: realtime
stages:
  left_array:
    kind: TactileSim
    params: {rows: 16, cols: 16, pitch_m: 0.005, rate_hz: 500, seed: 1,
             indenter: sphere, peak_force_n: 1.2, motion: stick_slip, ramp_s: 0.2, onset_s: 5}
  left_calib:
    kind: TaxelCalibration
    params: {gain_pa_per_count: 10, tare_frames: 10, drift_tau_s: 30}
  left_contacts:
    kind: ContactFeatures
    params: {threshold_pa: 150, noise_frames: 20}
  contacts_out:
    kind: DdsPublish
    params: {topic: vtp/netns/contacts, type: ContactSet, qos: sensor, depth: 16,
             transport: udp, domain_id: $DOMAIN}
connections:
  - {from: left_array.frames, to: left_calib.raw, capacity: 64, overflow: drop_oldest}
  - {from: left_calib.frames, to: left_contacts.frames, capacity: 64, overflow: block}
  - {from: left_contacts.contacts, to: contacts_out.in, capacity: 64, overflow: block}
YAML
  # 8 s: a participant announcement lost under load is repeated only after 3 s.
  run_pair graph contacts vtp/netns/contacts 200 "$GRAPH_RUNNER" "$WORK/sensor_half.yaml" 8
fi

# 2. Different subnets behind a router namespace R (no multicast routing), the direct
#    link removed: multicast discovery cannot cross, so the peers find each other only
#    through unicast initial peers ($VTP_DDS_PEERS).
ip -n "$NS_A" link del "$VETH_A" || exit 1
ip netns add "$NS_R" || exit 1
ip link add "$VETH_AR" type veth peer name "$VETH_RA" || exit 1
ip link add "$VETH_BR" type veth peer name "$VETH_RB" || exit 1
ip link set "$VETH_AR" netns "$NS_A" && ip link set "$VETH_RA" netns "$NS_R" &&
  ip link set "$VETH_BR" netns "$NS_B" && ip link set "$VETH_RB" netns "$NS_R" || exit 1
ip -n "$NS_A" addr add "$NET.65/30" dev "$VETH_AR" && ip -n "$NS_A" link set "$VETH_AR" up &&
  ip -n "$NS_R" addr add "$NET.66/30" dev "$VETH_RA" && ip -n "$NS_R" link set "$VETH_RA" up &&
  ip -n "$NS_R" addr add "$NET.69/30" dev "$VETH_RB" && ip -n "$NS_R" link set "$VETH_RB" up &&
  ip -n "$NS_B" addr add "$NET.70/30" dev "$VETH_BR" && ip -n "$NS_B" link set "$VETH_BR" up &&
  ip -n "$NS_R" link set lo up &&
  ip netns exec "$NS_R" sysctl -q -w net.ipv4.ip_forward=1 &&
  ip -n "$NS_A" route add "$NET.68/30" via "$NET.66" &&
  ip -n "$NS_B" route add "$NET.64/30" via "$NET.69" || exit 1
VETH_B=$VETH_BR  # count packets on B's link to the router
PEER_ENV_A="VTP_DDS_PEERS=$NET.70" PEER_ENV_B="VTP_DDS_PEERS=$NET.65"
run_pair unicast sub vtp/netns/unicast 50 "$PEER" pub vtp/netns/unicast 50 "$DOMAIN"
echo "PASS: samples crossed between network namespaces over UDP DDS"
