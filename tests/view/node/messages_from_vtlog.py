#!/usr/bin/python3
"""Writes the message file peer_server.mjs serves, from a .vtlog: JSON lines, first one
{"channel": {topic, encoding, schemaName, schemaEncoding, schema}} per stream (schema:
base64 of the recording's FileDescriptorSet, as the live view advertises it), then one
{topic, log_time_ns, payload} per record in file order (payload: base64 of the record's
protobuf bytes, log_time_ns: the record's stamp).

    /usr/bin/python3 messages_from_vtlog.py RUN.vtlog > MESSAGES.jsonl
"""

import argparse
import base64
import json
import sys

from vtlog_source import raw_records, topic_of, vtpipe


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("vtlog")
    ap.add_argument("--streams", help="comma-separated stage.port list (default: all)")
    args = ap.parse_args()
    only = set(args.streams.split(",")) if args.streams else None
    log = vtpipe.Log(args.vtlog)
    schema = base64.b64encode(log.descriptor_set).decode()
    out = sys.stdout
    for _, stream, type_name in log.channels:
        if only is None or stream in only:
            channel = {"topic": topic_of(stream), "encoding": "protobuf",
                       "schemaName": type_name, "schemaEncoding": "protobuf", "schema": schema}
            out.write(json.dumps({"channel": channel}) + "\n")
    log.close()
    n = 0
    for stream, _, stamp, _, payload in raw_records(args.vtlog):
        if only is None or stream in only:
            line = {"topic": topic_of(stream), "log_time_ns": stamp,
                    "payload": base64.b64encode(payload).decode()}
            out.write(json.dumps(line, separators=(",", ":")) + "\n")
            n += 1
    print(f"messages_from_vtlog: {n} messages", file=sys.stderr)


if __name__ == "__main__":
    main()
