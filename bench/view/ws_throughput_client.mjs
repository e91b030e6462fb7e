// Throughput of a Foxglove WebSocket server (foxglove.websocket.v1) as the official
// FoxgloveClient receives it: connects, subscribes to every advertised channel, counts
// message-data frames and their payload bytes for --duration-s (or until no message came
// for --idle-stop-s after the first), and prints one JSON line. Rates are over the span
// from the first message to the last. --decode also decodes each message from its
// channel's schema (protobufjs), to measure a client that reads what it gets.
//
//   node bench/view/ws_throughput_client.mjs --url ws://127.0.0.1:8765 [--duration-s 5]
//        [--idle-stop-s 2] [--decode]
//
// Uses the packages of tests/view/node (tests/view/node/install.sh installs them).

import { bytesOf, connect, decoderFor, parseArgs } from "../../tests/view/node/foxglove_connect.mjs";

const USAGE = "usage: node ws_throughput_client.mjs --url ws://HOST:PORT [--duration-s 5] [--idle-stop-s 2] [--decode]";
const args = parseArgs(process.argv.slice(2), { url: "", durationS: 5, idleStopS: 2, decode: false }, USAGE);
if (!args.url) { console.error(USAGE); process.exit(2); }

const now = () => Number(process.hrtime.bigint()) / 1e9;
const { client } = connect(args.url);
const decoders = new Map();  // subscription id -> decoder (with --decode)
let server = null, channels = 0, messages = 0, bytes = 0, first = 0, last = 0, subscribedAt = 0;
let idleTimer = null;

function report(reason) {
  const span = messages > 1 ? last - first : 0;
  console.log(JSON.stringify({
    url: args.url, server, channels, decode: args.decode, stop: reason,
    messages, bytes, span_s: +span.toFixed(6),
    messages_per_s: span > 0 ? +(messages / span).toFixed(1) : null,
    mb_per_s: span > 0 ? +(bytes / span / 1e6).toFixed(3) : null,
    first_message_after_s: messages ? +(first - subscribedAt).toFixed(6) : null,
  }));
  client.close();
  process.exit(messages > 0 ? 0 : 1);
}

const deadline = setTimeout(() => report("duration"), args.durationS * 1000);
client.on("error", (e) => { console.error(`ws_throughput_client: ${args.url}: ${e.message ?? e}`); process.exit(1); });
client.on("close", () => { if (messages) report("closed"); else { console.error(`ws_throughput_client: ${args.url}: closed before any message`); process.exit(1); } });
client.on("serverInfo", (info) => { server = info.name; });
client.on("advertise", (list) => {
  for (const channel of list) {
    const id = client.subscribe(channel.id);
    if (args.decode) decoders.set(id, decoderFor(channel));
    channels++;
  }
  if (!subscribedAt) subscribedAt = now();
});
client.on("message", ({ subscriptionId, data }) => {
  last = now();
  if (!messages) first = last;
  messages++;
  bytes += data.byteLength;
  if (args.decode) decoders.get(subscriptionId).decode(bytesOf(data));
  if (args.idleStopS > 0 && (messages & 255) === 1) {
    clearTimeout(idleTimer);
    idleTimer = setTimeout(function check() {
      const idle = now() - last;
      if (idle >= args.idleStopS) { clearTimeout(deadline); report("idle"); }
      else idleTimer = setTimeout(check, (args.idleStopS - idle) * 1000 + 1);
    }, args.idleStopS * 1000);
  }
});
