// The live view's client: connects to the graph's foxglove.websocket.v1 server (the
// host that served this page, or ?ws=ws://host:port), subscribes to the channels it
// shows, decodes their protobuf payloads with protobuf.js and draws with draw.js.
"use strict";

(function () {
  const { Registry, base64ToBytes } = window.VtpProtobuf;
  const D = window.VtpDraw;
  const $ = (id) => document.getElementById(id);
  const WINDOW_S = 10;  // force plot span
  const STALE_NS = 1e9; // a source silent this long gives way to another

  // What tests (and curious people) can read: window.vtpView.
  const view = window.vtpView = {
    url: "", connected: false, connections: 0, serverInfo: null,
    channels: {},        // channel id -> advertised channel
    subscribed: {},      // topic -> subscription id
    counts: {},          // topic -> messages decoded
    decodeErrors: {},    // topic -> payloads that did not decode
    errors: [], lastError: null,
    statuses: [],        // the server's status messages (last 20)
    heatmaps: {},        // sensor id -> { topic, unit, stamp_ns (exact, a string), rows, cols, contacts }
    paused: false,
    pause() { view.paused = true; $("pause").classList.add("on"); },
    resume() { view.paused = false; $("pause").classList.remove("on"); },
  };

  function recordError(text) {
    view.errorCount = (view.errorCount || 0) + 1;
    if (view.errors.length < 100) view.errors.push(text);
    view.lastError = text;
    const box = $("errors");
    if (view.errors.length <= 20) box.textContent += (box.textContent ? "\n" : "") + text;
  }
  window.onerror = (msg, src, line, col, err) => {
    recordError(`${msg} (${(src || "").split("/").pop()}:${line}:${col})${err && err.stack ? "\n" + err.stack : ""}`);
  };
  window.addEventListener("unhandledrejection", (e) => recordError(`unhandled rejection: ${e.reason}`));

  // ---- state built from messages --------------------------------------------------
  const HANDLED = new Set(["vtp.v1.TactileFrame", "vtp.v1.ContactSet", "vtp.v1.GripperCommand",
    "vtp.v1.PhaseEvent", "vtp.v1.Stats", "vtp.v1.MarkerPose", "vtp.v1.TrackedPatches",
    "foxglove.CompressedImage"]);
  const registries = new Map();  // schema (base64) -> Registry
  let phaseRegistry = null;      // to name FusionPhase values
  const sensors = new Map();     // sensor id -> { frame, frameTopic, contacts, contactsTopic, heatmap }
  const cameras = new Map();     // image topic -> { view, frameId, pending, index }
  const overlays = { markers: new Map(), patches: new Map() };  // camera id -> message
  const force = { fingers: new Map(), desired: [], phases: [], fromContacts: false, tNow: 0 };
  let stats = null, statsDirty = false;
  let timeNs = null;

  // Stamps are int64 ns, UTC in a real-time run (~1.8e18): as JS numbers they would lose
  // their last digits, so the page keeps each as ns after the first stamp it saw (exact
  // for 104 days) and hands out exact decimal strings (vtpView).
  let firstStampNs = null;  // BigInt
  const nsAfterFirst = (v) => {
    const ns = BigInt(String(v));
    if (firstStampNs === null) firstStampNs = ns;
    return Number(ns - firstStampNs);
  };
  const stampOf = (m) => (m.header ? nsAfterFirst(m.header.stamp_ns) : 0);
  const exactNs = (v) => (v === undefined || v === null ? "0" : String(v));
  const secondsOf = (ns) => Number(ns) / 1e9;

  // Whether a message from `topic` may replace the current source `cur` (one source per
  // sensor, so two channels carrying the same sensor do not interleave).
  function takes(cur, curTopic, topic, stamp) {
    return !cur || curTopic === topic || stamp - stampOf(cur) > STALE_NS || stamp < stampOf(cur) - STALE_NS;
  }

  function sensor(id) {
    let s = sensors.get(id);
    if (!s) {
      s = { frame: null, frameTopic: "", contacts: null, contactsTopic: "", heatmap: null, dirty: false };
      sensors.set(id, s);
    }
    return s;
  }

  function pushPoint(list, t, v) {
    if (list.length && t < list[list.length - 1][0] - 1) list.length = 0;  // time went back: restart
    list.push([t, v]);
    const cut = t - WINDOW_S - 2;
    let k = 0;
    while (k < list.length && list[k][0] < cut) k++;
    if (k > 256) list.splice(0, k);
  }

  function setPhase(t, phase) {
    const p = force.phases;
    if (p.length && t < p[p.length - 1].t - 1) p.length = 0;
    if (p.length && p[p.length - 1].phase === phase) return;
    const name = phaseRegistry ? phaseRegistry.enumName("vtp.v1.FusionPhase", phase).replace(/^FUSION_PHASE_/, "") : String(phase);
    p.push({ t, phase, name });
    while (p.length > 2 && p[1].t < t - WINDOW_S - 2) p.shift();
  }

  function fingerSeries(id) {
    let f = force.fingers.get(id);
    if (!f) { f = { points: [], topic: "", last: 0 }; force.fingers.set(id, f); }
    return f;
  }

  const handlers = {
    "vtp.v1.TactileFrame"(m, topic) {
      const s = sensor(m.sensor_id), t = stampOf(m), cur = s.frame;
      const fresh = cur && t - stampOf(cur) <= STALE_NS && t >= stampOf(cur) - STALE_NS;
      if (fresh && cur.unit === 1 && m.unit !== 1) return;  // pressure wins over raw counts
      if (cur && m.unit === cur.unit && !takes(cur, s.frameTopic, topic, t)) return;
      s.frame = m; s.frameTopic = topic; s.dirty = true;
    },
    "vtp.v1.ContactSet"(m, topic) {
      const s = sensor(m.sensor_id), t = stampOf(m);
      if (!takes(s.contacts, s.contactsTopic, topic, t)) return;
      s.contacts = m; s.contactsTopic = topic; s.dirty = true;
      force.fromContacts = true;
      const f = fingerSeries(m.sensor_id);
      pushPoint(f.points, secondsOf(t), m.contacts.reduce((a, c) => a + c.force_n, 0));
      force.tNow = Math.max(force.tNow, secondsOf(t));
    },
    "vtp.v1.GripperCommand"(m) {
      const t = secondsOf(stampOf(m));
      pushPoint(force.desired, t, m.desired_force_n);
      if (!force.fromContacts) {
        m.finger_force_n.forEach((v, i) => pushPoint(fingerSeries(i).points, t, v));
      }
      setPhase(t, m.phase);
      force.tNow = Math.max(force.tNow, t);
    },
    "vtp.v1.PhaseEvent"(m) {
      const t = exactNs(m.time_ns) !== "0" ? nsAfterFirst(m.time_ns) : stampOf(m);
      setPhase(secondsOf(t), m.to);
    },
    "vtp.v1.Stats"(m) { stats = m; statsDirty = true; },
    "vtp.v1.MarkerPose"(m) {
      // A pose without markers (e.g. the plant's truth pose) does not hide a detector's
      // markers of the same camera that are less than a second old.
      const cur = overlays.markers.get(m.camera_id), now = performance.now();
      if (!m.markers.length && cur && cur.markers.length && now - cur.receivedMs < 1000) return;
      m.receivedMs = now;
      overlays.markers.set(m.camera_id, m);
    },
    "vtp.v1.TrackedPatches"(m) { overlays.patches.set(m.camera_id, m); },
    "foxglove.CompressedImage"(m, topic) {
      let cam = cameras.get(topic);
      if (!cam) {
        cam = { view: new D.CameraView($("cameras"), topic), frameId: "", pending: null, loading: false };
        cameras.set(topic, cam);
        [...cameras.keys()].sort().forEach((k, i) => { cameras.get(k).index = i; });
      }
      cam.frameId = m.frame_id;
      cam.pending = m;
      if (!cam.loading) loadImage(cam);
    },
  };

  // Decodes the newest pending JPEG/PNG of a camera through a Blob URL (one at a time).
  function loadImage(cam) {
    const m = cam.pending;
    cam.pending = null;
    if (!m) return;
    cam.loading = true;
    const type = /png/i.test(m.format) ? "image/png" : "image/jpeg";
    const url = URL.createObjectURL(new Blob([m.data], { type }));
    const img = new Image();
    const done = () => { URL.revokeObjectURL(url); cam.loading = false; loadImage(cam); };
    img.onload = () => { cam.view.setImage(img); cam.dirty = true; done(); };
    img.onerror = () => { view.decodeErrors[cam.view.title.textContent] = (view.decodeErrors[cam.view.title.textContent] || 0) + 1; done(); };
    img.src = url;
  }

  // ---- drawing, once per animation frame ------------------------------------------
  // The overlay of a camera image: by camera id when the image's frame_id is
  // "camera_<id>" (as the view stage names them), else by a pose whose header.frame_id is
  // the image's, else by the image topic's rank.
  function overlayFor(map, cam) {
    const id = /^camera_(\d+)$/.exec(cam.frameId || "");
    if (id) return map.get(Number(id[1])) || null;
    for (const m of map.values()) if (cam.frameId && m.header && m.header.frame_id === cam.frameId) return m;
    return map.get(cam.index) || null;
  }

  function render() {
    requestAnimationFrame(render);
    if (view.paused) return;
    try {
      for (const [id, s] of [...sensors].sort((a, b) => a[0] - b[0])) {
        if (!s.dirty || !s.frame) continue;
        s.dirty = false;
        if (!s.heatmap) s.heatmap = new D.Heatmap($("heatmaps"), id);
        s.heatmap.draw(s.frame, s.contacts, s.frameTopic);
        view.heatmaps[id] = {
          topic: s.frameTopic, unit: s.frame.unit === 1 ? "pressure" : "raw",
          stamp_ns: exactNs(s.frame.header && s.frame.header.stamp_ns),
          origin_ns: exactNs(s.frame.header && s.frame.header.origin_ns),
          rows: s.frame.rows, cols: s.frame.cols, pitch_m: s.frame.pitch_m,
          contacts: s.contacts ? s.contacts.contacts.map((c) => ({ x_m: c.x_m, y_m: c.y_m, force_n: c.force_n })) : [],
          contacts_stamp_ns: exactNs(s.contacts && s.contacts.header && s.contacts.header.stamp_ns),
        };
      }
      for (const cam of cameras.values()) cam.view.draw(overlayFor(overlays.markers, cam), overlayFor(overlays.patches, cam));
      drawForce();
      if (statsDirty && stats) {
        statsDirty = false;
        D.drawStats($("stats-stages"), $("stats-edges"), stats);
        $("stats-elapsed").textContent = `${stats.graph} · ${stats.clock} · ${stats.elapsed_s.toFixed(1)} s` +
          (stats.failure ? ` · FAILED in ${stats.failure.stage}: ${stats.failure.message}` : "");
        $("graph-name").textContent = stats.graph;
      }
      if (timeNs !== null) {  // the server's time: wall clock (ns since the epoch) or graph time
        $("clock").textContent = timeNs > 1e17
          ? new Date(Number(timeNs / 1000000n)).toLocaleTimeString()
          : `t = ${(Number(timeNs) / 1e9).toFixed(2)} s`;
      }
    } catch (e) {
      recordError(`render: ${e && e.stack ? e.stack : e}`);
    }
  }

  const FINGER_COLOURS = ["#ff7f0e", "#17becf", "#d62728", "#9467bd"];
  function drawForce() {
    // The desired force first, so that the finger traces are drawn over it.
    const series = force.desired.length ? [{ name: "desired", colour: "#e0e0e0", dashed: true, points: force.desired }] : [];
    series.push(...[...force.fingers].sort((a, b) => a[0] - b[0]).map(([id, f], i) => ({
      name: force.fromContacts ? `sensor ${id}` : `finger ${id + 1}`, colour: FINGER_COLOURS[i % 4], points: f.points,
    })));
    D.drawForcePlot($("force-plot"), series, force.phases, force.tNow, WINDOW_S);
    const legend = series.map((s) => `<span><i style="background:${s.colour}"></i>${s.name}</span>`).join("");
    if (legend !== drawForce.legend) { $("force-legend").innerHTML = legend; drawForce.legend = legend; }
  }

  // ---- the connection ---------------------------------------------------------------
  function serverUrl() {
    const q = new URLSearchParams(location.search).get("ws");
    if (q) return q;
    return (location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/";
  }

  let ws = null, nextSub = 1;
  const subs = new Map();  // subscription id -> channel

  function setConn(up, text) {
    view.connected = up;
    const c = $("conn");
    c.className = "conn " + (up ? "up" : "down");
    c.textContent = text;
  }

  function registryFor(ch) {
    let r = registries.get(ch.schema);
    if (!r) {
      r = Registry.fromDescriptorSet(base64ToBytes(ch.schema));
      registries.set(ch.schema, r);
    }
    if (!phaseRegistry && r.enums.has("vtp.v1.FusionPhase")) phaseRegistry = r;
    return r;
  }

  function onAdvertise(channels) {
    const wanted = [];
    for (const ch of channels) {
      view.channels[ch.id] = ch;
      if (ch.encoding !== "protobuf" || !HANDLED.has(ch.schemaName) || view.subscribed[ch.topic]) continue;
      try {
        ch.registry = registryFor(ch);
        if (!ch.registry.has(ch.schemaName)) throw new Error(`schema has no ${ch.schemaName}`);
      } catch (e) {
        recordError(`channel ${ch.topic}: ${e.message}`);
        continue;
      }
      const id = nextSub++;
      subs.set(id, ch);
      view.subscribed[ch.topic] = id;
      wanted.push({ id, channelId: ch.id });
    }
    if (wanted.length) ws.send(JSON.stringify({ op: "subscribe", subscriptions: wanted }));
  }

  function onUnadvertise(ids) {
    for (const id of ids) {
      const ch = view.channels[id];
      delete view.channels[id];
      if (!ch) continue;
      for (const [sid, c] of subs) if (c.id === id) subs.delete(sid);
      delete view.subscribed[ch.topic];
    }
  }

  function onText(text) {
    const m = JSON.parse(text);
    switch (m.op) {
      case "serverInfo":
        view.serverInfo = m;
        if (m.metadata && m.metadata.graph) $("graph-name").textContent = m.metadata.graph;
        break;
      case "advertise": onAdvertise(m.channels || []); break;
      case "unadvertise": onUnadvertise(m.channelIds || []); break;
      case "status":
        view.statuses.push(m);
        if (view.statuses.length > 20) view.statuses.shift();
        $("status-line").textContent = `server ${["info", "warning", "error"][m.level] || m.level}: ${m.message}`;
        break;
      default: break;  // other ops (parameters, services, ...) are not used
    }
  }

  function onBinary(buf) {
    const dv = new DataView(buf);
    const op = dv.getUint8(0);
    if (op === 0x02 && buf.byteLength >= 9) { timeNs = dv.getBigUint64(1, true); return; }
    if (op !== 0x01 || buf.byteLength < 13) return;
    const ch = subs.get(dv.getUint32(1, true));
    if (!ch) return;  // unsubscribed meanwhile
    let m;
    try {
      m = ch.registry.decode(ch.schemaName, new Uint8Array(buf, 13));
    } catch (e) {
      view.decodeErrors[ch.topic] = (view.decodeErrors[ch.topic] || 0) + 1;
      view.lastError = `${ch.topic}: ${e.message}`;
      return;
    }
    view.counts[ch.topic] = (view.counts[ch.topic] || 0) + 1;
    handlers[ch.schemaName](m, ch.topic);
  }

  function connect() {
    view.url = serverUrl();
    setConn(false, `connecting to ${view.url}…`);
    try {
      ws = new WebSocket(view.url, ["foxglove.websocket.v1"]);
    } catch (e) {
      recordError(`cannot open ${view.url}: ${e.message}`);
      return;
    }
    ws.binaryType = "arraybuffer";
    ws.onopen = () => { view.connections++; setConn(true, `connected · ${view.url}`); };
    ws.onmessage = (e) => {
      try {
        if (typeof e.data === "string") onText(e.data); else onBinary(e.data);
      } catch (err) {
        recordError(`message: ${err && err.stack ? err.stack : err}`);
      }
    };
    ws.onclose = () => {
      subs.clear();
      view.subscribed = {};
      view.channels = {};
      setConn(false, "disconnected, retrying…");
      setTimeout(connect, 1000);
    };
  }

  $("pause").addEventListener("click", () => (view.paused ? view.resume() : view.pause()));
  connect();
  requestAnimationFrame(render);
})();
