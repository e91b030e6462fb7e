#!/usr/bin/python3
"""The built-in live page in headless Chromium, against a running graph.

    page_test.py --vtpipe build/apps/vtpipe/vtpipe --graph graphs/tactile_16x16.yaml
    page_test.py --url http://127.0.0.1:8765/         # a server that is already running

Starts `vtpipe run GRAPH --view 127.0.0.1:PORT`, subscribes itself to the graph's
ContactTruth channel (the simulator's truth) over the same foxglove.websocket.v1 server,
loads the page in headless Chromium (DevTools protocol, cdp.py), waits until the page
draws a tactile frame with a contact, pauses the page's drawing and takes a screenshot.
Checks:
  1. the hottest cell of the heatmap (in the screenshot's pixels) is where the truth
     puts the contact (x_m / pitch_m, y_m / pitch_m), within a cell;
  2. the force plot shows a trace: pixels of a finger series' colour in the plot area;
  3. the page logged no JavaScript error (#errors empty, vtpView.errors empty, no
     exception or console.error seen by DevTools) and decoded every payload.
Exit 0 pass, 1 fail, 77 skip (no Chromium binary).
"""

import argparse
import asyncio
import base64
import collections
import json
import math
import os
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cdp  # noqa: E402

SKIP = 77


def parse_args():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--vtpipe", help="the vtpipe binary")
    ap.add_argument("--graph", help="graph YAML with a simulated tactile array and its ContactTruth")
    ap.add_argument("--run-arg", action="append", default=[],
                    help="extra argument for `vtpipe run` (repeatable), e.g. --run-arg=--set --run-arg=clock=realtime")
    ap.add_argument("--url", help="test this already running server's page instead of starting vtpipe")
    ap.add_argument("--web-dir", help="load the page from this directory (served by the test itself, with "
                                      "?ws= pointing at the graph's server) instead of the built-in one")
    ap.add_argument("--sensor-id", type=int, default=0, help="the heatmap to check (TactileFrame.sensor_id)")
    ap.add_argument("--truth-topic", help="ContactTruth topic of that sensor (default: the only one, or the "
                                          "first with 'left' in its name)")
    ap.add_argument("--min-force", type=float, default=0.2, help="truth force (N) a contact needs to count")
    ap.add_argument("--plot-span", type=float, default=2.0, help="seconds of force plot to wait for")
    ap.add_argument("--timeout", type=float, default=90, help="seconds to wait for a contact on the page")
    ap.add_argument("--out", default=None, help="where to write the screenshot (default: a temp file)")
    a = ap.parse_args()
    if not a.url and not (a.vtpipe and a.graph):
        ap.error("give --vtpipe and --graph, or --url")
    return a


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_http(url, proc, timeout):
    deadline = time.monotonic() + timeout
    while True:
        if proc is not None and proc.poll() is not None:
            raise RuntimeError(f"vtpipe exited with {proc.returncode} before serving {url}")
        try:
            with urllib.request.urlopen(url, timeout=2) as r:
                if r.status == 200:
                    return r.read()
        except OSError:
            pass
        if time.monotonic() > deadline:
            raise TimeoutError(f"no HTTP answer from {url} after {timeout} s")
        time.sleep(0.2)


class TruthClient:
    """A foxglove.websocket.v1 client of the ContactTruth channels: keeps the last 30 s
    of truth as (origin_ns, stamp_ns, contacts) per topic, decoded by python3-protobuf
    from the advertised schema."""

    def __init__(self, ws_url, topic):
        self.url = ws_url
        self.want_topic = topic
        self.topic = None
        self.truth = collections.deque()
        self.topics = []

    async def run(self):
        import websockets
        from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
        async with websockets.connect(self.url, subprotocols=["foxglove.websocket.v1"], max_size=None) as ws:
            cls = {}
            async for msg in ws:
                if isinstance(msg, str):
                    m = json.loads(msg)
                    if m.get("op") != "advertise" or self.topic:
                        continue
                    truths = [c for c in m["channels"] if c["schemaName"] == "vtp.v1.ContactTruth"]
                    self.topics = sorted(c["topic"] for c in truths)
                    pick = [c for c in truths if c["topic"] == self.want_topic] if self.want_topic else \
                        (truths if len(truths) == 1 else sorted((c for c in truths if "left" in c["topic"]),
                                                                key=lambda c: c["topic"]) or truths)
                    if not pick:
                        continue
                    ch = pick[0]
                    pool = descriptor_pool.DescriptorPool()
                    for f in descriptor_pb2.FileDescriptorSet.FromString(base64.b64decode(ch["schema"])).file:
                        pool.Add(f)
                    desc = pool.FindMessageTypeByName("vtp.v1.ContactTruth")
                    cls[1] = message_factory.MessageFactory(pool).GetPrototype(desc)
                    self.topic = ch["topic"]
                    await ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": 1, "channelId": ch["id"]}]}))
                elif msg[0] == 1:
                    sub, = struct.unpack_from("<I", msg, 1)
                    t = cls[sub].FromString(msg[13:])
                    self.truth.append((t.header.origin_ns, t.header.stamp_ns, list(t.contacts)))
                    while len(self.truth) > 30 * 2000:
                        self.truth.popleft()

    def at(self, origin_ns, stamp_ns):
        """The truth sample nearest the frame (by origin time, else stamp)."""
        if not self.truth:
            return None
        key = (lambda e: abs(e[0] - origin_ns)) if origin_ns else (lambda e: abs(e[1] - stamp_ns))
        return min(self.truth, key=key)


