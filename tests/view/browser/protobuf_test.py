#!/usr/bin/python3
"""view/web/protobuf.js in headless Chromium against python3-protobuf.

Builds a FileDescriptorSet by hand (no protoc) with every scalar type, packed and
unpacked repeated fields, nested and top-level enums and messages, a type referred to
relatively, and proto2 defaults; encodes messages with python3-protobuf, decodes them
with the page's decoder and compares field by field. Also checks that a truncated
payload throws and that unknown fields are skipped.
Exit 0 pass, 1 fail, 77 skip (no Chromium binary)."""

import asyncio
import base64
import json
import os
import struct
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cdp  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
PROTOBUF_JS = os.path.normpath(os.path.join(HERE, "..", "..", "..", "view", "web", "protobuf.js"))
SAFE = 2**53 - 1

SCALARS = [  # (name, FieldDescriptorProto.Type)
    ("f_double", 1), ("f_float", 2), ("f_int64", 3), ("f_uint64", 4), ("f_int32", 5),
    ("f_fixed64", 6), ("f_fixed32", 7), ("f_bool", 8), ("f_string", 9), ("f_bytes", 12),
    ("f_uint32", 13), ("f_sfixed32", 15), ("f_sfixed64", 16), ("f_sint32", 17), ("f_sint64", 18),
]


def build_fds():
    from google.protobuf import descriptor_pb2 as d
    F = d.FieldDescriptorProto
    fds = d.FileDescriptorSet()
    f = fds.file.add(name="t/all.proto", package="t.v1", syntax="proto3")
    e = f.enum_type.add(name="Colour")
    for i, n in enumerate(["COLOUR_NONE", "COLOUR_RED", "COLOUR_GREEN"]):
        e.value.add(name=n, number=i)
    e.value.add(name="COLOUR_NEGATIVE", number=-2)
    inner = f.message_type.add(name="Inner")
    inner.field.add(name="x", number=1, type=F.TYPE_DOUBLE, label=F.LABEL_OPTIONAL)
    inner.field.add(name="tag", number=2, type=F.TYPE_STRING, label=F.LABEL_OPTIONAL)
    m = f.message_type.add(name="All")
    n = 1
    for name, t in SCALARS:
        m.field.add(name=name, number=n, type=t, label=F.LABEL_OPTIONAL)
        n += 1
    for name, t in SCALARS:
        if t in (9, 12):
            continue
        m.field.add(name="r" + name[1:], number=n, type=t, label=F.LABEL_REPEATED)  # packed in proto3
        n += 1
    fu = m.field.add(name="r_int32_unpacked", number=n, type=F.TYPE_INT32, label=F.LABEL_REPEATED)
    fu.options.packed = False
    n += 1
    m.field.add(name="r_string", number=n, type=F.TYPE_STRING, label=F.LABEL_REPEATED); n += 1
    m.field.add(name="colour", number=n, type=F.TYPE_ENUM, label=F.LABEL_OPTIONAL, type_name=".t.v1.Colour"); n += 1
    m.field.add(name="colours", number=n, type=F.TYPE_ENUM, label=F.LABEL_REPEATED, type_name="Colour"); n += 1
    m.field.add(name="inner", number=n, type=F.TYPE_MESSAGE, label=F.LABEL_OPTIONAL, type_name=".t.v1.Inner"); n += 1
    m.field.add(name="inners", number=n, type=F.TYPE_MESSAGE, label=F.LABEL_REPEATED, type_name="Inner"); n += 1
    m.field.add(name="absent", number=n, type=F.TYPE_MESSAGE, label=F.LABEL_OPTIONAL, type_name=".t.v1.Inner"); n += 1
    nested = m.nested_type.add(name="Nested")
    nested.field.add(name="kind", number=1, type=F.TYPE_ENUM, label=F.LABEL_OPTIONAL, type_name="Kind")
    k = nested.enum_type.add(name="Kind")
    k.value.add(name="KIND_A", number=0)
    k.value.add(name="KIND_B", number=1)
    m.field.add(name="nested", number=n, type=F.TYPE_MESSAGE, label=F.LABEL_OPTIONAL, type_name="Nested")
    # proto2: defaults
    g = fds.file.add(name="t/two.proto", package="t.v2", syntax="proto2")
    p2 = g.message_type.add(name="Defaults")
    p2.field.add(name="answer", number=1, type=F.TYPE_INT32, label=F.LABEL_OPTIONAL, default_value="42")
    p2.field.add(name="ratio", number=2, type=F.TYPE_DOUBLE, label=F.LABEL_OPTIONAL, default_value="0.5")
    p2.field.add(name="name", number=3, type=F.TYPE_STRING, label=F.LABEL_OPTIONAL, default_value="vtp")
    p2.field.add(name="on", number=4, type=F.TYPE_BOOL, label=F.LABEL_OPTIONAL, default_value="true")
    p2.field.add(name="list", number=5, type=F.TYPE_SINT32, label=F.LABEL_REPEATED)  # unpacked in proto2
    return fds


