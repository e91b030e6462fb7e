#!/bin/sh
# Discovery without multicast (dds/discovery_server.h, docs/multi_host.md): three hosts
# as network namespaces, S (the discovery server), A (a publishing graph) and B
# (subscribers), each on its own subnet behind a router namespace R that forwards
# unicast only (Linux routes no multicast without a multicast routing daemon), and
# every host's interface with `multicast off`. Checks, per server implementation:
#   control: multicast (SIMPLE) discovery alone finds nothing: a graph in A publishing
#            without `discovery:` and `vtpipe echo` in B without --discovery-server
#            get no sample;
#   (a)      a graph in A with `discovery: {server: S}` and `vtpipe echo
#            --discovery-server S` in B exchange samples through the server only, and
#            `vtpipe topics --discovery-server S` in B lists the topic and its writer;
#   (b)      the server stopped: samples keep flowing to the running echo, and a
#            subscriber started while it is down finds nothing; the server restarted:
#            the running echo still receives, and a new Subscriber<M> client
#            (discovery_subscriber) is matched and receives.
# Runs with `vtpipe discovery-server` stopped gracefully (SIGINT), with `vtpipe
# discovery-server --backup` killed (SIGKILL, a crash: a plain server restarted after a
# crash is not used for newcomers, docs/multi_host.md) and, when installed, Debian's
# `fast-discovery-server` (fastdds-tools) stopped with SIGINT.
#
#   discovery_server_netns_test.sh VTPIPE DISCOVERY_SUBSCRIBER
#
# Exit 77 (ctest SKIP_RETURN_CODE) when not root, without `ip`, or when namespaces or
# veth pairs cannot be made. Everything made is removed by the EXIT trap.
set -u
VTPIPE=${1:?usage: discovery_server_netns_test.sh VTPIPE DISCOVERY_SUBSCRIBER}
DSUB=${2:?usage: discovery_server_netns_test.sh VTPIPE DISCOVERY_SUBSCRIBER}
abs() { (cd "$(dirname "$1")" && echo "$(pwd)/$(basename "$1")"); }
VTPIPE=$(abs "$VTPIPE") DSUB=$(abs "$DSUB")

skip() { echo "SKIP: $*"; exit 77; }
[ "$(id -u)" = 0 ] || skip "needs root to create network namespaces"
command -v ip >/dev/null 2>&1 || skip "needs the 'ip' tool (iproute2)"

id=$$
tag=$(printf '%x' "$id")
NET="10.$(( (id >> 8) & 255 )).$(( id & 255 ))"
DOMAIN=$(( id % 200 + 10 ))
PORT=11811
WORK=$(mktemp -d "${TMPDIR:-/tmp}/vtp_dsnetns.XXXXXX")
NS_R="vtp_dr_$tag"
PIDS=""

