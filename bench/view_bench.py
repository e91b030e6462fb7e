#!/usr/bin/env python3
"""The live view's cost to a paced graph, and its throughput against the official Node
Foxglove server, in one run (docs/benchmarks_view.md has the measured figures).

    python3 bench/view_bench.py [--vtpipe BUILD/apps/vtpipe/vtpipe]
        [--drain-client BUILD/bench/ws_drain_client] [--duration-s 15] [--rounds 2]
        [--throughput-rounds 3] [--record-s 120] [--json OUT.json]

Overhead: the demo graph (graphs/seed_visuotactile_manipulation.yaml, clock realtime)
for --duration-s in three modes, interleaved in --rounds rounds: view off, view on with
no client, view on with 2 ws_drain_client clients subscribed to every channel. CPU is
the vtpipe process's user+sys time (wait4 rusage) per second of its run; latency is the
p99 latency_ns of --stats-json: the stage publishing the twist (publish:vtp/twist, i.e.
the sensor frame's origin to the twist handed to DDS) and the largest p99 of the graph's
own stages (every stage but view).

Throughput: one recording of the demo graph (--record-s of simulated time) served flat
out by vtpipe (Replay at speed 0 into a View, edges blocking, a client queue that holds
the whole recording) and by peer_server.mjs (FoxgloveServer of @foxglove/ws-protocol
on ws), each to one ws_drain_client subscribed to the recording's vtp.v1 channels;
messages/s and MB/s the client receives, in --throughput-rounds interleaved rounds.

Goals (the issue): with 2 clients, twist p99 within 10 % and CPU within 15 % of the
server-off run; vtpipe's throughput at least 3x the Node server's. Missed goals are
reported, not failures: the exit status is 0 unless a run itself failed.
"""

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, ".."))
NODE_DIR = os.path.join(ROOT, "tests", "view", "node")
GRAPH = os.path.join(ROOT, "graphs", "seed_visuotactile_manipulation.yaml")
sys.path.insert(0, os.path.join(ROOT, "python"))
import vtpipe  # noqa: E402

TWIST_STAGE = "publish:vtp/twist"
URL_RE = re.compile(r"ws://[0-9.]+:(\d+)")
MODES = ("off", "on, no client", "on, 2 clients")


def default_path(env, *parts):
    p = os.environ.get(env) or os.path.join(ROOT, "build", *parts)
    return p if os.path.exists(p) else None


class Child:
    """A process whose CPU time is taken from wait4; a line of its output (stderr or
    stdout) is awaited with `wait_for`, the rest is drained and kept."""

    def __init__(self, cmd, watch="stderr", cwd=None, env=None):
        self.cmd = cmd
        self.start = time.monotonic()
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True, cwd=cwd, env=env)
        self.lines = {"stdout": [], "stderr": []}
        self._cv = threading.Condition()
        self._threads = [threading.Thread(target=self._drain, args=(name,), daemon=True)
                         for name in ("stdout", "stderr")]
        for t in self._threads:
            t.start()
        self.watch = watch

    def _drain(self, name):
        for line in getattr(self.proc, name):
            with self._cv:
                self.lines[name].append(line)
                self._cv.notify_all()

    def wait_for(self, pattern, timeout_s=30):
        deadline = time.monotonic() + timeout_s
        with self._cv:
            while True:
                for line in self.lines[self.watch]:
                    m = pattern.search(line)
                    if m:
                        return m
                left = deadline - time.monotonic()
                if left <= 0 or self.proc.poll() is not None:
                    raise RuntimeError(f"{self.cmd[0]}: no line matching {pattern.pattern}: "
                                       + "".join(self.lines["stderr"])[-2000:])
                self._cv.wait(min(left, 0.1))

    def finish(self):
        """Waits for the exit: (status, cpu_s, wall_s); self.switches: its context
        switches (voluntary + involuntary)."""
        _, status, usage = os.wait4(self.proc.pid, 0)
        wall = time.monotonic() - self.start
        self.switches = usage.ru_nvcsw + usage.ru_nivcsw
        self.proc.returncode = os.waitstatus_to_exitcode(status)
        for t in self._threads:
            t.join()
        return self.proc.returncode, usage.ru_utime + usage.ru_stime, wall

    def stdout_json(self):
        return json.loads(self.lines["stdout"][-1]) if self.lines["stdout"] else {}


def check(status, child, what):
    if status != 0:
        raise RuntimeError(f"{what} exited {status}: {' '.join(child.cmd)}\n"
                           + "".join(child.lines["stderr"])[-2000:])


# --- overhead ------------------------------------------------------------------------