def classes(fds):
    from google.protobuf import descriptor_pool, message_factory
    pool = descriptor_pool.DescriptorPool()
    for f in fds.file:
        pool.Add(f)
    fac = message_factory.MessageFactory(pool)
    return {n: fac.GetPrototype(pool.FindMessageTypeByName(n)) for n in ("t.v1.All", "t.v2.Defaults")}


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def js(v):
    """A Python value as the comparison JSON gives the decoder's value."""
    if isinstance(v, bool):
        return v
    if isinstance(v, int):
        return v if abs(v) <= SAFE else {"big": str(v)}
    if isinstance(v, bytes):
        return {"bytes": list(v)}
    if isinstance(v, list):
        return [js(x) for x in v]
    if isinstance(v, dict):
        return {k: js(x) for k, x in v.items()}
    return v


CASES = {  # name: (values set in python, values the decoder must give for them)
    "extremes": {
        "f_double": -1.5e300, "f_float": 3.25, "f_int64": -(2**63), "f_uint64": 2**64 - 1,
        "f_int32": -(2**31), "f_fixed64": 2**63 + 5, "f_fixed32": 2**32 - 1, "f_bool": True,
        "f_string": "Grüße, ☃", "f_bytes": b"\x00\xff\x80", "f_uint32": 2**32 - 1,
        "f_sfixed32": -(2**31), "f_sfixed64": -(2**63), "f_sint32": -(2**31), "f_sint64": -(2**63),
    },
    "safe": {
        "f_int64": -(2**53 - 1), "f_uint64": 2**53 - 1, "f_sint64": -12345678901, "f_int32": -1,
        "f_sint32": -1, "f_fixed64": 123, "f_sfixed64": -7, "f_float": 0.1, "f_uint32": 300,
    },
    "repeated": {
        "r_double": [0.0, -2.5, 1e-300], "r_float": [1.5, -0.25], "r_int64": [-1, 2**62, 0],
        "r_uint64": [0, 2**64 - 1, 1], "r_int32": [-5, 0, 2**31 - 1], "r_fixed64": [1, 2],
        "r_fixed32": [3, 4], "r_bool": [True, False, True], "r_uint32": [0, 2**32 - 1],
        "r_sfixed32": [-1, 1], "r_sfixed64": [-(2**40), 2**40], "r_sint32": [-64, 63, -65],
        "r_sint64": [-1, 1, -(2**62)], "r_int32_unpacked": [7, -8, 9], "r_string": ["a", "", "ü"],
        "colours": [1, 2, 0], "colour": 2,
    },
}


def fill(msg, values):
    for k, v in values.items():
        if isinstance(v, list):
            getattr(msg, k).extend(v)
        elif isinstance(v, float) and k.endswith("float"):
            setattr(msg, k, v)
        else:
            setattr(msg, k, v)


