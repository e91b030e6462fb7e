"""vtpipe.connect() against a real Foxglove WebSocket server: tests/view/node's
peer_server.mjs (FoxgloveServer of @foxglove/ws-protocol) serving the records of the
all-types recording. Skipped when node or tests/view/node's packages are missing
(tests/view/node/install.sh installs them)."""

import http.server
import json
import os
import shutil
import socket
import subprocess
import sys
import threading
import time

import pytest

import vtpipe
from conftest import ROOT

NODE_DIR = os.path.join(ROOT, "tests", "view", "node")


def topic_of(stream):
    stage, _, port = stream.partition(".")
    return f"/{stage}/{port}"


@pytest.fixture(scope="module")
def node():
    path = shutil.which("node")
    if path is None:
        pytest.skip("node is not installed (Debian's nodejs)")
    if not os.path.isdir(os.path.join(NODE_DIR, "node_modules", "@foxglove", "ws-protocol")):
        pytest.skip("tests/view/node/node_modules is missing (run tests/view/node/install.sh)")
    return path


@pytest.fixture(scope="module")
def peer(node, all_types_log, tmp_path_factory):
    """URL of a peer_server.mjs serving the all-types recording's records."""
    messages = tmp_path_factory.mktemp("live") / "messages.jsonl"
    with open(messages, "w") as out:
        r = subprocess.run([sys.executable, os.path.join(NODE_DIR, "messages_from_vtlog.py"),
                            all_types_log], stdout=out, stderr=subprocess.PIPE, text=True)
    assert r.returncode == 0, r.stderr
    proc = subprocess.Popen([node, os.path.join(NODE_DIR, "peer_server.mjs"), "--messages",
                             str(messages), "--port", "0"], stdout=subprocess.PIPE, text=True)
    try:
        first = json.loads(proc.stdout.readline() or "{}")
        assert first.get("event") == "listening", f"peer_server did not start: {first}"
        yield first["url"]
    finally:
        proc.terminate()
        proc.wait(10)


def receive(live, count, timeout_s=30.0):
    out, deadline = [], time.monotonic() + timeout_s
    while len(out) < count and time.monotonic() < deadline:
        m = live.recv(0.5)
        if m is not None:
            out.append(m)
    return out


def same(message, record):
    return (type(message).DESCRIPTOR.full_name == type(record.message).DESCRIPTOR.full_name
            and message.SerializeToString() == record.message.SerializeToString())


def test_messages_equal_the_recording_in_order(peer, all_types_log):
    log = vtpipe.Log(all_types_log)
    records = list(log.records())
    with vtpipe.connect(peer) as live:
        assert live.server_info["name"] == "vtpipe-peer"
        assert {(c.topic, c.schema_name, c.encoding) for c in live.channels} == {
            (topic_of(s.name), s.type, "protobuf") for s in log.streams}
        got = receive(live, len(records))
    assert len(got) == len(records)
    for i, (m, r) in enumerate(zip(got, records)):
        assert (m.topic, m.log_time_ns) == (topic_of(r.stream), r.stamp_ns), f"message {i}"
        assert same(m.message, r), f"message {i} ({r.stream}) differs"


def test_one_topic(peer, all_types_log):
    log = vtpipe.Log(all_types_log)
    records = list(log.records("left_slip.contacts"))
    with vtpipe.connect(peer, topics=["/left_slip/contacts"]) as live:
        got = receive(live, len(records))
        assert live.recv(0.5) is None  # nothing else
    assert [m.topic for m in got] == ["/left_slip/contacts"] * len(records)
    assert all(same(m.message, r) for m, r in zip(got, records))
    assert [m.message.header.seq for m in got] == list(range(len(records)))


def test_a_reader_that_falls_behind_keeps_the_newest_and_counts_the_rest(peer, all_types_log):
    records = list(vtpipe.Log(all_types_log).records("left_slip.contacts"))
    assert len(records) > 20
    with vtpipe.connect(peer, topics=["/left_slip/contacts"], max_queue=10) as live:
        deadline = time.monotonic() + 30
        while live.dropped + live._queue.qsize() < len(records) and time.monotonic() < deadline:
            time.sleep(0.05)  # not reading: everything arrives into the bounded queue
        got = receive(live, len(records), timeout_s=1.0)
        dropped = live.dropped
    assert len(got) == 10
    assert dropped == len(records) - 10
    seqs = [m.message.header.seq for m in got]
    assert seqs == list(range(len(records) - 10, len(records)))  # the newest, in order
    with pytest.raises(ValueError, match="max_queue"):
        vtpipe.connect(peer, max_queue=0)


def test_unknown_topic_names_the_channels(peer):
    with pytest.raises(vtpipe.ConnectError, match=r"not advertised .*/nope.*/left_slip/contacts"):
        vtpipe.connect(peer, topics=["/nope"], timeout_s=1.0)
    with vtpipe.connect(peer, topics=[]) as live:
        with pytest.raises(KeyError, match="/nope"):
            live.subscribe("/nope")


def test_server_status_is_kept_and_warned(peer):
    with vtpipe.connect(peer, topics=[]) as live:
        bad = {"op": "subscribe", "subscriptions": [{"id": 77, "channelId": 99999}]}
        with pytest.warns(vtpipe.StatusWarning, match="99999"):
            live._call(live._ws.send(json.dumps(bad)))
            deadline = time.monotonic() + 5
            while not live.status and time.monotonic() < deadline:
                time.sleep(0.02)
        assert live.status and live.status[0].level == 1


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_no_server_is_a_clean_error_at_once():
    url = f"ws://127.0.0.1:{free_port()}"
    start = time.monotonic()
    with pytest.raises(vtpipe.ConnectError) as e:
        vtpipe.connect(url, timeout_s=3.0)
    assert time.monotonic() - start < 1.0
    assert e.value.url == url and "refused" in e.value.reason and url in str(e.value)