def overhead_run(args, mode, tmp):
    stats_path = os.path.join(tmp, "stats.json")
    cmd = [args.vtpipe, "run", GRAPH, "--set", "clock=realtime",
           "--set", "record.path=" + os.path.join(tmp, "overhead.vtlog"),
           "--duration", str(args.duration_s), "--stats-json", stats_path]
    if mode != "off":
        cmd += ["--view", "127.0.0.1:0"]
    graph = Child(cmd)
    clients = []
    if mode == "on, 2 clients":
        port = graph.wait_for(URL_RE).group(1)
        clients = [Child([args.drain_client, "--url", f"ws://127.0.0.1:{port}",
                          "--duration-s", str(args.duration_s + 60), "--idle-stop-s", "0"])
                   for _ in range(2)]
    status, cpu_s, wall_s = graph.finish()
    check(status, graph, "vtpipe run")
    received, client_cpu_s = [], 0.0
    for c in clients:
        c_status, c_cpu, _ = c.finish()
        check(c_status, c, "ws_drain_client")
        received.append(c.stdout_json()["messages"])
        client_cpu_s += c_cpu
    with open(stats_path) as f:
        stats = json.load(f)
    stages = {s["name"]: s for s in stats["stages"]}
    view_stage = stages.get("view", {})
    view = view_stage.get("counters", {})
    process_ns = view_stage.get("process_ns", {})
    return {
        "mode": mode, "wall_s": wall_s, "cpu_s": cpu_s, "cpu_per_s": cpu_s / wall_s,
        "switches_per_s": graph.switches / wall_s,
        "view_process_per_s": process_ns.get("count", 0) * process_ns.get("mean_ns", 0)
        / 1e9 / stats["elapsed_s"],
        "twist_p99_ms": stages[TWIST_STAGE]["latency_ns"]["p99_ns"] / 1e6,
        "max_p99_ms": max(s["latency_ns"]["p99_ns"] for n, s in stages.items()
                          if n != "view") / 1e6,
        "client_messages": received, "client_cpu_per_s": client_cpu_s / wall_s,
        "client_drops": view.get("client_drops"),
    }


def overhead(args, tmp):
    runs = []
    for r in range(args.rounds):
        for mode in MODES:
            run = overhead_run(args, mode, tmp)
            run["round"] = r + 1
            runs.append(run)
            print(f"  round {r + 1} {mode:<15} cpu {run['cpu_per_s']:.3f} s/s  twist p99 "
                  f"{run['twist_p99_ms']:.2f} ms  max p99 {run['max_p99_ms']:.2f} ms  "
                  f"wall {run['wall_s']:.1f} s  switches {run['switches_per_s']:.0f}/s  "
                  f"View.Process {run['view_process_per_s']:.4f} s/s  "
                  f"clients {run['client_messages']}  drops {run['client_drops']}",
                  flush=True)
    summary = {}
    for mode in MODES:
        of = [r for r in runs if r["mode"] == mode]
        summary[mode] = {k: statistics.mean(r[k] for r in of)
                         for k in ("cpu_per_s", "twist_p99_ms", "max_p99_ms",
                                   "client_cpu_per_s", "switches_per_s",
                                   "view_process_per_s")}
        summary[mode]["client_messages_per_s"] = statistics.mean(
            sum(r["client_messages"]) / len(r["client_messages"]) / r["wall_s"]
            for r in of) if of[0]["client_messages"] else None
        summary[mode]["client_drops"] = sum(r["client_drops"] or 0 for r in of)
    return runs, summary


# --- throughput ----------------------------------------------------------------------