def read_png(path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image
    img = matplotlib.image.imread(path)  # float 0..1, RGB(A)
    return (img[:, :, :3] * 255.0 + 0.5).astype("int32")


def hottest_cell(img, rect, rows, cols, cell):
    """(col, row, hot-region centroid) from each cell's median colour: the colour map's
    luminance rises with the value, and the median ignores the thin contact overlays."""
    import numpy as np
    x0, y0 = int(round(rect["x"])), int(round(rect["y"]))
    lum = np.zeros((rows, cols))
    for r in range(rows):
        for c in range(cols):
            block = img[y0 + r * cell + 1:y0 + (r + 1) * cell - 1, x0 + c * cell + 1:x0 + (c + 1) * cell - 1]
            med = np.median(block.reshape(-1, 3), axis=0)
            lum[r, c] = 0.2126 * med[0] + 0.7152 * med[1] + 0.0722 * med[2]
    r, c = np.unravel_index(np.argmax(lum), lum.shape)
    hot = lum >= lum.max() - 0.1 * (lum.max() - lum.min())
    rr, cc = np.nonzero(hot)
    return int(c), int(r), (float(cc.mean()), float(rr.mean())), lum


def trace_pixels(img, area, colour, tol=40):
    import numpy as np
    x, y, w, h = (int(round(float(v))) for v in area.split(","))
    crop = img[y + 1:y + h - 1, x + 1:x + w - 1]
    rgb = np.array([int(colour[i:i + 2], 16) for i in (1, 3, 5)])
    return int((np.abs(crop - rgb).max(axis=2) <= tol).sum())


def serve_dir(directory):
    """A static HTTP server of `directory` on a free loopback port, in a thread."""
    import functools
    import http.server
    import threading

    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):
            pass

    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0),
                                            functools.partial(Quiet, directory=directory))
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    return httpd


