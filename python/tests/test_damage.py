"""Damaged files, the cases of tests/record/log_format_test.cpp and log_cli_test.cpp:
the Python reader skips and reports exactly what `vtpipe log info` does (its whole
output is compared), and an unreadable header is a LogError naming file and offset."""

import struct

import pytest

import vtpipe
from vtpipe import _crc32c
from conftest import run


def info(binary, path):
    r = run(binary, "log", "info", path)
    assert r.returncode == 0, r.stderr
    return r.stdout


def write(tmp_path, name, data):
    p = tmp_path / name
    p.write_bytes(data)
    return str(p)


def test_crc32c_known_value_and_incremental():
    assert _crc32c.crc32c(b"123456789") == 0xE3069283
    assert _crc32c.crc32c(b"56789", _crc32c.crc32c(b"1234")) == 0xE3069283
    assert _crc32c.crc32c(b"") == 0
    data = bytes(range(256)) * 100  # the long-segment path (> 4 KiB) against the short one
    assert _crc32c.crc32c(data) == _crc32c.crc32c(data[3000:], _crc32c.crc32c(data[:3000]))


def test_clean_small_file(binary, small_log):
    log = vtpipe.Log(small_log)
    assert len(log) == 30 and not log.damage
    assert log.info() == info(binary, small_log)


@pytest.mark.parametrize("field", [30, 9, 16, 19, 1])  # payload, stamp, length, sync
def test_flipped_byte_costs_exactly_its_record(binary, small_log, tmp_path, field):
    clean = vtpipe.Log(small_log)
    offsets = clean.offsets()
    stamps = list(clean.stamps())
    victim = 11
    at = int(offsets[victim])
    data = bytearray(open(small_log, "rb").read())
    data[at + field] ^= 0x5A
    path = write(tmp_path, f"flip{field}.vtlog", bytes(data))
    log = vtpipe.Log(path)
    assert len(log) == 29
    assert list(log.stamps()) == stamps[:victim] + stamps[victim + 1:]
    assert len(log.damage) == 1
    d = log.damage[0]
    assert (d.offset, d.bytes, d.at_tail) == (at, int(offsets[victim + 1]) - at, False)
    assert "skipped" in d.reason
    assert log.info() == info(binary, path)


def test_flipped_byte_in_the_middle_is_a_crc_mismatch(binary, small_log, tmp_path):
    data = bytearray(open(small_log, "rb").read())
    data[len(data) // 2] ^= 0xFF
    path = write(tmp_path, "middle.vtlog", bytes(data))
    text = vtpipe.Log(path).info()
    assert "damage    1 span" in text and "record CRC mismatch" in text
    assert text == info(binary, path)


def test_every_cut_gives_back_every_complete_record_and_reports_the_tail(
        binary, small_log, tmp_path):
    # The first 20 records, as the C++ test, cut at every byte after the header.
    full = vtpipe.Log(small_log)
    offsets = [int(o) for o in full.offsets()[:21]]
    data = open(small_log, "rb").read()[:offsets[20]]
    compared = 0
    for cut in range(full.header_bytes, len(data)):
        path = write(tmp_path, "cut.vtlog", data[:cut])
        log = vtpipe.Log(path)
        complete = sum(1 for k in range(20) if offsets[k + 1] <= cut)
        assert len(log) == complete, cut
        boundary = offsets[complete]
        if cut == boundary:
            assert not log.damage, cut
        else:
            assert len(log.damage) == 1, cut
            d = log.damage[0]
            assert (d.offset, d.bytes, d.at_tail) == (boundary, cut - boundary, True), cut
            assert "cut short" in d.reason or "no sync marker" in d.reason, d.reason
            if cut - boundary >= 4:
                assert d.reason.endswith("(the writer stopped mid-record)"), d.reason
        # vtpipe log info on a sample of the cuts (every cut would be thousands of runs):
        # at and next to each record boundary, inside the next record's 24-byte head, and
        # every 211th byte.
        near = min(abs(cut - o) for o in offsets)
        if near <= 1 or cut - offsets[complete] in (4, 23) or cut % 211 == 0:
            assert log.info().replace(path, "F") == info(binary, path).replace(path, "F"), cut
            compared += 1
    assert compared > 60


@pytest.mark.parametrize("length", [0xFFFFFFF0, 64 << 20, (64 << 20) + 1])
def test_absurd_length_is_damage(binary, small_log, tmp_path, length):
    clean = vtpipe.Log(small_log)
    offsets = [int(o) for o in clean.offsets()]
    data = bytearray(open(small_log, "rb").read()[:offsets[3]])
    struct.pack_into("<I", data, offsets[1] + 16, length)
    path = write(tmp_path, "absurd.vtlog", bytes(data))
    log = vtpipe.Log(path)
    assert list(log.stamps()) == [int(clean.stamps()[0]), int(clean.stamps()[2])]
    assert len(log.damage) == 1
    assert log.info() == info(binary, path)


def header_error(binary, path):
    r = run(binary, "log", "info", path)
    assert r.returncode == 2, r.stdout
    with pytest.raises(vtpipe.LogError) as e:
        vtpipe.Log(path)
    assert r.stderr == f"vtpipe log info: {e.value}\n"
    assert e.value.file == path
    return e.value


def test_header_damage_is_a_clear_error(binary, small_log, tmp_path):
    data = open(small_log, "rb").read()
    m = bytearray(data)
    m[0] = ord("X")
    e = header_error(binary, write(tmp_path, "magic.vtlog", bytes(m)))
    assert str(e).startswith(f"{e.file}: offset 0: not a .vtlog file") and e.offset == 0
    v = bytearray(data)
    v[8] = 2
    e = header_error(binary, write(tmp_path, "version.vtlog", bytes(v)))
    assert "offset 8: format version 2 is not supported" in str(e) and e.offset == 8
    h = bytearray(data)
    h[22] ^= 1  # inside the descriptor set
    e = header_error(binary, write(tmp_path, "crc.vtlog", bytes(h)))
    assert "header CRC mismatch" in str(e)
    assert e.offset == struct.unpack_from("<I", data, 12)[0] - 4
    assert "header cut short" in str(header_error(binary, write(tmp_path, "cut.vtlog",
                                                                data[:30])))
    assert "too short" in str(header_error(binary, write(tmp_path, "empty.vtlog", b"")))
    junk = write(tmp_path, "junk.vtlog", b"this is not a log file at all")
    assert f"{junk}: offset 0: not a .vtlog file" in str(header_error(binary, junk))
    missing = str(tmp_path / "missing.vtlog")
    e = header_error(binary, missing)
    assert "cannot open" in str(e)
