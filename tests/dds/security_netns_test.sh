#!/bin/sh
# DDS Security end to end, with the real vtpipe binary and Fast DDS, in a private network
# namespace that has only `lo` (nothing else on the machine can see or disturb its
# traffic). The PKI comes from `vtpipe security init` (participants pub, sub, intruder;
# intruder's permissions allow only vtp/other/*). Every DDS process uses UDP, so all
# traffic crosses `lo`, where packet_capture records it.
#   a) a secure publisher (`vtpipe run`, the graph's security: section) and a secure
#      subscriber (`vtpipe echo --pki`) exchange samples, the marker in their frame_id;
#   b) an unauthenticated participant lists no topic (`vtpipe topics`) and reads nothing
#      (`vtpipe echo`), while a secure `vtpipe topics` lists the topic;
#   c) the intruder can neither read the topic (its reader is refused) nor write it (its
#      graph fails and the subscriber gets none of its samples), while it can write
#      vtp/other/x, which sub reads;
#   d) the capture of a)-c) holds no copy of the marker, while the capture of the same
#      publisher and subscriber without security does;
#   e) docs/security.md's "Two hosts, securely": a second namespace joined by a veth pair
#      is the station, each side gets only its files (the tar commands of the doc), the
#      robot's graph publishes and the station's `vtpipe echo --pki` reads it over the
#      veth pair.
#
#   security_netns_test.sh VTPIPE PACKET_CAPTURE SOURCE_DIR
#
# Exit 77 (ctest SKIP_RETURN_CODE) when not root or namespaces cannot be made; the EXIT
# trap removes the namespace and kills what runs in it.
set -u
VTPIPE=${1:?usage: security_netns_test.sh VTPIPE PACKET_CAPTURE SOURCE_DIR}
CAPTURE=${2:?usage: security_netns_test.sh VTPIPE PACKET_CAPTURE SOURCE_DIR}
SOURCE=${3:?usage: security_netns_test.sh VTPIPE PACKET_CAPTURE SOURCE_DIR}

skip() { echo "SKIP: $*"; exit 77; }
fail() { echo "FAIL: $*"; exit 1; }
[ "$(id -u)" = 0 ] || skip "needs root to create a network namespace"
command -v ip >/dev/null 2>&1 || skip "needs the 'ip' tool (iproute2)"
command -v openssl >/dev/null 2>&1 || fail "needs the openssl command (scripts/setup installs it)"

id=$$
NS="vtp_sec_$(printf '%x' "$id")"
NS_B="vtp_secb_$(printf '%x' "$id")"
VETH_A="vtpsa$(printf '%x' "$id")"
VETH_B="vtpsb$(printf '%x' "$id")"
NET="10.$(( (id >> 8) & 255 )).$(( id & 255 ))"
DOMAIN=$(( id % 100 + 120 ))          # the unsecured control run uses DOMAIN + 1
MARK="VTPSECMARK$id"
TOPIC="vtp/sec_test/$id/contacts"
WORK=$(mktemp -d "${TMPDIR:-/tmp}/vtp_sec.XXXXXX")

