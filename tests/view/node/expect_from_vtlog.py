#!/usr/bin/python3
"""Writes the expectation file of client_test.mjs from a .vtlog: one JSON object a line,
{stream, topic, type, seq, stamp_ns, message}, in file order; `message` is
MessageToDict(preserving_proto_field_name=True) (64-bit integers as strings, enums as
names, bytes as base64); `seq` is header.seq (null for a message without a header).

    /usr/bin/python3 expect_from_vtlog.py RUN.vtlog > EXPECT.jsonl
"""

import argparse
import json
import sys

from google.protobuf.json_format import MessageToDict

from vtlog_source import raw_records, topic_of


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("vtlog")
    ap.add_argument("--streams", help="comma-separated stage.port list (default: all)")
    args = ap.parse_args()
    only = set(args.streams.split(",")) if args.streams else None
    out = sys.stdout
    n = 0
    for stream, type_name, stamp, message, _ in raw_records(args.vtlog):
        if only is not None and stream not in only:
            continue
        if isinstance(message, bytes):
            sys.exit(f"{args.vtlog}: a record of {stream} does not decode")
        has_header = "header" in message.DESCRIPTOR.fields_by_name
        line = {"stream": stream, "topic": topic_of(stream), "type": type_name,
                "seq": str(message.header.seq) if has_header else None, "stamp_ns": stamp,
                "message": MessageToDict(message, preserving_proto_field_name=True)}
        out.write(json.dumps(line, separators=(",", ":")) + "\n")
        n += 1
    print(f"expect_from_vtlog: {n} messages", file=sys.stderr)


if __name__ == "__main__":
    main()
