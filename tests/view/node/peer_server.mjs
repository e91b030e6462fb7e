// The peer of the live view benchmark: a FoxgloveServer from @foxglove/ws-protocol on
// the `ws` package's WebSocketServer, serving the messages of messages_from_vtlog.py's
// file. It advertises the file's channels; once a client subscribed to all of them (or
// 300 ms after the last subscribe of a client that wants fewer), it sends every
// message, in file order, --repeat times, as fast as FoxgloveServer sends (it applies no
// backpressure of its own; --max-buffered-mb M pauses while a client has more than M MB
// unsent). Prints JSON lines: {"event":"listening","url"} then {"event":"sent",...}
// after each round.
//
//   node peer_server.mjs --messages MESSAGES.jsonl [--port 0] [--host 127.0.0.1]
//        [--repeat 1] [--max-buffered-mb 0] [--exit-after-send]

import fs from "node:fs";
import wsProtocol from "@foxglove/ws-protocol";
import { WebSocketServer } from "ws";
import { parseArgs } from "./foxglove_connect.mjs";

const { FoxgloveServer } = wsProtocol;

const USAGE = "usage: node peer_server.mjs --messages FILE [--port 0] [--host 127.0.0.1] [--repeat 1] [--max-buffered-mb 0] [--exit-after-send]";
const args = parseArgs(process.argv.slice(2), { messages: "", port: 0, host: "127.0.0.1", repeat: 1, maxBufferedMb: 0, exitAfterSend: false }, USAGE);
if (!args.messages) { console.error(USAGE); process.exit(2); }

const server = new FoxgloveServer({ name: "vtpipe-peer", capabilities: ["time"] });
const channelOf = new Map();  // topic -> channel id
const messages = [];           // {channel, time: BigInt, payload: Buffer}
for (const line of fs.readFileSync(args.messages, "utf8").split("\n")) {
  if (!line.trim()) continue;
  const m = JSON.parse(line);
  if (m.channel) channelOf.set(m.channel.topic, server.addChannel(m.channel));
  else {
    const channel = channelOf.get(m.topic);
    if (channel === undefined) { console.error(`${args.messages}: message on ${m.topic} before its channel line`); process.exit(2); }
    messages.push({ channel, time: BigInt(m.log_time_ns), payload: Buffer.from(m.payload, "base64") });
  }
}

const sockets = new Set();
const subscribed = new Set();  // channel ids with a subscriber
let sending = false;
let settle = null;
const wss = new WebSocketServer({ host: args.host, port: args.port, handleProtocols: (protocols) => server.handleProtocols(protocols) });
wss.on("listening", () => console.log(JSON.stringify({ event: "listening", url: `ws://${args.host}:${wss.address().port}`, channels: channelOf.size, messages: messages.length })));
wss.on("connection", (ws, req) => {
  sockets.add(ws);
  ws.on("close", () => sockets.delete(ws));
  server.handleConnection(ws, `${req.socket.remoteAddress}:${req.socket.remotePort}`);
});
server.on("error", (e) => console.error(`peer_server: ${e.message}`));
server.on("subscribe", (id) => {
  subscribed.add(id);
  clearTimeout(settle);
  if (subscribed.size === channelOf.size) send();
  else settle = setTimeout(send, 300);
});
server.on("unsubscribe", (id) => subscribed.delete(id));

const yieldToSockets = () => new Promise((resolve) => setImmediate(resolve));
const buffered = () => Math.max(0, ...[...sockets].map((ws) => ws.bufferedAmount));

async function send() {
  clearTimeout(settle);
  if (sending || subscribed.size === 0) return;
  sending = true;
  const limit = args.maxBufferedMb * 1e6;
  const start = process.hrtime.bigint();
  let sent = 0, bytes = 0;
  if (messages.length) server.broadcastTime(messages[0].time);
  for (let r = 0; r < args.repeat; r++) {
    for (let i = 0; i < messages.length; i++) {
      const m = messages[i];
      if (subscribed.has(m.channel)) {
        server.sendMessage(m.channel, m.time, m.payload);
        sent++; bytes += m.payload.length;
      }
      if (i % 1000 === 999) {
        await yieldToSockets();
        while (limit > 0 && buffered() > limit) await new Promise((resolve) => setTimeout(resolve, 1));
      }
    }
  }
  const seconds = Number(process.hrtime.bigint() - start) / 1e9;
  console.log(JSON.stringify({ event: "sent", messages: sent, bytes, repeat: args.repeat, seconds }));
  sending = false;
  if (args.exitAfterSend) {
    while (buffered() > 0) await new Promise((resolve) => setTimeout(resolve, 5));
    process.exit(0);
  }
}

for (const sig of ["SIGINT", "SIGTERM"]) process.on(sig, () => process.exit(0));
