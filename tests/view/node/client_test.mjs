// Checks a live view server (Foxglove WebSocket protocol, foxglove.websocket.v1) with
// the official FoxgloveClient: serverInfo (a name, the "time" capability), then it
// subscribes to every advertised channel, decodes every message from the advertised
// schema with protobufjs, and compares each protobuf vtp.v1 channel's messages with the
// expectation file (expect_from_vtlog.py of the same run's recording): equal values, in
// order, no gap in header.seq, for every stream of the file.
//
//   node client_test.mjs --url ws://127.0.0.1:8765 --expect EXPECT.jsonl [--timeout-s 60]
//        [--allow-late-start]   (a stream may start past its first expected message)
//
// Exit 0 once every expected message arrived; 1 on the first mismatch (naming stream,
// seq and field), on a stream that never arrives, or on timeout; 2 on bad arguments.

import fs from "node:fs";
import { bytesOf, connect, decoderFor, parseArgs } from "./foxglove_connect.mjs";
import { compareMessage, toPlain } from "./proto_compare.mjs";

const USAGE = "usage: node client_test.mjs --url ws://HOST:PORT --expect EXPECT.jsonl [--timeout-s 60] [--allow-late-start]";
const args = parseArgs(process.argv.slice(2), { url: "", expect: "", timeoutS: 60, allowLateStart: false }, USAGE);
if (!args.url || !args.expect) { console.error(USAGE); process.exit(2); }

function fail(text) {
  console.error(`client_test: FAIL: ${text}`);
  process.exit(1);
}

// topic -> {stream, type, items: [{seq: BigInt|null, message}], next, received}
const expected = new Map();
for (const line of fs.readFileSync(args.expect, "utf8").split("\n")) {
  if (!line.trim()) continue;
  const e = JSON.parse(line);
  if (!expected.has(e.topic)) expected.set(e.topic, { stream: e.stream, type: e.type, items: [], next: null, received: 0 });
  expected.get(e.topic).items.push({ seq: e.seq == null ? null : BigInt(e.seq), message: e.message });
}
if (expected.size === 0) fail(`${args.expect} holds no message`);
let missing = expected.size;  // streams whose last expected message has not arrived

const { client } = connect(args.url);
let serverInfo = null;
const subscriptions = new Map();  // subscription id -> {channel, decoder, count}
let decodedOther = 0;  // messages decoded on channels the file does not cover

const timer = setTimeout(() => {
  const lines = [];
  for (const [topic, s] of expected) {
    if (s.next !== null && s.next >= s.items.length) continue;
    const advertised = [...subscriptions.values()].some((x) => x.channel.topic === topic);
    lines.push(!advertised ? `stream ${s.stream}: never arrived (no channel ${topic} advertised)`
      : s.received === 0 ? `stream ${s.stream}: never arrived (channel ${topic} advertised, no message)`
      : `stream ${s.stream}: ${s.next} of ${s.items.length} expected messages arrived (next seq ${s.items[s.next].seq})`);
  }
  fail(`timeout after ${args.timeoutS} s${serverInfo ? "" : " (no serverInfo)"}:\n  ${lines.join("\n  ")}`);
}, args.timeoutS * 1000);

client.on("error", (e) => fail(`${args.url}: ${e.message ?? e}`));
client.on("close", (e) => { if (missing > 0) fail(`${args.url}: connection closed (code ${e.code}) with ${missing} stream(s) incomplete`); });
client.on("status", (s) => console.error(`client_test: server status (level ${s.level}): ${s.message}`));
client.on("serverInfo", (info) => {
  if (typeof info.name !== "string" || !info.name) fail(`serverInfo has no name: ${JSON.stringify(info)}`);
  if (!Array.isArray(info.capabilities) || !info.capabilities.includes("time")) {
    fail(`serverInfo capabilities ${JSON.stringify(info.capabilities)} lack "time"`);
  }
  serverInfo = info;
});
client.on("advertise", (channels) => {
  if (!serverInfo) fail("advertise before serverInfo");
  for (const channel of channels) {
    let decoder;
    try { decoder = decoderFor(channel); } catch (e) { fail(e.message); }
    const s = expected.get(channel.topic);
    if (s && channel.schemaName !== s.type) fail(`stream ${s.stream}: channel ${channel.topic} advertises ${channel.schemaName}, the recording has ${s.type}`);
    subscriptions.set(client.subscribe(channel.id), { channel, decoder, count: 0 });
  }
});
client.on("message", ({ subscriptionId, data }) => {
  const sub = subscriptions.get(subscriptionId);
  if (!sub) fail(`message on unknown subscription ${subscriptionId}`);
  let message;
  try { message = sub.decoder.decode(bytesOf(data)); } catch (e) {
    fail(`channel ${sub.channel.topic} (${sub.channel.schemaName}): message ${sub.count} does not decode: ${e.message}`);
  }
  sub.count++;
  const s = expected.get(sub.channel.topic);
  if (!s || sub.decoder.kind !== "protobuf" || !sub.channel.schemaName.startsWith("vtp.v1.")) { decodedOther++; return; }
  s.received++;
  // header.seq as Python reads it: 0 when the header or its seq is absent.
  const seq = sub.decoder.type.fields.header ? BigInt(String(message.header?.seq ?? 0)) : null;
  if (s.next === null) {  // the stream's first message: where it starts in the file
    s.next = seq === null ? 0 : s.items.findIndex((it) => it.seq === seq);
    if (s.next < 0) fail(`stream ${s.stream}: first message has seq ${seq}, not in the recording`);
    s.start = s.next;
    if (s.next > 0 && !args.allowLateStart) fail(`stream ${s.stream}: first message has seq ${seq}, expected seq ${s.items[0].seq} (${s.next} missing at the start)`);
  }
  if (s.next >= s.items.length) return;  // past the recording's end
  const want = s.items[s.next];
  if (seq !== want.seq) fail(`stream ${s.stream}: got seq ${seq}, expected seq ${want.seq} (${seq > want.seq ? "gap" : "out of order or repeated"})`);
  const diff = compareMessage(sub.decoder.type, want.message, toPlain(sub.decoder.type, message));
  if (diff) fail(`stream ${s.stream} seq ${want.seq} (message ${s.next}) field ${diff.field}: expected ${diff.expected}, got ${diff.actual}`);
  if (++s.next === s.items.length && --missing === 0) finish();
});

function finish() {
  clearTimeout(timer);
  let n = 0, late = 0;
  for (const s of expected.values()) { n += s.items.length - s.start; late += s.start; }
  console.log(JSON.stringify({ ok: true, server: serverInfo.name, streams: expected.size, messages_compared: n,
    missing_at_start: late,
    channels: subscriptions.size, other_messages_decoded: decodedOther }));
  client.close();
  process.exit(0);
}