cleanup() {
  for pid in $(ip netns pids "$NS" 2>/dev/null); do kill -KILL "$pid" 2>/dev/null; done
  ip netns del "$NS" 2>/dev/null
  ip netns del "$NS_B" 2>/dev/null   # removes the veth pair too
  rm -rf "$WORK"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

ip netns add "$NS" 2>"$WORK/err" || skip "cannot create a network namespace: $(cat "$WORK/err")"
ip -n "$NS" link set lo up || fail "cannot bring lo up in $NS"
in_ns() { ip netns exec "$NS" env VTP_DDS_DOMAIN="$DOMAIN" "$@"; }
echo "namespace $NS (lo only), domain $DOMAIN, topic $TOPIC, marker $MARK"

# The PKI, and a graph per identity: publish_contacts.yaml plus the printed section.
"$VTPIPE" security init "$WORK/pki" --participants pub,sub,intruder,robot,station \
  --grant 'intruder=vtp/other/*' > "$WORK/sections.yaml" || fail "security init failed"
if "$VTPIPE" security init "$WORK/pki" --participants pub 2>"$WORK/err"; then
  fail "a second security init overwrote the PKI"
fi
grep -q "not overwriting" "$WORK/err" || fail "rerun refused without saying why: $(cat "$WORK/err")"
graph_of() {  # graph_of NAME: the publisher graph with NAME's security: section
  cp "$SOURCE/tests/install/publish_contacts.yaml" "$WORK/$1.yaml"
  awk -v who="# participant $1:" '$0 ~ who {keep = 1; next} /^$/ {keep = 0} keep' \
    "$WORK/sections.yaml" >> "$WORK/$1.yaml"
  grep -q "^security:" "$WORK/$1.yaml" || fail "no security: section printed for $1"
}
graph_of pub
graph_of intruder
# Background jobs are started here, not in a function called with &: $! is then the
# process itself (ip netns exec and env exec it), not a subshell that a kill would miss.
publish() {  # publish GRAPH TOPIC MARK LOG: a graph in the background, UDP only; sets JOB
  ip netns exec "$NS" env VTP_DDS_DOMAIN="$DOMAIN" "$VTPIPE" run "$1" --duration 60 \
    --set "contacts_out.topic=$2" --set "contacts_out.frame_id=$3" \
    --set contacts_out.transport=udp >"$4" 2>&1 &
  JOB=$!
}
capture() {  # capture FILE: packet_capture on lo in the background; sets JOB
  ip netns exec "$NS" "$CAPTURE" lo "$1" >"$1.out" 2>&1 &
  JOB=$!
  sleep 0.5
  grep -q capturing "$1.out" || fail "packet capture did not start: $(cat "$1.out")"
}
step() { echo "$(date +%T) $*"; }
echo_n() {  # echo_n SECONDS ARGS...: vtpipe echo for at most SECONDS (then SIGINT)
  seconds=$1
  shift
  in_ns timeout -s INT "$seconds" "$VTPIPE" echo --type ContactSet --transport udp "$@"
}
marks() { grep -c "frame_id: \"$1\"" "$2"; }

capture "$WORK/secure.cap"
CAPTURE_PID=$JOB

step "a) secure publisher"
# a) secure publisher -> secure subscriber.
publish "$WORK/pub.yaml" "$TOPIC" "$MARK" "$WORK/pub.log"
PUB_PID=$JOB
echo_n 60 "$TOPIC" --count 5 --pki "$WORK/pki" --participant sub >"$WORK/a.out" 2>"$WORK/a.err"
[ "$(marks "$MARK" "$WORK/a.out")" -eq 5 ] ||
  fail "a) the secure subscriber got $(marks "$MARK" "$WORK/a.out") of 5 samples: $(cat "$WORK/a.err")"
echo "a) ok: 5 samples over DDS Security"

step "b) unauthenticated"
# b) unauthenticated: no topic, no sample; authenticated: the topic.
in_ns "$VTPIPE" topics --transport udp --wait 4 >"$WORK/b_topics.out" 2>&1
grep -q "sec_test" "$WORK/b_topics.out" && fail "b) an unauthenticated participant discovered: $(cat "$WORK/b_topics.out")"
grep -q "0 topics" "$WORK/b_topics.out" || fail "b) topics: $(cat "$WORK/b_topics.out")"
in_ns "$VTPIPE" topics --transport udp --wait 4 --pki "$WORK/pki" --participant sub \
  >"$WORK/b_secure_topics.out" 2>&1
grep -qE "^$TOPIC +vtp::ContactSet +1 " "$WORK/b_secure_topics.out" ||
  fail "b) the secure topics did not list the topic: $(cat "$WORK/b_secure_topics.out")"
echo_n 6 "$TOPIC" --count 1 >"$WORK/b.out" 2>"$WORK/b.err"
[ "$(marks "$MARK" "$WORK/b.out")" -eq 0 ] || fail "b) an unauthenticated echo read samples"
grep -q "0 samples" "$WORK/b.err" || fail "b) echo: $(cat "$WORK/b.err")"
echo "b) ok: unauthenticated participant sees no topic, reads nothing"

step "c) the intruder, denied"
# c) the intruder, denied the topic: no reader ...
echo_n 6 "$TOPIC" --count 1 --pki "$WORK/pki" --participant intruder >"$WORK/c.out" 2>"$WORK/c.err"
c_rc=$?
[ "$(marks "$MARK" "$WORK/c.out")" -eq 0 ] || fail "c) the intruder read samples"
[ "$c_rc" -ne 0 ] && grep -q "cannot create a reader" "$WORK/c.err" ||
  fail "c) the intruder's reader was not refused (rc $c_rc): $(cat "$WORK/c.err")"
kill -INT "$PUB_PID"
wait "$PUB_PID" || fail "the secure publisher exited $?: $(cat "$WORK/pub.log")"
step "... and no writer"
# ... and no writer: its graph fails, and sub (listening) gets nothing from it.
ip netns exec "$NS" env VTP_DDS_DOMAIN="$DOMAIN" timeout -s INT 8 "$VTPIPE" echo --type ContactSet \
  --transport udp "$TOPIC" --count 1 --pki "$WORK/pki" --participant sub >"$WORK/c_sub.out" 2>&1 &
SUB_PID=$!
sleep 1
in_ns timeout 30 "$VTPIPE" run "$WORK/intruder.yaml" --duration 5 --set "contacts_out.topic=$TOPIC" \
  --set "contacts_out.frame_id=INTRUDER$id" --set contacts_out.transport=udp >"$WORK/c_pub.log" 2>&1
c_pub_rc=$?
wait "$SUB_PID"
[ "$c_pub_rc" -ne 0 ] && grep -q "cannot create a writer" "$WORK/c_pub.log" ||
  fail "c) the intruder's writer was not refused (rc $c_pub_rc): $(tail -5 "$WORK/c_pub.log")"
[ "$(marks "INTRUDER$id" "$WORK/c_sub.out")" -eq 0 ] || fail "c) sub read the intruder's samples"
step "The intruder's credentials"
# The intruder's credentials do work where its permissions allow.
OTHER="vtp/other/$id"
publish "$WORK/intruder.yaml" "$OTHER" "INTRUDER$id" "$WORK/c_other.log"
OTHER_PID=$JOB
echo_n 60 "$OTHER" --count 3 --pki "$WORK/pki" --participant sub >"$WORK/c_other.out" 2>&1
kill -INT "$OTHER_PID"
wait "$OTHER_PID"
[ "$(marks "INTRUDER$id" "$WORK/c_other.out")" -eq 3 ] ||
  fail "c) the intruder could not write its own topic $OTHER: $(cat "$WORK/c_other.out" "$WORK/c_other.log")"
echo "c) ok: denied topic neither read nor written; allowed topic works"

kill -TERM "$CAPTURE_PID"
wait "$CAPTURE_PID"
cat "$WORK/secure.cap.out"

step "d) the unsecured control"
# d) the unsecured control: same publisher and subscriber, no security, own domain.
capture "$WORK/plain.cap"
CAPTURE_PID=$JOB
DOMAIN=$((DOMAIN + 1))
publish "$SOURCE/tests/install/publish_contacts.yaml" "$TOPIC" "$MARK" "$WORK/plain_pub.log"
PUB_PID=$JOB
echo_n 60 "$TOPIC" --count 5 >"$WORK/d.out" 2>&1
kill -INT "$PUB_PID"
wait "$PUB_PID"
kill -TERM "$CAPTURE_PID"
wait "$CAPTURE_PID"
cat "$WORK/plain.cap.out"
[ "$(marks "$MARK" "$WORK/d.out")" -eq 5 ] || fail "d) the unsecured run delivered: $(cat "$WORK/d.out")"
secure_hits=$(grep -a -o -F "$MARK" "$WORK/secure.cap" | wc -l)
plain_hits=$(grep -a -o -F "$MARK" "$WORK/plain.cap" | wc -l)
secure_bytes=$(wc -c <"$WORK/secure.cap")
echo "d) marker copies: secure capture $secure_hits (of $secure_bytes bytes), unsecured capture $plain_hits"
[ "$secure_bytes" -gt 20000 ] || fail "d) the secure capture is too small to mean anything"
[ "$plain_hits" -ge 5 ] || fail "d) the unsecured capture holds the marker only $plain_hits times"
[ "$secure_hits" -eq 0 ] || fail "d) the secure capture holds the plaintext marker"
# The intruder's refused writes leave nothing either, and its allowed ones are encrypted.
[ "$(grep -a -o -F "INTRUDER$id" "$WORK/secure.cap" | wc -l)" -eq 0 ] ||
  fail "d) the intruder's marker is in the capture in plaintext"
echo "d) ok: no plaintext payload of an encrypted topic on the wire"
# e) two hosts: namespace NS is the robot, NS_B the station, a veth pair between them.
step "e) two hosts"
ip netns add "$NS_B" 2>"$WORK/err" || fail "cannot create a second namespace: $(cat "$WORK/err")"
ip link add "$VETH_A" type veth peer name "$VETH_B" 2>"$WORK/err" ||
  skip "cannot create a veth pair: $(cat "$WORK/err")"
ip link set "$VETH_A" netns "$NS" && ip link set "$VETH_B" netns "$NS_B" || fail "veth"
ip -n "$NS" addr add "$NET.1/24" dev "$VETH_A" && ip -n "$NS" link set "$VETH_A" up || fail "veth A"
ip -n "$NS_B" addr add "$NET.2/24" dev "$VETH_B" && ip -n "$NS_B" link set "$VETH_B" up &&
  ip -n "$NS_B" link set lo up || fail "veth B"
for host in robot station; do  # docs/security.md: tar, copy, untar
  tar -C "$WORK/pki" -czf "$WORK/$host.tgz" identity_ca.pem permissions_ca.pem governance.p7s \
    "participants/$host" || fail "tar for $host"
  mkdir -p "$WORK/$host/pki" && tar -C "$WORK/$host/pki" -xzf "$WORK/$host.tgz" || fail "untar"
done
[ ! -e "$WORK/robot/pki/participants/station" ] && [ ! -e "$WORK/robot/pki/private" ] ||
  fail "e) the robot got files that are not its own"
"$VTPIPE" security init "$WORK/robot/pki" --participants robot 2>/dev/null &&
  fail "e) security init overwrote the copied files"
cp "$SOURCE/tests/install/publish_contacts.yaml" "$WORK/robot.yaml"
{
  echo "security:"
  for key in identity_ca:identity_ca.pem permissions_ca:permissions_ca.pem \
    governance:governance.p7s certificate:participants/robot/cert.pem \
    private_key:participants/robot/key.pem permissions:participants/robot/permissions.p7s; do
    echo "  ${key%%:*}: $WORK/robot/pki/${key#*:}"
  done
} >>"$WORK/robot.yaml"
DOMAIN=$((DOMAIN + 1))
before=$(ip netns exec "$NS_B" cat "/sys/class/net/$VETH_B/statistics/rx_bytes")
publish "$WORK/robot.yaml" "$TOPIC" "$MARK" "$WORK/robot.log"
ROBOT_PID=$JOB
ip netns exec "$NS_B" env VTP_DDS_DOMAIN="$DOMAIN" timeout -s INT 60 "$VTPIPE" echo \
  --type ContactSet --transport udp "$TOPIC" --count 5 --pki "$WORK/station/pki" \
  --participant station >"$WORK/e.out" 2>"$WORK/e.err"
kill -INT "$ROBOT_PID"
wait "$ROBOT_PID" || fail "e) the robot's graph exited $?: $(tail -5 "$WORK/robot.log")"
after=$(ip netns exec "$NS_B" cat "/sys/class/net/$VETH_B/statistics/rx_bytes")
[ "$(marks "$MARK" "$WORK/e.out")" -eq 5 ] ||
  fail "e) the station got $(marks "$MARK" "$WORK/e.out") of 5: $(cat "$WORK/e.err")"
[ $((after - before)) -gt 10000 ] || fail "e) only $((after - before)) bytes crossed the veth pair"
echo "e) ok: robot -> station over the veth pair ($((after - before)) bytes), each with its own files"
echo "PASS"
