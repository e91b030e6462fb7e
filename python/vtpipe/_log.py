"""Reading .vtlog recordings (docs/vtlog.md) the way record/log_reader.cpp does."""

import mmap
import os
import struct
import time
from collections import namedtuple
from dataclasses import dataclass

import numpy as np

from . import _crc32c, _schema

MAGIC = b"VTLOG\r\n\x1a"
FORMAT_VERSION = 1
SYNC = b"\xa5VTR"
_SYNC_U32 = struct.unpack("<I", SYNC)[0]
HEADER_PREFIX_BYTES = 20
MAX_HEADER_BYTES = 64 << 20
MAX_PAYLOAD_BYTES = 64 << 20
RECORD_HEADER_BYTES = 24
_BATCH = 1 << 18  # records whose CRCs are checked together

_MARK_AND_LENGTH = struct.Struct("<I12xI").unpack_from
_U16 = struct.Struct("<H").unpack_from
_U32 = struct.Struct("<I").unpack_from

_VALID, _BAD_MARKER, _BAD_LENGTH, _CUT_SHORT, _BAD_CRC = range(5)


class LogError(Exception):
    """A recording that cannot be read: names the file and the byte offset, worded as the
    C++ LogError ("FILE: offset N: what")."""

    def __init__(self, file, offset, what):
        super().__init__(f"{file}: offset {offset}: {what}")
        self.file = file
        self.offset = offset
        self.what = what


@dataclass(frozen=True)
class Damage:
    """Bytes [offset, offset + bytes) that were skipped, and why (LogReader::damage())."""

    offset: int
    bytes: int
    reason: str
    at_tail: bool

    def __str__(self):
        tail = " (tail)" if self.at_tail else ""
        return f"offset {self.offset}: {self.bytes} bytes{tail}: {self.reason}"


@dataclass(frozen=True)
class Stream:
    """One channel of the header, with what the file holds of it."""

    id: int
    name: str
    type: str
    count: int
    bytes: int
    first_stamp_ns: object  # int, or None when the stream has no record
    last_stamp_ns: object


_YEAR_2000_NS = 946_684_800_000_000_000


def _clock_of(first_ns):
    """'UTC from 2026-12-23T22:40:01.123456789Z' for the stamps of a real-time run (after
    2000-01-01), else 'graph time (a simulated or replayed run)', as `vtpipe log info`."""
    if first_ns < _YEAR_2000_NS:
        return "graph time (a simulated or replayed run)"
    seconds, ns = divmod(first_ns, 1_000_000_000)
    day = time.strftime("%Y-%m-%dT%H:%M:%S", time.gmtime(seconds))
    return f"UTC from {day}.{ns:09d}Z"


Record = namedtuple("Record", "stream stamp_ns message")
Record.__doc__ = "One record: its stream (\"stage.port\"), its stamp and the decoded message."


def _hex(b):
    return " ".join(f"{x:02x}" for x in b)


