"""Every recorded type round-trips: the Python reader's records equal `vtpipe log dump
--json`'s, record for record, and its summary equals `vtpipe log info`'s."""

import json
import math

import numpy as np
from google.protobuf import json_format, text_format

import vtpipe
from conftest import run

# Every type of wire/wire_types.cpp that a stage emits (FramePose and PlantCommand have
# no producer stage).
EXPECTED_TYPES = {
    "TactileFrame", "ContactSet", "ContactTruth", "TactileEvent", "MarkerPose",
    "TrackedPatches", "Twist", "FusionState", "PointCloud", "GripperCommand", "PhaseEvent",
    "SensorPose", "TactileServoStatus", "ServoStatus", "ServoEvent", "PlantTruth",
    "CameraTruth", "OpticalForces", "OpticalTruth",
}


def equal(a, b):
    """Messages equal field by field, NaN equal to NaN, -0.0 to 0.0 (JSON keeps neither)."""
    for f in a.DESCRIPTOR.fields:
        x, y = getattr(a, f.name), getattr(b, f.name)
        if f.label == f.LABEL_REPEATED:
            if len(x) != len(y):
                return False
            pairs = zip(x, y)
        else:
            pairs = [(x, y)]
        for u, v in pairs:
            if f.type == f.TYPE_MESSAGE:
                if not equal(u, v):
                    return False
            elif isinstance(u, float):
                if not (u == v or (math.isnan(u) and math.isnan(v))):
                    return False
            elif u != v:
                return False
    return True


def same(message, json_message):
    """The message equals the one dump --json printed."""
    return equal(message, json_format.ParseDict(json_message, type(message)()))


def dump(binary, path, *extra):
    r = run(binary, "log", "dump", path, "--json", *extra)
    assert r.returncode == 0, r.stderr
    return [json.loads(line) for line in r.stdout.splitlines()]


def test_every_recordable_type_is_in_the_recording(all_types_log):
    log = vtpipe.Log(all_types_log)
    present = {s.type.removeprefix("vtp.v1.") for s in log.streams if s.count > 0}
    assert EXPECTED_TYPES <= present, EXPECTED_TYPES - present
    assert not log.damage


def test_records_equal_dump_json(binary, all_types_log):
    log = vtpipe.Log(all_types_log)
    lines = dump(binary, all_types_log)
    records = list(log)
    assert len(records) == len(lines) == len(log)
    offsets = log.offsets()
    types = {s.name: s.type for s in log.streams}
    for rec, off, line in zip(records, offsets, lines):
        assert "error" not in line, line
        assert (int(off), rec.stream, types[rec.stream], rec.stamp_ns) == (
            line["offset"], line["stream"], line["type"], line["stamp_ns"])
        assert rec.message.ByteSize() == line["bytes"]
        assert same(rec.message, line["message"]), (line, rec.message)


def test_per_stream_iteration_equals_dump_stream(binary, all_types_log):
    log = vtpipe.Log(all_types_log)
    for name in ("left_slip.contacts", "supervisor.phase_events", "camera.truth"):
        lines = dump(binary, all_types_log, "--stream", name)
        recs = list(log.records(name))
        assert len(recs) == len(lines) == log.stream(name).count > 0
        assert [r.stamp_ns for r in recs] == [x["stamp_ns"] for x in lines]
        assert log.stream(name).first_stamp_ns == lines[0]["stamp_ns"]
        assert log.stream(name).last_stamp_ns == lines[-1]["stamp_ns"]
        for r, x in zip(recs, lines):
            assert same(r.message, x["message"]), x


def test_info_equals_vtpipe_log_info(binary, all_types_log):
    r = run(binary, "log", "info", all_types_log)
    assert r.returncode == 0, r.stderr
    assert vtpipe.Log(all_types_log).info() == r.stdout


def _close(a, b):
    if isinstance(b, float) or isinstance(a, float):
        return math.isclose(float(a), float(b), rel_tol=1e-6, abs_tol=1e-12)
    return a == b


def test_to_frame_flattens_with_the_values_of_dump_json(binary, all_types_log):
    log = vtpipe.Log(all_types_log)
    name = "left_slip.contacts"
    df = log.to_frame(name)
    lines = dump(binary, all_types_log, "--stream", name)
    assert len(df) == len(lines)
    for col in ("stamp_ns", "header.seq", "header.stamp_ns", "header.source", "sensor_id",
                "contacts[0].force_n", "contacts[0].x_m"):
        assert col in df.columns, df.columns
    assert df["stamp_ns"].tolist() == [x["stamp_ns"] for x in lines]
    for i, x in enumerate(lines):
        m = x["message"]
        assert df["header.seq"].iloc[i] == int(m["header"]["seq"])
        assert df["header.source"].iloc[i] == m["header"]["source"]
        for j, c in enumerate(m["contacts"]):
            for key in ("force_n", "x_m", "y_m", "id", "taxels"):
                assert _close(df[f"contacts[{j}].{key}"].iloc[i], c[key]), (i, j, key)
        longest = sum(1 for c in df.columns if c.endswith("].force_n"))
        for j in range(len(m["contacts"]), longest):
            assert np.isnan(df[f"contacts[{j}].force_n"].iloc[i])
    # Enums are their names, as in dump --json.
    frames = log.to_frame("plant.tactile_left")
    first = dump(binary, all_types_log, "--stream", "plant.tactile_left")[0]["message"]
    assert frames["unit"].iloc[0] == first["unit"]
    assert frames["values"].iloc[0].dtype == np.float32


def test_to_numpy_tactile_frames(binary, all_types_log):
    log = vtpipe.Log(all_types_log)
    name = "left_calib.frames"
    a = log.to_numpy(name, "values")
    lines = dump(binary, all_types_log, "--stream", name)
    assert a.dtype == np.float32
    assert a.shape == (len(lines), 16, 8)
    for i in (0, len(lines) // 2, len(lines) - 1):
        v = np.array(lines[i]["message"].get("values", []), dtype=np.float32).reshape(16, 8)
        assert np.array_equal(a[i], v)
    seq = log.to_numpy(name, "header.seq")
    assert seq.dtype == np.uint64 and seq.shape == (len(lines),)
    force = log.to_numpy("left_slip.contacts", "contacts.force_n")
    df = log.to_frame("left_slip.contacts")
    assert np.allclose(force[:, 0], df["contacts[0].force_n"], equal_nan=True)
    assert np.allclose(log.to_numpy("left_slip.contacts", "contacts[0].force_n"),
                       df["contacts[0].force_n"], equal_nan=True)


def test_stream_errors_name_the_streams(all_types_log):
    log = vtpipe.Log(all_types_log)
    try:
        log.to_frame("nope.out")
    except KeyError as e:
        assert "no stream 'nope.out'" in str(e) and "left_slip.contacts" in str(e)
    else:
        raise AssertionError("no error for a missing stream")