async def main_async():
    fds = build_fds()
    cls = classes(fds)
    All, Defaults = cls["t.v1.All"], cls["t.v2.Defaults"]
    payloads, expected = {}, {}
    for name, values in CASES.items():
        m = All()
        fill(m, values)
        want = {k: (f32(v) if k == "f_float" else [f32(x) for x in v] if k == "r_float" else v)
                for k, v in values.items()}
        payloads[name] = m.SerializeToString()
        expected[name] = ("t.v1.All", js(want))
    m = All(colour=-2)  # negative enum: 10-byte varint
    m.inner.x = 2.0
    m.inner.tag = "in"
    m.inners.add(x=1.0)
    m.inners.add(tag="two")
    m.nested.kind = 1
    payloads["messages"] = m.SerializeToString()
    expected["messages"] = ("t.v1.All", {"colour": -2, "inner": {"x": 2.0, "tag": "in"},
                                         "inners": [{"x": 1.0, "tag": ""}, {"x": 0.0, "tag": "two"}],
                                         "absent": None, "nested": {"kind": 1}, "f_string": "", "r_int64": []})
    d = Defaults()
    d.list.extend([-3, 4])
    payloads["proto2"] = d.SerializeToString()
    expected["proto2"] = ("t.v2.Defaults", {"answer": 42, "ratio": 0.5, "name": "vtp", "on": True, "list": [-3, 4]})
    # Unknown fields (numbers 900..903, every wire type) before a known one are skipped.
    unknown = bytes([0xa0, 0x38, 0x96, 0x01, 0xa9, 0x38]) + b"\x00" * 8 + bytes([0xb2, 0x38, 0x02, 0x61, 0x62]) \
        + bytes([0xbd, 0x38]) + b"\x00" * 4
    payloads["unknown"] = unknown + Defaults(answer=7).SerializeToString()
    expected["unknown"] = ("t.v2.Defaults", {"answer": 7})

    source = open(PROTOBUF_JS).read()
    failures = []
    async with cdp.Browser(cdp.find_chromium()) as b:
        await b.send("Page.navigate", {"url": "about:blank"})
        await b.evaluate(source + "\n;true")
        await b.evaluate(f"window.reg = VtpProtobuf.Registry.fromDescriptorSet("
                         f"VtpProtobuf.base64ToBytes('{base64.b64encode(fds.SerializeToString()).decode()}')); true")
        await b.evaluate("""window.plain = (v) => typeof v === 'bigint' ? { big: v.toString() }
            : v instanceof Uint8Array ? { bytes: Array.from(v) }
            : Array.isArray(v) ? v.map(plain)
            : v && typeof v === 'object' ? Object.fromEntries(Object.entries(v).map(([k, x]) => [k, plain(x)]))
            : v; true""")
        for name, payload in payloads.items():
            type_name, want = expected[name]
            got = await b.evaluate(f"plain(reg.decode('{type_name}', VtpProtobuf.base64ToBytes("
                                   f"'{base64.b64encode(payload).decode()}')))")
            for k, v in want.items():
                if got.get(k) != v:
                    failures.append(f"{name}.{k}: got {json.dumps(got.get(k))}, want {json.dumps(v)}")
            if name == "extremes" and got.get("r_int32") != []:
                failures.append(f"{name}: an unset repeated field is not []")
        # A truncated payload throws instead of returning garbage.
        cut = base64.b64encode(payloads["repeated"][:-3]).decode()
        thrown = await b.evaluate(f"(() => {{ try {{ reg.decode('t.v1.All', VtpProtobuf.base64ToBytes('{cut}')); "
                                  f"return ''; }} catch (e) {{ return e.message; }} }})()")
        if not thrown:
            failures.append("a truncated payload decoded without an error")
        names = await b.evaluate("[reg.enumName('t.v1.Colour', 2), reg.enumName('t.v1.All.Nested.Kind', 1),"
                                 " reg.enumName('t.v1.Colour', 9)]")
        if names != ["COLOUR_GREEN", "KIND_B", "9"]:
            failures.append(f"enumName: {names}")
        if b.page_errors():
            failures.append(f"page errors: {b.page_errors()}")
    return failures


def main():
    if cdp.find_chromium() is None:
        print("SKIP: no chromium binary")
        return 77
    failures = asyncio.run(main_async())
    for f in failures:
        print("FAIL:", f)
    print("PASS" if not failures else f"{len(failures)} check(s) failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