class Log:
    """A .vtlog recording, opened and indexed: the header is read and every record's
    sync marker, length and CRC-32C are checked at open, so `damage` and `streams` are
    known at once. Messages are decoded with classes built from the file's own
    FileDescriptorSet, so no compiled schema is needed.

        log = vtpipe.Log("runs/seed_grasp_vision_touch.vtlog")
        df = log.to_frame("left_slip.contacts")
    """

    def __init__(self, path):
        self.path = os.fspath(path)
        self._name = str(path)
        try:
            f = open(self.path, "rb")
        except OSError as e:
            raise LogError(self._name, 0, "cannot open: " + os.strerror(e.errno)) from None
        with f:
            st = os.fstat(f.fileno())
            import stat as _stat
            if not _stat.S_ISREG(st.st_mode):
                raise LogError(self._name, 0, "not a regular file")
            if st.st_size == 0:
                self._data = b""
            else:
                self._data = mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ)
        self.file_bytes = len(self._data)
        self._read_header()
        self._index()
        self._build_schemas()

    # -- header ------------------------------------------------------------------------

    def _read_header(self):
        d, size, name = self._data, len(self._data), self._name
        if size < len(MAGIC):
            raise LogError(name, 0, f"file is {size} bytes, too short to be a .vtlog file "
                           "(no header)")
        if d[:8] != MAGIC:
            raise LogError(name, 0, f"not a .vtlog file: magic is [{_hex(d[:8])}], expected "
                           f"[{_hex(MAGIC)}] (\"VTLOG\\r\\n\\x1a\")")
        if size < HEADER_PREFIX_BYTES:
            raise LogError(name, size, "header cut short: the file ends inside the header")
        version = _U16(d, 8)[0]
        if version != FORMAT_VERSION:
            raise LogError(name, 8, f"format version {version} is not supported (this reader "
                           f"reads version {FORMAT_VERSION})")
        header_bytes = _U32(d, 12)[0]
        if header_bytes < HEADER_PREFIX_BYTES + 8 or header_bytes > MAX_HEADER_BYTES:
            raise LogError(name, 12, f"header length {header_bytes} is impossible")
        if header_bytes > size:
            raise LogError(name, 12, f"header cut short: it declares {header_bytes} bytes, "
                           f"the file has {size}")
        stored = _U32(d, header_bytes - 4)[0]
        computed = _crc32c.crc32c(d[:header_bytes - 4])
        if computed != stored:
            raise LogError(name, header_bytes - 4, f"header CRC mismatch (stored {stored}, "
                           f"computed {computed}): the header is damaged")
        at, end = 16, header_bytes - 4

        def need(n, what):
            if n > end - at:
                raise LogError(name, at, f"header field '{what}' overruns the header")

        need(4, "descriptor_set_bytes")
        set_bytes = _U32(d, at)[0]
        at += 4
        need(set_bytes, "descriptor_set")
        self.descriptor_set = bytes(d[at:at + set_bytes])
        at += set_bytes
        need(4, "channel_count")
        count = _U32(d, at)[0]
        at += 4
        if count > (end - at) // 6:
            raise LogError(name, at - 4, f"channel count {count} is impossible")
        channels = []
        ids = set()
        for _ in range(count):
            need(2, "channel id")
            cid = _U16(d, at)[0]
            at += 2
            texts = []
            for what in ("stream", "type"):
                need(2, what)
                n = _U16(d, at)[0]
                at += 2
                need(n, what)
                texts.append(bytes(d[at:at + n]).decode("utf-8", errors="replace"))
                at += n
            if cid in ids:
                raise LogError(name, at, f"channel id {cid} appears twice")
            ids.add(cid)
            channels.append((cid, texts[0], texts[1]))
        if at != end:
            raise LogError(name, at, "unexpected bytes after the channel table")
        self.version = version
        self.header_bytes = header_bytes
        self.channels = channels  # [(id, stream, type)] in header order

    # -- records -----------------------------------------------------------------------

    def _examine(self, offset):
        """(check, payload_bytes) of a record supposed to start at offset (Examine())."""
        d, size = self._data, len(self._data)
        if offset + RECORD_HEADER_BYTES > size:
            have = max(size - offset, 0)
            n = min(have, 4)
            return (_CUT_SHORT if d[offset:offset + n] == SYNC[:n] else _BAD_MARKER), 0
        mark, length = _MARK_AND_LENGTH(d, offset)
        if mark != _SYNC_U32:
            return _BAD_MARKER, 0
        if length > MAX_PAYLOAD_BYTES:
            return _BAD_LENGTH, length
        if RECORD_HEADER_BYTES + length > size - offset:
            return _CUT_SHORT, length
        ok = self._crc_ok(np.array([offset], dtype=np.int64), np.array([length], dtype=np.int64))
        return (_VALID if ok[0] else _BAD_CRC), length

    def _crc_ok(self, offsets, lengths):
        buf = self._u8
        reg = np.full(len(offsets), 0xFFFFFFFF, dtype=np.uint32)
        _crc32c.update_many(reg, buf, offsets + 4, np.full(len(offsets), 16, dtype=np.int64))
        _crc32c.update_many(reg, buf, offsets + RECORD_HEADER_BYTES, lengths)
        reg ^= np.uint32(0xFFFFFFFF)
        return reg == self._gather(offsets + 20, 4).view("<u4").ravel()

    def _gather(self, starts, width):
        idx = starts[:, None] + np.arange(width, dtype=np.int64)
        return np.ascontiguousarray(self._u8[idx])

    def _find_next_valid(self, start):
        d, size = self._data, len(self._data)
        q = start
        while q + RECORD_HEADER_BYTES <= size:
            hit = d.find(SYNC, q)
            if hit < 0:
                break
            if self._examine(hit)[0] == _VALID:
                return hit
            q = hit + 1
        return size

    def _index(self):
        d, size = self._data, len(self._data)
        self._u8 = np.frombuffer(d, dtype=np.uint8) if size else np.zeros(0, np.uint8)
        pos = self.header_bytes
        chunks = []
        self.damage = []
        limit = size - RECORD_HEADER_BYTES
        mark_and_length = _MARK_AND_LENGTH
        while pos < size:
            offsets = []
            append = offsets.append
            # Structural checks record by record, then the CRCs of the batch at once.
            while pos <= limit and len(offsets) < _BATCH:
                mark, length = mark_and_length(d, pos)
                if mark != _SYNC_U32 or length > MAX_PAYLOAD_BYTES or length > limit - pos:
                    break
                append(pos)
                pos += RECORD_HEADER_BYTES + length
            offs = np.array(offsets, dtype=np.int64)
            lens = (self._gather(offs + 16, 4).view("<u4").ravel().astype(np.int64)
                    if len(offs) else np.zeros(0, np.int64))
            ok = self._crc_ok(offs, lens) if len(offs) else np.zeros(0, bool)
            bad = np.flatnonzero(~ok)
            if len(bad):
                k = int(bad[0])
                chunks.append((offs[:k], lens[:k]))
                self._skip(int(offs[k]), _BAD_CRC, int(lens[k]))
                pos = self._resume
                continue
            chunks.append((offs, lens))
            if pos >= size:
                break
            if len(offsets) == _BATCH and pos <= limit:
                continue
            check, length = self._examine(pos)
            if check == _VALID:  # cannot happen: the loop above stopped for a reason
                continue
            self._skip(pos, check, length)
            pos = self._resume
        self._offsets = np.concatenate([c[0] for c in chunks]) if chunks else np.zeros(0, np.int64)
        self._lengths = np.concatenate([c[1] for c in chunks]) if chunks else np.zeros(0, np.int64)
        n = len(self._offsets)
        if n:
            self._channel = self._gather(self._offsets + 4, 2).view("<u2").ravel().copy()
            self._stamp = self._gather(self._offsets + 8, 8).view("<i8").ravel().copy()
        else:
            self._channel = np.zeros(0, np.uint16)
            self._stamp = np.zeros(0, np.int64)

    def _skip(self, start, check, length):
        size = len(self._data)
        nxt = self._find_next_valid(start + 1)
        at_tail = nxt >= size
        if check == _BAD_MARKER:
            reason = "no sync marker where a record should start"
        elif check == _BAD_LENGTH:
            reason = f"record declares {length} payload bytes (limit {MAX_PAYLOAD_BYTES})"
        elif check == _CUT_SHORT:
            whole = str(RECORD_HEADER_BYTES + length) if length else "at least 24"
            reason = f"record cut short: {size - start} of {whole} bytes present"
        else:
            reason = "record CRC mismatch"
        if at_tail and check == _CUT_SHORT:
            reason += " (the writer stopped mid-record)"
        elif not at_tail:
            reason += "; skipped to the next valid record"
        else:
            reason += "; no valid record after it"
        self.damage.append(Damage(start, nxt - start, reason, at_tail))
        self._resume = nxt

    # -- schemas -----------------------------------------------------------------------

    def _build_schemas(self):
        # Files of one schema version share their classes: a pool per descriptor set.
        built = _schema.schemas(self.descriptor_set)
        self.schema_files, self.schema_error = list(built.files), built.error
        self._classes = {t: built.classes[t] for _, _, t in self.channels
                         if t in built.classes}

    def message_class(self, type_name):
        """The message class of a protobuf full name (e.g. "vtp.v1.ContactSet") built from
        the file's schemas; KeyError if the file has no such schema."""
        try:
            return self._classes[type_name]
        except KeyError:
            raise KeyError(f"{self._name}: no schema for {type_name}"
                           + (f" ({self.schema_error})" if self.schema_error else "")) from None

    # -- queries -----------------------------------------------------------------------

    @property
    def streams(self):
        """The header's streams in header order, with their record counts and stamps."""
        out = []
        for cid, name, type_name in self.channels:
            mask = self._channel == cid
            stamps = self._stamp[mask]
            n = len(stamps)
            out.append(Stream(cid, name, type_name, n, int(self._lengths[mask].sum()),
                              int(stamps[0]) if n else None, int(stamps[-1]) if n else None))
        return out

    def stream(self, name):
        for s in self.streams:
            if s.name == name:
                return s
        raise KeyError(self._no_stream(name))

    def _no_stream(self, name):
        names = ", ".join(c[1] for c in self.channels) or "none"
        return f"{self._name} has no stream '{name}' (streams: {names})"

    def __len__(self):
        return len(self._offsets)

    def _selection(self, stream):
        if stream is None:
            return np.arange(len(self._offsets))
        ids = [c[0] for c in self.channels if c[1] == stream]
        if not ids:
            raise KeyError(self._no_stream(stream))
        return np.flatnonzero(self._channel == ids[0])

    def records(self, stream=None):
        """Yields Record(stream, stamp_ns, message) in file order, of every stream or of
        one. A record whose channel or schema is unknown, or whose payload does not
        parse, has the payload's bytes as its message."""
        sel = self._selection(stream)
        names = {cid: name for cid, name, _ in self.channels}
        parsers = {}
        for cid, _, type_name in self.channels:
            cls = self._classes.get(type_name)
            parsers[cid] = cls.FromString if cls is not None else bytes
        d = self._data
        offs = (self._offsets[sel] + RECORD_HEADER_BYTES).tolist()
        ends = (self._offsets[sel] + RECORD_HEADER_BYTES + self._lengths[sel]).tolist()
        chans = self._channel[sel].tolist()
        stamps = self._stamp[sel].tolist()
        make = Record._make
        for a, b, c, t in zip(offs, ends, chans, stamps):
            parse = parsers.get(c)
            if parse is None:
                yield make((names.get(c, f"channel {c}"), t, bytes(d[a:b])))
                continue
            try:
                m = parse(d[a:b])
            except Exception:
                m = bytes(d[a:b])
            yield make((names[c], t, m))

    def __iter__(self):
        return self.records()

    def offsets(self, stream=None):
        """File offsets of the records (of one stream), as `vtpipe log dump` prints them."""
        return self._offsets[self._selection(stream)].copy()

    def stamps(self, stream=None):
        """Record stamps in ns (int64) of the records (of one stream), in file order."""
        return self._stamp[self._selection(stream)].copy()

    def messages(self, stream):
        """The decoded messages of one stream, as a list, in file order."""
        return [r.message for r in self.records(stream)]

    def to_frame(self, stream):
        """A pandas DataFrame, one row per message of `stream`; see vtpipe.frame."""
        from . import _frame

        type_name = self.stream(stream).type
        desc = self.message_class(type_name).DESCRIPTOR
        return _frame.to_frame(desc, self.messages(stream), self.stamps(stream))

    def to_numpy(self, stream, field):
        """One field of every message of `stream` as a numpy array; see vtpipe.frame."""
        from . import _frame

        desc = self.message_class(self.stream(stream).type).DESCRIPTOR
        return _frame.to_numpy(desc, self.messages(stream), field)

    def info(self):
        """The text `vtpipe log info FILE` prints, character for character."""
        lines = [f"file      {self._name} ({self.file_bytes} bytes, format version "
                 f"{self.version})"]
        if len(self._stamp):
            first, last = int(self._stamp.min()), int(self._stamp.max())
            lines.append(f"duration  {(last - first) * 1e-9:.9f} s (stamps {first} .. {last} ns)")
            lines.append(f"clock     {_clock_of(first)}")
        else:
            lines.append("duration  0 (no records)")
        lines.append(f"streams   {len(self.channels)}")
        lines.append("  %-5s %-32s %-26s %10s %12s %10s" % ("id", "stream", "type", "records",
                                                           "bytes", "rate_hz"))
        known = set()
        for s in self.streams:
            known.add(s.id)
            rate = 0.0
            if s.count > 1:
                span = float(s.last_stamp_ns - s.first_stamp_ns) * 1e-9
                rate = (s.count - 1) / span if span > 0 else 0.0
            lines.append("  %-5u %-32s %-26s %10u %12u %10.1f" % (s.id, s.name, s.type, s.count,
                                                                s.bytes, rate))
        unknown = int((~np.isin(self._channel, list(known))).sum()) if len(self._channel) else 0
        if unknown:
            lines.append(f"  ({unknown} records on channels not in the header)")
        if self.schema_error:
            lines.append("schemas   unreadable: " + self.schema_error)
        else:
            lines.append("schemas   " + (", ".join(self.schema_files) or "none"))
            for _, name, type_name in self.channels:
                if type_name not in self._classes:
                    lines.append(f"  missing: {type_name} (stream {name})")
        if not self.damage:
            lines.append("damage    none")
        else:
            n = len(self.damage)
            total = sum(x.bytes for x in self.damage)
            lines.append(f"damage    {n} span{'' if n == 1 else 's'}, {total} bytes skipped")
            lines.extend("  " + str(x) for x in self.damage)
        return "\n".join(lines) + "\n"

    def close(self):
        if isinstance(self._data, mmap.mmap):
            self._u8 = None
            try:
                self._data.close()
            except BufferError:
                pass  # numpy views still alive; the map goes with them

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __repr__(self):
        return (f"vtpipe.Log({self._name!r}: {len(self)} records, {len(self.channels)} "
                f"streams, {len(self.damage)} damaged spans)")