def test_refused_handshake_is_a_clean_error():
    class NotWebSocket(http.server.BaseHTTPRequestHandler):
        protocol_version = "HTTP/1.1"  # websockets reads HTTP/1.1 responses only

        def do_GET(self):
            self.send_error(400, "no WebSocket here")

        def log_message(self, *args):
            pass

    server = http.server.HTTPServer(("127.0.0.1", 0), NotWebSocket)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        with pytest.raises(vtpipe.ConnectError, match="handshake refused: HTTP 400"):
            vtpipe.connect(f"ws://127.0.0.1:{server.server_port}", timeout_s=3.0)
    finally:
        server.shutdown()
        server.server_close()


def test_live_forces_example(peer):
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "python"))
    r = subprocess.run([sys.executable, os.path.join(ROOT, "examples", "python",
                                                     "live_forces.py"), peer,
                        "--max-messages", "40", "--every", "1"],
                       capture_output=True, text=True, env=env, timeout=60)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert len(lines) == 40 and all("sensor 0:" in x and " N " in x for x in lines), r.stdout


def test_a_running_graph_serves_what_it_records(binary, tmp_path):
    """Against vtpipe's own server: the all-types graph with the live view on, waiting for
    this client; every vtp.v1 message received equals the same run's recording, in order,
    and log times are the recorded stamps moved to UTC by one constant offset."""
    log_path = str(tmp_path / "run.vtlog")
    graph = subprocess.Popen(
        [binary, "run", os.path.join(ROOT, "python", "tests", "graphs", "all_types.yaml"),
         "--duration", "2", "--set", f"record.path={log_path}", "--view", "127.0.0.1:0",
         "--set", "view.wait_for_client_s=60", "--set", "view.client_queue_bytes=1073741824",
         "--set", "view.drain_s=30"],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        url = None
        for line in graph.stderr:
            if "open connection ws://" in line:
                url = line.rsplit(" ", 1)[1].strip(" )\n")
                break
        assert url, "vtpipe printed no live view URL"
        with vtpipe.connect(url) as live:
            assert live.server_info["name"] == "vtpipe"
            assert "time" in live.server_info["capabilities"]
            got = [m for m in live if m.message.DESCRIPTOR.full_name.startswith("vtp.v1.")]
        assert graph.wait(60) == 0
    finally:
        if graph.poll() is None:
            graph.kill()
    by_topic = {}
    for m in got:
        by_topic.setdefault(m.topic, []).append(m)
    log = vtpipe.Log(log_path)
    offsets = set()
    for stream in log.streams:
        records = list(log.records(stream.name))
        received = by_topic.get(topic_of(stream.name), [])
        assert len(received) == len(records), stream.name
        for m, r in zip(received, records):
            assert same(m.message, r), f"{stream.name} seq {r.message.header.seq} differs"
            offsets.add(m.log_time_ns - r.stamp_ns)
    assert len(offsets) == 1  # one clock offset for the whole run
    assert abs(offsets.pop() - time.time_ns()) < 600e9  # UTC: graph time 0 was just now


def test_vtpipe_view_serves_a_recording(binary, all_types_log):
    """`vtpipe view LOG`: every recorded stream under the topic of the recorded run, every
    record in order, at twice the recorded pace, once this client subscribed. The
    replay re-stamps what it emits (header.stamp_ns: its own clock; header.source: the
    replay's port); seq, origin_ns and every field of the payload are the recording's."""
    server = subprocess.Popen([binary, "view", all_types_log, "--listen", "127.0.0.1:0",
                               "--speed", "2", "--wait-for-client", "60"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        url = None
        for line in server.stderr:
            if "open connection ws://" in line:
                url = line.rsplit(" ", 1)[1].strip(" )\n")
                break
        assert url, "vtpipe view printed no URL"
        with vtpipe.connect(url) as live:
            assert live.server_info["metadata"]["log"] == all_types_log
            got = [m for m in live if m.message.DESCRIPTOR.full_name.startswith("vtp.v1.")]
        assert server.wait(60) == 0
    finally:
        if server.poll() is None:
            server.kill()
    log = vtpipe.Log(all_types_log)
    for stream in log.streams:
        received = [m for m in got if m.topic == topic_of(stream.name)]
        records = list(log.records(stream.name))
        assert len(received) == len(records), stream.name
        for m, r in zip(received, records):
            assert m.message.header.source == "replay." + stream.name
            for msg in (m.message, r.message):
                msg.header.ClearField("stamp_ns")
                msg.header.ClearField("source")
            assert same(m.message, r), f"{stream.name} seq {r.message.header.seq} differs"


def test_vtpipe_view_names_a_bad_file(binary, tmp_path):
    bad = tmp_path / "not.vtlog"
    bad.write_bytes(b"this is not a recording")
    r = subprocess.run([binary, "view", str(bad), "--listen", "127.0.0.1:0"],
                       capture_output=True, text=True, timeout=30)
    assert r.returncode == 2
    assert str(bad) in r.stderr and "offset" in r.stderr
