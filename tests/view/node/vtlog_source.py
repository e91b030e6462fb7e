"""Shared by expect_from_vtlog.py and messages_from_vtlog.py: the repo's Python reader
(python/vtpipe, from this source tree) and the live view's naming of a stream."""

import os
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "python"))

import vtpipe  # noqa: E402  (after the path is set)

RECORD_HEADER_BYTES = 24  # docs/vtlog.md: a record's payload follows its 24-byte header


def topic_of(stream):
    """The live view's topic of a recorded stream: "stage.port" -> "/stage/port"."""
    stage, _, port = stream.partition(".")
    return f"/{stage}/{port}"


def raw_records(path):
    """(stream, type, stamp_ns, message, payload bytes) of every record, in file order."""
    log = vtpipe.Log(path)
    types = {name: type_name for _, name, type_name in log.channels}
    with open(path, "rb") as f:
        data = f.read()
    for rec, offset in zip(log.records(), log.offsets().tolist()):
        at = offset + RECORD_HEADER_BYTES
        n = int.from_bytes(data[offset + 16:offset + 20], "little")
        yield rec.stream, types.get(rec.stream), rec.stamp_ns, rec.message, data[at:at + n]
    log.close()
