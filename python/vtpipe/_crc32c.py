"""CRC-32C (Castagnoli, reflected polynomial 0x82F63B78, init and final XOR 0xFFFFFFFF),
as record/crc32c.h computes it, in pure Python with numpy.

Python cannot afford a byte loop per record, so the checks of many records run together:
`update_many` advances one CRC register per segment, one byte position at a time, as a
numpy operation over every segment still that long (segments sorted by length, so the
live ones are a prefix). Segments longer than `_LONG` bytes are cut into rows of `_ROW`
bytes whose CRCs are computed the same way and combined with the register's "shift by
_ROW zero bytes" operator (the register update is linear over GF(2)).
"""

import numpy as np

_POLY = 0x82F63B78


def _table():
    t = np.zeros(256, dtype=np.uint32)
    for i in range(256):
        c = i
        for _ in range(8):
            c = (c >> 1) ^ _POLY if c & 1 else c >> 1
        t[i] = c
    return t


TABLE = np.asarray(_table(), dtype=np.uint32)
_TABLE_LIST = [int(v) for v in TABLE]
_LONG = 4096
_ROW = 512


def _update_sorted(crc, buf, starts, lengths):
    """crc[i] advanced over buf[starts[i]:starts[i]+lengths[i]]; lengths descending."""
    if len(lengths) == 0:
        return crc
    longest = int(lengths[0])
    # live[i]: how many segments are longer than i.
    live = np.searchsorted(-lengths, -np.arange(longest), side="left")
    for i in range(longest):
        k = int(live[i])
        c = crc[:k]
        b = buf[starts[:k] + i]
        crc[:k] = TABLE[(c ^ b) & 0xFF] ^ (c >> 8)
    return crc


def _shift_tables(nbytes):
    """Four 256-entry tables: the register after nbytes zero bytes, per byte of the input."""
    basis = np.array([b << (8 * j) for j in range(4) for b in range(256)], dtype=np.uint32)
    zeros = np.zeros(nbytes, dtype=np.uint8)
    out = _update_sorted(basis.copy(), zeros, np.zeros(1024, dtype=np.int64),
                         np.full(1024, nbytes, dtype=np.int64))
    return [[int(v) for v in out[256 * j:256 * (j + 1)]] for j in range(4)]


_SHIFT = None


def _update_long(crc, buf, start, length):
    global _SHIFT
    if _SHIFT is None:
        _SHIFT = _shift_tables(_ROW)
    s0, s1, s2, s3 = _SHIFT
    rows = length // _ROW
    row_starts = start + _ROW * np.arange(rows, dtype=np.int64)
    row_crc = _update_sorted(np.zeros(rows, dtype=np.uint32), buf, row_starts,
                             np.full(rows, _ROW, dtype=np.int64))
    c = int(crc)
    for r in row_crc.tolist():
        c = s0[c & 0xFF] ^ s1[(c >> 8) & 0xFF] ^ s2[(c >> 16) & 0xFF] ^ s3[c >> 24] ^ r
    rest = length - rows * _ROW
    t = _TABLE_LIST
    for b in buf[start + rows * _ROW:start + length].tolist():
        c = t[(c ^ b) & 0xFF] ^ (c >> 8)
    return c


def update_many(crc, buf, starts, lengths):
    """Advances each register crc[i] (uint32 array, modified and returned) over the bytes
    buf[starts[i] : starts[i] + lengths[i]] of the uint8 array buf. No init or final XOR."""
    starts = np.asarray(starts, dtype=np.int64)
    lengths = np.asarray(lengths, dtype=np.int64)
    long_ = lengths > _LONG
    if long_.any():
        for i in np.flatnonzero(long_).tolist():
            crc[i] = _update_long(crc[i], buf, int(starts[i]), int(lengths[i]))
    short = np.flatnonzero(~long_)
    order = short[np.argsort(-lengths[short], kind="stable")]
    c = crc[order]
    _update_sorted(c, buf, starts[order], lengths[order])
    crc[order] = c
    return crc


def crc32c(data, crc=0):
    """CRC-32C of bytes `data`, continuing from a previous result `crc` (0 to start)."""
    buf = np.frombuffer(bytes(data), dtype=np.uint8)
    reg = np.array([crc ^ 0xFFFFFFFF], dtype=np.uint32)
    update_many(reg, buf, [0], [len(buf)])
    return int(reg[0]) ^ 0xFFFFFFFF
