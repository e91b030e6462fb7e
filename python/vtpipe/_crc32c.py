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
_ROW = 128
_LONG = 2 * _ROW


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


def _update_long(crc, buf, starts, lengths):
    """The long segments: every row of _ROW bytes of all of them in one vectorized pass,
    the rows combined per segment, then the remainders (< _ROW bytes) in one more."""
    global _SHIFT
    if _SHIFT is None:
        _SHIFT = _shift_tables(_ROW)
    s0, s1, s2, s3 = _SHIFT
    rows = lengths // _ROW
    first_row = np.concatenate(([0], np.cumsum(rows)))
    row_starts = np.repeat(starts, rows) + _ROW * (
        np.arange(int(first_row[-1]), dtype=np.int64) - np.repeat(first_row[:-1], rows))
    row_crc = _update_sorted(np.zeros(len(row_starts), dtype=np.uint32), buf, row_starts,
                             np.full(len(row_starts), _ROW, dtype=np.int64)).tolist()
    out = np.empty(len(starts), dtype=np.uint32)
    for i, c in enumerate(crc.tolist()):
        for r in row_crc[first_row[i]:first_row[i + 1]]:
            c = s0[c & 0xFF] ^ s1[(c >> 8) & 0xFF] ^ s2[(c >> 16) & 0xFF] ^ s3[c >> 24] ^ r
        out[i] = c
    rest = lengths - rows * _ROW
    order = np.argsort(-rest, kind="stable")
    c = out[order]
    _update_sorted(c, buf, (starts + rows * _ROW)[order], rest[order])
    out[order] = c
    return out


def update_many(crc, buf, starts, lengths):
    """Advances each register crc[i] (uint32 array, modified and returned) over the bytes
    buf[starts[i] : starts[i] + lengths[i]] of the uint8 array buf. No init or final XOR."""
    starts = np.asarray(starts, dtype=np.int64)
    lengths = np.asarray(lengths, dtype=np.int64)
    long_ = lengths > _LONG
    if long_.any():
        idx = np.flatnonzero(long_)
        crc[idx] = _update_long(crc[idx], buf, starts[idx], lengths[idx])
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
