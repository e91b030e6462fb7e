#!/usr/bin/python3
"""The official Foxglove client against a running graph's live view.

    graph_client_test.py VTPIPE GRAPH [--duration-s 3]

Runs GRAPH (clock: simulated, with a `record:` section) twice with the same seed:
first to record RUN_A.vtlog, the expectation; then again with the live view on
(`--view 127.0.0.1:0`, waiting for a client that subscribes to every channel, with a
client queue large enough for the whole run) while client_test.mjs (FoxgloveClient)
subscribes to every channel, decodes every message with protobufjs from the
advertised schema and compares each vtp.v1 stream with the expectation: equal values,
in order, no gaps. The second run records RUN_B.vtlog too, which must equal RUN_A
(else the graph is not deterministic and a mismatch would say nothing of the server).
Exit 0 on success, 1 with the reason otherwise.
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
PYTHON = "/usr/bin/python3"


def fail(text):
    print(f"graph_client_test: FAIL: {text}", file=sys.stderr)
    sys.exit(1)


def expectation(log, out):
    with open(out, "w") as f:
        subprocess.run([PYTHON, os.path.join(HERE, "expect_from_vtlog.py"), log], stdout=f,
                       check=True)
    with open(out) as f:
        return f.read()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("vtpipe")
    ap.add_argument("graph")
    ap.add_argument("--duration-s", default="3")
    args = ap.parse_args()
    if not os.path.isdir(os.path.join(HERE, "node_modules")):
        fail("tests/view/node/node_modules is missing: run scripts/setup (npm ci)")
    with tempfile.TemporaryDirectory() as tmp:
        run_a = os.path.join(tmp, "a.vtlog")
        subprocess.run([args.vtpipe, "run", args.graph, "--duration", args.duration_s,
                        "--set", f"record.path={run_a}"], check=True,
                       stdout=subprocess.DEVNULL)
        expect = os.path.join(tmp, "expect.jsonl")
        expected_text = expectation(run_a, expect)

        run_b = os.path.join(tmp, "b.vtlog")
        graph = subprocess.Popen(
            [args.vtpipe, "run", args.graph, "--duration", args.duration_s,
             "--set", f"record.path={run_b}", "--view", "127.0.0.1:0",
             "--set", "view.wait_for_client_s=60", "--set", "view.client_queue_bytes=1073741824",
             "--set", "view.drain_s=30"],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        url = None
        for line in graph.stderr:
            sys.stderr.write(line)
            m = re.search(r"Foxglove: open connection (ws://[0-9.:]+)", line)
            if m:
                url = m.group(1)
                break
        if url is None:
            graph.wait()
            fail(f"vtpipe printed no live view URL (exit {graph.returncode})")
        client = subprocess.run(["node", os.path.join(HERE, "client_test.mjs"), "--url", url,
                                 "--expect", expect, "--timeout-s", "120"])
        rest = graph.stderr.read()
        sys.stderr.write(rest)
        graph.wait(timeout=120)
        if graph.returncode != 0:
            fail(f"vtpipe run with the view exited {graph.returncode}")
        if expectation(run_b, os.path.join(tmp, "expect_b.jsonl")) != expected_text:
            fail("the two runs of the graph recorded different messages: not deterministic")
        if client.returncode != 0:
            fail(f"client_test.mjs exited {client.returncode}")
        print(f"graph_client_test: ok ({expected_text.count(chr(10))} messages compared)")


if __name__ == "__main__":
    main()