async def run(a, base_url, failures, notes):
    ws_url = "ws://" + base_url.split("://", 1)[1].split("/", 1)[0] + "/"
    page_url = base_url
    if a.web_dir:
        httpd = serve_dir(a.web_dir)
        page_url = f"http://127.0.0.1:{httpd.server_address[1]}/?ws={ws_url}"
        notes.append(f"page: {page_url} (from {a.web_dir})")
    truth = TruthClient(ws_url, a.truth_topic)
    truth_task = asyncio.create_task(truth.run())
    sid = a.sensor_id
    async with cdp.Browser(cdp.find_chromium()) as b:
        await b.send("Emulation.setDeviceMetricsOverride",
                     {"width": 1280, "height": 900, "deviceScaleFactor": 1, "mobile": False})
        await b.send("Page.navigate", {"url": page_url})
        await b.wait_for("window.vtpView && vtpView.connected", 20, "the page to connect")
        # A frame on the page with a contact the truth agrees is pressing.
        deadline = time.monotonic() + a.timeout
        while True:
            if truth_task.done():
                truth_task.result()  # raises what went wrong
                raise RuntimeError("the truth client stopped")
            errors = await b.evaluate("vtpView.errors")
            if errors:
                raise RuntimeError(f"the page reports errors: {errors[:3]}")
            h = await b.evaluate(f"vtpView.heatmaps[{sid}] || null")
            t = truth.at(int(h["origin_ns"]), int(h["stamp_ns"])) if h else None
            span = await b.evaluate("Math.max(0, ...JSON.parse(document.getElementById('force-plot')"
                                    ".dataset.series || '[]').map(s => s.spanS))")
            if h and h["contacts"] and t and any(c.force_n >= a.min_force for c in t[2]) and span >= a.plot_span:
                await b.evaluate("vtpView.pause()")
                await b.evaluate("new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
                break
            if time.monotonic() > deadline:
                raise TimeoutError(f"no contact on sensor {sid} within {a.timeout} s "
                                   f"(page heatmaps: {await b.evaluate('Object.keys(vtpView.heatmaps)')}, "
                                   f"truth topic {truth.topic} of {truth.topics}, {len(truth.truth)} samples)")
            await asyncio.sleep(0.2)
        info = await b.evaluate(f"""(() => {{
            const c = document.querySelector('canvas.heatmap[data-sensor-id="{sid}"]');
            const p = document.getElementById('force-plot');
            const r = c.getBoundingClientRect(), q = p.getBoundingClientRect();
            return {{ heat: {{ x: r.x + scrollX, y: r.y + scrollY, w: r.width, h: r.height, d: {{ ...c.dataset }} }},
                     plot: {{ x: q.x + scrollX, y: q.y + scrollY, d: {{ ...p.dataset }} }},
                     shown: vtpView.heatmaps[{sid}], counts: vtpView.counts, decodeErrors: vtpView.decodeErrors,
                     errors: vtpView.errors, errorsText: document.getElementById('errors').textContent,
                     page: [document.documentElement.scrollWidth, document.documentElement.scrollHeight] }};
        }})()""")
        await asyncio.sleep(0.3)  # let the truth client catch up past the frame
        png = a.out or os.path.join(tempfile.gettempdir(), f"vtp_page_test_{os.getpid()}.png")
        shot = await b.send("Page.captureScreenshot", {
            "format": "png", "captureBeyondViewport": True,
            "clip": {"x": 0, "y": 0, "width": info["page"][0], "height": info["page"][1], "scale": 1}})
        with open(png, "wb") as f:
            f.write(base64.b64decode(shot["data"]))
        notes.append(f"screenshot: {png}")
        page_errors = b.page_errors()
    truth_task.cancel()

    img = read_png(png)
    hd, shown = info["heat"]["d"], info["shown"]
    rows, cols, cell, pitch = int(hd["rows"]), int(hd["cols"]), int(hd["cellPx"]), float(hd["pitchM"])
    if int(hd["stampNs"]) != int(shown["stamp_ns"]):
        failures.append(f"canvas shows stamp {hd['stampNs']}, vtpView says {shown['stamp_ns']}")
    t = truth.at(int(shown["origin_ns"]), int(shown["stamp_ns"]))
    c = max(t[2], key=lambda k: k.force_n)
    tx, ty = c.x_m / pitch, c.y_m / pitch
    hc, hr, (gx, gy), _ = hottest_cell(img, info["heat"], rows, cols, cell)
    notes.append(f"sensor {sid} ({shown['topic']}, {shown['unit']}) frame origin {shown['origin_ns']} ns; "
                 f"truth ({truth.topic}, origin {t[0]} ns): taxel ({tx:.2f}, {ty:.2f}), {c.force_n:.2f} N, "
                 f"orientation {c.orientation_rad:.2f} rad; hottest cell ({hc}, {hr}); hot-region centroid "
                 f"({gx:.2f}, {gy:.2f}); page contacts {shown['contacts']}")
    ok = abs(hc - tx) <= 1.0 and abs(hr - ty) <= 1.0
    if not ok:
        # An elongated (line) contact has a plateau of equally hot cells along its axis:
        # the hottest one lies on the axis, and the plateau's centroid at the centre.
        ux, uy = math.cos(c.orientation_rad), math.sin(c.orientation_rad)
        perp = abs(-(hc - tx) * uy + (hr - ty) * ux)
        ok = perp <= 1.0 and math.hypot(gx - tx, gy - ty) <= 1.5
        notes.append(f"hottest cell {perp:.2f} cells off the truth's axis")
    if not ok:
        failures.append(f"heatmap: hottest cell ({hc}, {hr}) is not where the truth is ({tx:.2f}, {ty:.2f})")

    pd = info["plot"]["d"]
    series = json.loads(pd["series"])
    px, py = info["plot"]["x"], info["plot"]["y"]
    x, y, w, h = (float(v) for v in pd["plotArea"].split(","))
    area = f"{px + x},{py + y},{w},{h}"
    counts = {s["name"]: trace_pixels(img, area, s["colour"]) for s in series if s["points"]}
    notes.append(f"force plot pixels per series: {counts}")
    if sum(n for name, n in counts.items() if name != "desired") < 40:
        failures.append(f"force plot: no finger trace in the plot area ({counts})")

    if info["errorsText"] or info["errors"] or page_errors:
        failures.append(f"page errors: #errors {info['errorsText']!r}, vtpView.errors {info['errors']}, "
                        f"DevTools {page_errors}")
    if info["decodeErrors"]:
        failures.append(f"payloads that did not decode: {info['decodeErrors']}")
    notes.append(f"messages decoded per topic: {info['counts']}")


def main():
    a = parse_args()
    if cdp.find_chromium() is None:
        print("SKIP: no chromium binary (apt-get install chromium, or set CHROMIUM)")
        return SKIP
    proc = None
    failures, notes = [], []
    try:
        if a.url:
            base_url = a.url
        else:
            port = free_port()
            cmd = [a.vtpipe, "run", a.graph, "--view", f"127.0.0.1:{port}", *a.run_arg]
            notes.append("server: " + " ".join(cmd))
            proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
            base_url = f"http://127.0.0.1:{port}/"
        wait_http(base_url, proc, 30)
        asyncio.run(run(a, base_url, failures, notes))
    except Exception as e:  # noqa: BLE001 - every problem is a test failure with its reason
        failures.append(f"{type(e).__name__}: {e}")
    finally:
        if proc is not None:
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
                try:
                    proc.wait(15)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait()
            err = proc.stderr.read().decode(errors="replace")
            if failures and err:
                notes.append("vtpipe stderr (tail):\n" + err[-2000:])
    for n in notes:
        print(n)
    for f in failures:
        print("FAIL:", f)
    print("PASS" if not failures else f"{len(failures)} check(s) failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
