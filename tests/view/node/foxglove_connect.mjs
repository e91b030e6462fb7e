// The parts client_test.mjs and bench/view/ws_throughput_client.mjs share: a
// FoxgloveClient on the `ws` package's WebSocket, and decoders built from advertised
// schemas (protobuf: a base64 FileDescriptorSet read with protobufjs' descriptor
// extension, one Root per distinct set; json: JSON.parse).

import wsProtocol from "@foxglove/ws-protocol";
import protobuf from "protobufjs";
import "protobufjs/ext/descriptor.js";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;

export function connect(url) {
  const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  return { ws, client: new FoxgloveClient({ ws }) };
}

const roots = new Map();  // base64 schema -> protobuf.Root

// {kind: "protobuf", type, decode(bytes)} or {kind: "json", decode(bytes)}; throws with a
// message naming the channel when its schema cannot be used.
export function decoderFor(channel) {
  const what = `channel ${channel.id} ${channel.topic} (${channel.schemaName})`;
  if (channel.encoding === "protobuf") {
    if (channel.schemaEncoding && channel.schemaEncoding !== "protobuf") {
      throw new Error(`${what}: schemaEncoding ${channel.schemaEncoding}, expected protobuf`);
    }
    let root = roots.get(channel.schema);
    if (!root) {
      try {
        root = protobuf.Root.fromDescriptor(Buffer.from(channel.schema, "base64"));
      } catch (e) {
        throw new Error(`${what}: schema is not a FileDescriptorSet: ${e.message}`);
      }
      roots.set(channel.schema, root);
    }
    let type;
    try {
      type = root.lookupType(channel.schemaName);
    } catch (e) {
      throw new Error(`${what}: the advertised schema has no message ${channel.schemaName}`);
    }
    return { kind: "protobuf", type, decode: (bytes) => type.decode(bytes) };
  }
  if (channel.encoding === "json") {
    const text = new TextDecoder();
    return { kind: "json", decode: (bytes) => JSON.parse(text.decode(bytes)) };
  }
  throw new Error(`${what}: encoding ${channel.encoding} is not protobuf or json`);
}

export function bytesOf(dataView) {
  return new Uint8Array(dataView.buffer, dataView.byteOffset, dataView.byteLength);
}

// --name value / --flag arguments into an object; unknown names are an error.
export function parseArgs(argv, spec, usage) {
  const out = { ...spec };
  for (let i = 0; i < argv.length; i++) {
    const key = argv[i].replace(/^--/, "").replace(/-([a-z])/g, (_, c) => c.toUpperCase());
    if (!argv[i].startsWith("--") || !(key in spec)) {
      console.error(`unknown argument ${argv[i]}\n${usage}`);
      process.exit(2);
    }
    if (typeof spec[key] === "boolean") out[key] = true;
    else if (i + 1 < argv.length) out[key] = typeof spec[key] === "number" ? Number(argv[++i]) : argv[++i];
    else { console.error(`${argv[i]} needs a value\n${usage}`); process.exit(2); }
  }
  return out;
}