cleanup() {
  for p in $PIDS; do kill "$p" 2>/dev/null; done
  for h in S A B; do ip netns del "vtp_d${h}_$tag" 2>/dev/null; done
  ip netns del "$NS_R" 2>/dev/null
  rm -rf "$WORK"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

fail() { echo "FAIL: $*"; for f in "$WORK"/*.err; do [ -s "$f" ] && { echo "--- $f"; tail -5 "$f"; }; done; exit 1; }

ip netns add "$NS_R" 2>"$WORK/err" || skip "cannot create a network namespace: $(cat "$WORK/err")"
ip -n "$NS_R" link set lo up || exit 1
ip netns exec "$NS_R" sysctl -q -w net.ipv4.ip_forward=1 || exit 1
# Host h gets NET.(4i+1)/30, the router NET.(4i+2)/30.
i=0
for h in S A B; do
  ns="vtp_d${h}_$tag"
  ip netns add "$ns" || exit 1
  ip link add "vtpd$h$tag" type veth peer name "vtpr$h$tag" 2>"$WORK/err" ||
    skip "cannot create a veth pair: $(cat "$WORK/err")"
  ip link set "vtpd$h$tag" netns "$ns" && ip link set "vtpr$h$tag" netns "$NS_R" || exit 1
  host="$NET.$((4 * i + 1))" router="$NET.$((4 * i + 2))"
  ip -n "$ns" addr add "$host/30" dev "vtpd$h$tag" && ip -n "$ns" link set lo up &&
    ip -n "$ns" link set "vtpd$h$tag" multicast off && ip -n "$ns" link set "vtpd$h$tag" up &&
    ip -n "$ns" route add default via "$router" &&
    ip -n "$NS_R" addr add "$router/30" dev "vtpr$h$tag" &&
    ip -n "$NS_R" link set "vtpr$h$tag" multicast off && ip -n "$NS_R" link set "vtpr$h$tag" up ||
    exit 1
  eval "NS_$h=$ns ADDR_$h=$host"
  i=$((i + 1))
done
SERVER="$ADDR_S:$PORT"
echo "hosts S $ADDR_S, A $ADDR_A, B $ADDR_B behind router $NS_R (no multicast), domain $DOMAIN"

# The publishing half in A: TactileSim -> calibration -> contacts -> DdsPublish over UDP.
graph() {  # graph TOPIC DISCOVERY_LINE
  cat <<YAML
name: ds_netns_publisher
clock: realtime
stages:
  array:
    kind: TactileSim
    params: {rows: 16, cols: 16, pitch_m: 0.005, rate_hz: 200, seed: 1, indenter: sphere,
             peak_force_n: 1.2, motion: stick_slip, ramp_s: 0.2, onset_s: 0.5}
  calib: {kind: TaxelCalibration, params: {gain_pa_per_count: 10, tare_frames: 10}}
  contacts: {kind: ContactFeatures, params: {threshold_pa: 150, noise_frames: 20}}
connections:
  - {from: array.frames, to: calib.raw, capacity: 64, overflow: block}
  - {from: calib.frames, to: contacts.frames, capacity: 64, overflow: block}
publish:
  - {from: contacts.contacts, topic: $1, type: ContactSet, qos: sensor, transport: udp,
     domain: $DOMAIN}
$2
YAML
}

lines() { [ -f "$1" ] && wc -l <"$1" || echo 0; }
wait_lines() {  # wait_lines FILE N SECONDS: until FILE has N lines
  t=0
  while [ "$(lines "$1")" -lt "$2" ] && [ "$t" -lt $(($3 * 10)) ]; do sleep 0.1; t=$((t + 1)); done
  [ "$(lines "$1")" -ge "$2" ]
}

start_server() {  # start_server KIND LABEL: KIND vtpipe | backup | fast
  if [ "$1" = vtpipe ]; then
    ip netns exec "$NS_S" "$VTPIPE" discovery-server --listen "$SERVER" --domain "$DOMAIN" \
      >>"$WORK/server_$2.err" 2>&1 &
  elif [ "$1" = backup ]; then  # its database files go to the working folder
    (cd "$WORK" && exec ip netns exec "$NS_S" "$VTPIPE" discovery-server --listen "$SERVER" \
      --domain "$DOMAIN" --backup >>"$WORK/server_$2.err" 2>&1) &
  else
    ip netns exec "$NS_S" fast-discovery-server -i 0 -l "$ADDR_S" -p "$PORT" \
      >>"$WORK/server_$2.err" 2>&1 &
  fi
  SERVER_PID=$!
  PIDS="$PIDS $SERVER_PID"
  sleep 1
  kill -0 "$SERVER_PID" 2>/dev/null || fail "$1 discovery server did not start"
}
# Gracefully (SIGINT), except the backup server, which is killed (SIGKILL: a crash).
stop_server() {
  if [ "$kind" = backup ]; then kill -KILL "$SERVER_PID"; else kill -INT "$SERVER_PID"; fi 2>/dev/null
  wait "$SERVER_PID" 2>/dev/null
}

# --- control: multicast discovery alone, no server ---
graph vtp/ds/control "" >"$WORK/control.yaml"
ip netns exec "$NS_A" env VTP_DDS_PEERS= "$VTPIPE" run "$WORK/control.yaml" --duration 12 \
  --refresh 100 >/dev/null 2>"$WORK/control_pub.err" &
PUB=$!
PIDS="$PIDS $PUB"
ip netns exec "$NS_B" env VTP_DDS_PEERS= timeout 10 "$VTPIPE" echo vtp/ds/control \
  --type ContactSet --transport udp --domain "$DOMAIN" >"$WORK/control.out" 2>"$WORK/control_echo.err"
kill "$PUB" 2>/dev/null; wait "$PUB" 2>/dev/null
[ "$(lines "$WORK/control.out")" = 0 ] ||
  fail "control: multicast discovery crossed the router ($(lines "$WORK/control.out") samples)"
echo "PASS (control): without a server, B got no sample from A in 10 s (multicast cannot cross)"

run_with() {  # run_with KIND
  kind=$1
  topic="vtp/ds/$kind"
  graph "$topic" "discovery: {server: \"$SERVER\"}" >"$WORK/pub_$kind.yaml"
  start_server "$kind" "$kind"
  t0=$(date +%s.%N)
  ip netns exec "$NS_A" "$VTPIPE" run "$WORK/pub_$kind.yaml" --duration 60 --refresh 100 \
    >/dev/null 2>"$WORK/pub_$kind.err" &
  PUB=$!
  PIDS="$PIDS $PUB"
  ip netns exec "$NS_B" "$VTPIPE" echo "$topic" --discovery-server "$SERVER" --transport udp \
    --domain "$DOMAIN" --wait 20 >"$WORK/echo_$kind.out" 2>"$WORK/echo_$kind.err" &
  ECHO=$!
  PIDS="$PIDS $ECHO"
  # (a) through the server only.
  wait_lines "$WORK/echo_$kind.out" 100 25 || fail "($kind a) vtpipe echo in B got $(lines "$WORK/echo_$kind.out") samples through the server"
  t1=$(date +%s.%N)
  grep -q contacts "$WORK/echo_$kind.out" || fail "($kind a) the samples are not ContactSets"
  ip netns exec "$NS_B" "$VTPIPE" topics --discovery-server "$SERVER" --transport udp \
    --domain "$DOMAIN" --wait 3 >"$WORK/topics_$kind.out" 2>"$WORK/topics_$kind.err"
  grep -q "^$topic  *vtp::ContactSet  *1 " "$WORK/topics_$kind.out" ||
    fail "($kind a) vtpipe topics in B does not list $topic with its writer: $(cat "$WORK/topics_$kind.out")"
  echo "PASS ($kind a): A and B matched through the server; 100 samples in B after $(awk "BEGIN {printf \"%.2f\", $t1 - $t0}") s"
  # (b) the server down: existing matches keep flowing, a newcomer finds nothing.
  stop_server
  before=$(lines "$WORK/echo_$kind.out")
  ip netns exec "$NS_B" "$DSUB" "$topic" 10 "$DOMAIN" "$SERVER" 6 >"$WORK/newcomer_down_$kind.out" 2>&1 &&
    fail "($kind b) a subscriber started with the server down was matched: $(cat "$WORK/newcomer_down_$kind.out")"
  after=$(lines "$WORK/echo_$kind.out")
  [ $((after - before)) -ge 200 ] ||
    fail "($kind b) with the server down the running echo got only $((after - before)) samples in 6 s"
  echo "PASS ($kind b): server down 6 s: the running echo got $((after - before)) samples; $(cat "$WORK/newcomer_down_$kind.out")"
  # The server back: the running echo keeps receiving, a newcomer is matched.
  start_server "$kind" "${kind}_restarted"
  before=$(lines "$WORK/echo_$kind.out")
  ip netns exec "$NS_B" "$DSUB" "$topic" 50 "$DOMAIN" "$SERVER" 25 >"$WORK/newcomer_$kind.out" 2>&1 ||
    fail "($kind b) a subscriber started after the restart was not matched: $(cat "$WORK/newcomer_$kind.out")"
  after=$(lines "$WORK/echo_$kind.out")
  [ $((after - before)) -gt 0 ] || fail "($kind b) the running echo stopped receiving after the restart"
  echo "PASS ($kind b): server restarted: $(cat "$WORK/newcomer_$kind.out"); the running echo got $((after - before)) more"
  kill "$ECHO" "$PUB" 2>/dev/null; wait "$ECHO" "$PUB" 2>/dev/null
  stop_server
}

run_with vtpipe
run_with backup
if command -v fast-discovery-server >/dev/null 2>&1; then
  run_with fast
else
  echo "NOTE: fast-discovery-server (Debian fastdds-tools) not installed; only vtpipe's server tested"
fi
echo "PASS: discovery through a server, without multicast"