def record_demo(args, tmp):
    path = os.path.join(tmp, "demo.vtlog")
    subprocess.run([args.vtpipe, "run", GRAPH, "--duration", str(args.record_s),
                    "--set", "record.path=" + path], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    log = vtpipe.Log(path)
    streams = [(stream, type_name) for _, stream, type_name in log.channels]
    log.close()
    jsonl = os.path.join(tmp, "demo.jsonl")
    with open(jsonl, "w") as out:
        subprocess.run([sys.executable, "messages_from_vtlog.py", path], check=True,
                       stdout=out, stderr=subprocess.DEVNULL, cwd=NODE_DIR)
    with open(jsonl) as f:
        messages = sum(1 for line in f if line.startswith('{"topic"'))
    return path, streams, jsonl, messages


def replay_graph(path, streams):
    """Replay flat out into a View; edges block so every record reaches the View, and a
    client queue of 1 GiB holds the whole recording (nothing dropped for the client).
    The View waits 2 s for its client (which subscribes within milliseconds of the URL
    line): it waits for a client of every channel, and ours leaves out the Foxglove
    image/annotation/tf channels the Node server does not have."""
    names = [s for s, _ in streams]
    g = {
        "name": "view_bench_replay", "clock": "realtime",
        "stages": {"replay": {"kind": "Replay", "params": {
            "path": path, "speed": 0, "streams": names,
            "types": [t.rpartition(".")[2] for _, t in streams]}}},
        "view": {"listen": "127.0.0.1:0", "wait_for_client_s": 2, "stats_period_s": 3600,
                 "client_queue_bytes": 1 << 30, "capacity": 256, "overflow": "block",
                 "streams": ["replay." + s for s in names],
                 "topics": ["/" + s.replace(".", "/", 1) for s in names]},
    }
    return json.dumps(g)  # JSON is YAML


def drain(args, port):
    return Child([args.drain_client, "--url", f"ws://127.0.0.1:{port}", "--duration-s", "120",
                  "--idle-stop-s", "1", "--schema-prefix", "vtp.v1.", "--uncounted-topic", "/vtp/stats"], watch="stdout")


def serve_vtpipe(args, graph_path, tmp):
    stats_path = os.path.join(tmp, "replay_stats.json")
    server = Child([args.vtpipe, "run", graph_path, "--stats-json", stats_path])
    client = drain(args, server.wait_for(URL_RE).group(1))
    c_status, c_cpu, _ = client.finish()
    status, cpu_s, _ = server.finish()
    check(status, server, "vtpipe run (replay)")
    check(c_status, client, "ws_drain_client")
    with open(stats_path) as f:
        stages = {s["name"]: s for s in json.load(f)["stages"]}
    result = client.stdout_json()
    result.update(server_cpu_s=cpu_s, client_cpu_s=c_cpu,
                  drops=stages["view"]["counters"]["client_drops"])
    return result


def serve_vtpipe_server(args, jsonl):
    server = Child([args.server_peer, "--messages", jsonl, "--port", "0"], watch="stdout")
    client = drain(args, server.wait_for(URL_RE, timeout_s=120).group(1))
    c_status, c_cpu, _ = client.finish()
    status, cpu_s, _ = server.finish()
    check(status, server, "view_server_peer")
    check(c_status, client, "ws_drain_client")
    result = client.stdout_json()
    result.update(server_cpu_s=cpu_s, client_cpu_s=c_cpu, drops=0)
    return result


def serve_node(args, jsonl):
    server = Child(["node", "peer_server.mjs", "--messages", jsonl, "--port", "0",
                    "--repeat", "1", "--exit-after-send"], watch="stdout", cwd=NODE_DIR)
    client = drain(args, server.wait_for(URL_RE, timeout_s=120).group(1))
    c_status, c_cpu, _ = client.finish()
    status, cpu_s, _ = server.finish()
    check(status, server, "peer_server.mjs")
    check(c_status, client, "ws_drain_client")
    result = client.stdout_json()
    result.update(server_cpu_s=cpu_s, client_cpu_s=c_cpu, drops=0)
    return result


def throughput(args, tmp):
    path, streams, jsonl, expected = record_demo(args, tmp)
    graph_path = os.path.join(tmp, "replay.yaml")
    with open(graph_path, "w") as f:
        f.write(replay_graph(path, streams))
    node = shutil.which("node") and os.path.isdir(os.path.join(NODE_DIR, "node_modules"))
    if not node:
        print("  node or tests/view/node/node_modules missing (tests/view/node/install.sh): "
              "Node server skipped")
    runs = []
    for r in range(args.throughput_rounds):
        for name in ("vtpipe", "node", "vtpipe_graph") if node else ("vtpipe", "vtpipe_graph"):
            if name == "vtpipe":
                res = serve_vtpipe_server(args, jsonl)
            elif name == "node":
                res = serve_node(args, jsonl)
            else:
                res = serve_vtpipe(args, graph_path, tmp)
            res.update(round=r + 1, name=name)
            runs.append(res)
            print(f"  round {r + 1} {name:<12} {res['messages']} of {expected} messages in "
                  f"{res['span_s']:.3f} s: {res['messages_per_s']:.0f} msg/s "
                  f"{res['mb_per_s']:.1f} MB/s  drops {res['drops']}  server cpu "
                  f"{res['server_cpu_s']:.2f} s  client cpu {res['client_cpu_s']:.2f} s",
                  flush=True)
    summary = {}
    for name in {r["name"] for r in runs}:
        of = [r for r in runs if r["name"] == name]
        summary[name] = {k: statistics.median(r[k] for r in of)
                         for k in ("messages_per_s", "mb_per_s", "messages", "server_cpu_s",
                                   "client_cpu_s", "drops")}
    return {"expected_messages": expected, "runs": runs, "summary": summary}


# --- report --------------------------------------------------------------------------

def verdict(ok):
    return "met" if ok else "MISSED"


def report_overhead(s):
    off = s["off"]
    print(f"\noverhead (mean of rounds)      {'cpu s/s':>8} {'twist p99':>10} {'max p99':>9} "
          f"{'msg/s/client':>13} {'client cpu':>11} {'drops':>6} {'switches/s':>11} "
          f"{'View.Process':>12}")
    for mode in MODES:
        m = s[mode]
        rate = f"{m['client_messages_per_s']:.0f}" if m["client_messages_per_s"] else "-"
        print(f"  {mode:<28} {m['cpu_per_s']:8.3f} {m['twist_p99_ms']:8.2f}ms "
              f"{m['max_p99_ms']:7.2f}ms {rate:>13} {m['client_cpu_per_s']:9.3f}s/s "
              f"{m['client_drops']:>6} {m['switches_per_s']:11.0f} "
              f"{m['view_process_per_s']:10.4f}s/s")
    two = s["on, 2 clients"]
    p99_ratio = two["twist_p99_ms"] / off["twist_p99_ms"]
    cpu_ratio = two["cpu_per_s"] / off["cpu_per_s"]
    print(f"  2 clients / off: twist p99 x{p99_ratio:.3f} (goal <= 1.10: {verdict(p99_ratio <= 1.10)}),"
          f" cpu x{cpu_ratio:.3f} (goal <= 1.15: {verdict(cpu_ratio <= 1.15)})")
    return {"p99_ratio": p99_ratio, "cpu_ratio": cpu_ratio}


def report_throughput(thr):
    goals = {}
    if thr:
        t = thr["summary"]
        print(f"\nthroughput to one client (median of rounds, {thr['expected_messages']} messages)")
        for name in ("vtpipe", "node", "vtpipe_graph"):
            if name in t:
                print(f"  {name:<12} {t[name]['messages_per_s']:10.0f} msg/s "
                      f"{t[name]['mb_per_s']:7.1f} MB/s  received {t[name]['messages']:.0f}"
                      f"  drops {t[name]['drops']:.0f}")
        if "node" in t:
            ratio = t["vtpipe"]["messages_per_s"] / t["node"]["messages_per_s"]
            print(f"  vtpipe / Node FoxgloveServer (same messages, same client): x{ratio:.2f} "
                  f"(goal >= 3: {verdict(ratio >= 3)})")
            print("  (vtpipe_graph: the same recording through a Replay -> View graph, decoded and "
                  "re-encoded on the way: the whole live path, not the server alone)")
            goals["throughput_ratio"] = ratio
    return goals


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vtpipe", default=default_path("VTPIPE_BINARY", "apps", "vtpipe", "vtpipe"))
    ap.add_argument("--drain-client", default=default_path("VTP_DRAIN_CLIENT", "bench",
                                                           "ws_drain_client"))
    ap.add_argument("--server-peer", default=default_path("VTP_SERVER_PEER", "bench",
                                                          "view_server_peer"))
    ap.add_argument("--duration-s", type=float, default=15)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--throughput-rounds", type=int, default=3)
    ap.add_argument("--record-s", type=float, default=120)
    ap.add_argument("--skip-overhead", action="store_true")
    ap.add_argument("--skip-throughput", action="store_true")
    ap.add_argument("--json", help="write every run and the summary here")
    args = ap.parse_args()
    if not args.vtpipe or not args.drain_client:
        sys.exit("view_bench: build vtpipe and ws_drain_client first (or pass --vtpipe, "
                 "--drain-client)")
    print(f"view_bench: demo graph paced, {args.duration_s:g} s x 3 modes x {args.rounds} rounds; "
          f"throughput on {args.record_s:g} s of its recording x {args.throughput_rounds} rounds",
          flush=True)
    with tempfile.TemporaryDirectory(prefix="view_bench_") as tmp:
        over = overhead(args, tmp) if not args.skip_overhead else None
        thr = throughput(args, tmp) if not args.skip_throughput else None
    goals = report_overhead(over[1]) if over else {}
    goals.update(report_throughput(thr))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"overhead_runs": over[0] if over else None,
                       "overhead": over[1] if over else None,
                       "throughput": thr, "goals": goals}, f, indent=1)


if __name__ == "__main__":
    main()
