#!/usr/bin/env python3
"""Reading speed of the Python reader (python/vtpipe) against `vtpipe log dump --json`
piped into json.loads, on the same ContactSet recording, in the same run.

    python3 bench/python_log_bench.py [--vtpipe BUILD/apps/vtpipe/vtpipe] [--log FILE]

Without --log it first records 30 s (simulated clock) of an 8×8 TactileSim at 10 kHz
through TaxelCalibration and ContactFeatures: about 300 000 ContactSet records.
Prints records/s of each and their ratio (docs/benchmarks.md has the measured figures).
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "python"))
import vtpipe  # noqa: E402

GRAPH = """\
name: python_log_bench
clock: simulated
groups:
  g: {wait: park}
stages:
  left_array:
    kind: TactileSim
    group: g
    params: {rows: 8, cols: 8, pitch_m: 0.005, rate_hz: 10000, seed: 1,
             indenter: sphere, peak_force_n: 1.2, motion: stick_slip, ramp_s: 0.01,
             onset_s: 0.5, speed_m_s: 0.02, distance_m: 0.02}
  left_calib:
    kind: TaxelCalibration
    group: g
    params: {gain_pa_per_count: 10, tare_frames: 10, drift_tau_s: 5}
  left_contacts:
    kind: ContactFeatures
    group: g
    params: {threshold_pa: 150, noise_frames: 10, noise_k: 6}
connections:
  - {from: left_array.frames, to: left_calib.raw, capacity: 64, overflow: block}
  - {from: left_calib.frames, to: left_contacts.frames, capacity: 64, overflow: block}
record:
  path: %s
  streams: [left_contacts.contacts]
"""
STREAM = "left_contacts.contacts"


def default_binary():
    for p in (os.environ.get("VTPIPE_BINARY"), os.path.join(HERE, "..", "build", "apps",
                                                            "vtpipe", "vtpipe")):
        if p and os.path.exists(p):
            return p
    return "vtpipe"


def best_of(n, f):
    best = None
    for _ in range(n):
        t = time.perf_counter()
        result = f()
        dt = time.perf_counter() - t
        best = dt if best is None or dt < best else best
    return best, result


def python_read(path):
    log = vtpipe.Log(path)
    n = 0
    force = 0.0
    for r in log.records(STREAM):
        n += 1
        if r.message.contacts:
            force += r.message.contacts[0].force_n
    return n, force


def dump_json(binary, path):
    p = subprocess.Popen([binary, "log", "dump", path, "--stream", STREAM, "--json"],
                         stdout=subprocess.PIPE)
    n = 0
    force = 0.0
    loads = json.loads
    for line in p.stdout:
        m = loads(line)["message"]
        n += 1
        if m.get("contacts"):
            force += m["contacts"][0]["force_n"]
    if p.wait() != 0:
        raise SystemExit(f"vtpipe log dump failed ({p.returncode})")
    return n, force


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vtpipe", default=default_binary())
    ap.add_argument("--log", help="a recording with a left_contacts.contacts stream")
    ap.add_argument("--duration", type=float, default=30, help="seconds to record")
    ap.add_argument("--repeat", type=int, default=3, help="best of N runs")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = args.log
        if path is None:
            path = os.path.join(tmp, "contacts.vtlog")
            graph = os.path.join(tmp, "graph.yaml")
            with open(graph, "w") as f:
                f.write(GRAPH % path)
            subprocess.run([args.vtpipe, "run", graph, "--duration", str(args.duration)],
                           check=True, stdout=subprocess.DEVNULL)
        size = os.path.getsize(path)
        open_s, log = best_of(args.repeat, lambda: vtpipe.Log(path))
        n = log.stream(STREAM).count
        py_s, (py_n, py_force) = best_of(args.repeat, lambda: python_read(path))
        frame_s, frame = best_of(1, lambda: vtpipe.Log(path).to_frame(STREAM))
        js_s, (js_n, js_force) = best_of(args.repeat, lambda: dump_json(args.vtpipe, path))
        if py_n != js_n or abs(py_force - js_force) > 1e-6 * max(1.0, abs(js_force)):
            raise SystemExit(f"results differ: python {py_n} records, sum {py_force}; "
                             f"dump --json {js_n}, sum {js_force}")
        print(f"python_log_bench: {n} ContactSet records, {size / 1e6:.1f} MB, best of "
              f"{args.repeat}")
        print(f"  vtpipe.Log open+index+CRC  {open_s:7.3f} s  {n / open_s:12,.0f} records/s")
        print(f"  vtpipe.Log decode all      {py_s:7.3f} s  {n / py_s:12,.0f} records/s")
        print(f"  vtpipe.Log to_frame        {frame_s:7.3f} s  {n / frame_s:12,.0f} records/s "
              f"({frame.shape[1]} columns)")
        print(f"  log dump --json|json.loads {js_s:7.3f} s  {n / js_s:12,.0f} records/s")
        print(f"  ratio (decode all vs dump --json): {js_s / py_s:.1f}x")


if __name__ == "__main__":
    main()
