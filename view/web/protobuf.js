// A small generic protobuf decoder: no library, no code generation.
//
//   const reg = VtpProtobuf.Registry.fromDescriptorSet(bytes);  // serialized FileDescriptorSet
//   const msg = reg.decode("vtp.v1.ContactSet", payload);       // plain JS object
//
// The FileDescriptorSet itself is decoded by the same decoder, from a hand-written
// subset of descriptor.proto (BOOTSTRAP below). Decoded objects have every field of the
// type: scalars default to 0 / "" / false, repeated fields to [], enums are numbers,
// absent sub-messages are null. 64-bit integers are Numbers while they are exactly
// representable (|n| <= 2^53 - 1) and BigInts beyond. Packed and unpacked encodings of
// repeated scalars are both accepted; unknown fields are skipped.
"use strict";

(function (global) {
  // FieldDescriptorProto.Type
  const T = {
    DOUBLE: 1, FLOAT: 2, INT64: 3, UINT64: 4, INT32: 5, FIXED64: 6, FIXED32: 7, BOOL: 8,
    STRING: 9, GROUP: 10, MESSAGE: 11, BYTES: 12, UINT32: 13, ENUM: 14, SFIXED32: 15,
    SFIXED64: 16, SINT32: 17, SINT64: 18,
  };
  const LABEL_REPEATED = 3;
  const TWO32 = 4294967296;
  const utf8 = new TextDecoder("utf-8");

  // Wire type each field type uses when not packed.
  function wireTypeOf(type) {
    switch (type) {
      case T.DOUBLE: case T.FIXED64: case T.SFIXED64: return 1;
      case T.FLOAT: case T.FIXED32: case T.SFIXED32: return 5;
      case T.STRING: case T.BYTES: case T.MESSAGE: return 2;
      case T.GROUP: return 3;
      default: return 0;
    }
  }

  function bigToNumber(b) {
    return (b <= 9007199254740991n && b >= -9007199254740991n) ? Number(b) : b;
  }

  class Reader {
    constructor(bytes, start = 0, end = bytes.length) {
      this.buf = bytes;
      this.pos = start;
      this.end = end;
      this.view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    }
    need(n) {
      if (this.pos + n > this.end) throw new Error(`protobuf: truncated at byte ${this.pos}`);
    }
    // A varint as two unsigned 32-bit halves.
    varint() {
      let lo = 0, hi = 0, shift = 0, b;
      for (let i = 0; i < 10; i++) {
        this.need(1);
        b = this.buf[this.pos++];
        if (i < 4) {
          lo |= (b & 0x7f) << shift;
        } else if (i === 4) {
          lo |= (b & 0x0f) << 28;
          hi |= (b & 0x7f) >> 4;
        } else {
          hi |= (b & 0x7f) << (shift - 32);
        }
        shift += 7;
        if ((b & 0x80) === 0) return [lo >>> 0, hi >>> 0];
      }
      throw new Error(`protobuf: varint longer than 10 bytes at byte ${this.pos}`);
    }
    uint32() { return this.varint()[0]; }
    uint64() {
      const [lo, hi] = this.varint();
      if (hi < 0x200000) return hi * TWO32 + lo;
      return (BigInt(hi) << 32n) | BigInt(lo);
    }
    int64() {
      const [lo, hi] = this.varint();
      if (hi < 0x200000) return hi * TWO32 + lo;
      return bigToNumber(BigInt.asIntN(64, (BigInt(hi) << 32n) | BigInt(lo)));
    }
    sint64() {
      const [lo, hi] = this.varint();
      const n = (BigInt(hi) << 32n) | BigInt(lo);
      return bigToNumber((n >> 1n) ^ -(n & 1n));
    }
    fixed32() { this.need(4); const v = this.view.getUint32(this.pos, true); this.pos += 4; return v; }
    sfixed32() { this.need(4); const v = this.view.getInt32(this.pos, true); this.pos += 4; return v; }
    float() { this.need(4); const v = this.view.getFloat32(this.pos, true); this.pos += 4; return v; }
    fixed64() { this.need(8); const v = this.view.getBigUint64(this.pos, true); this.pos += 8; return bigToNumber(v); }
    sfixed64() { this.need(8); const v = this.view.getBigInt64(this.pos, true); this.pos += 8; return bigToNumber(v); }
    double() { this.need(8); const v = this.view.getFloat64(this.pos, true); this.pos += 8; return v; }
    // Start and end of a length-delimited field's body (the reader moves past it).
    delimited() {
      const n = this.uint32();
      this.need(n);
      const start = this.pos;
      this.pos += n;
      return [start, this.pos];
    }
    // Skips one field of `wire` type whose tag has been read.
    skip(wire, field) {
      switch (wire) {
        case 0: this.varint(); break;
        case 1: this.need(8); this.pos += 8; break;
        case 2: this.delimited(); break;
        case 5: this.need(4); this.pos += 4; break;
        case 3:  // a group: skip fields up to its end tag
          for (;;) {
            const tag = this.uint32();
            if ((tag & 7) === 4) {
              if (tag >>> 3 !== field) throw new Error("protobuf: mismatched group end");
              return;
            }
            this.skip(tag & 7, tag >>> 3);
          }
        default: throw new Error(`protobuf: bad wire type ${wire} at byte ${this.pos}`);
      }
    }
    // One scalar of `type` (not string, bytes, message or group).
    scalar(type) {
      switch (type) {
        case T.DOUBLE: return this.double();
        case T.FLOAT: return this.float();
        case T.INT64: return this.int64();
        case T.UINT64: return this.uint64();
        case T.INT32: case T.ENUM: return this.varint()[0] | 0;
        case T.FIXED64: return this.fixed64();
        case T.FIXED32: return this.fixed32();
        case T.BOOL: { const [lo, hi] = this.varint(); return (lo | hi) !== 0; }
        case T.UINT32: return this.uint32();
        case T.SFIXED32: return this.sfixed32();
        case T.SFIXED64: return this.sfixed64();
        case T.SINT32: { const n = this.varint()[0]; return (n >>> 1) ^ -(n & 1); }
        case T.SINT64: return this.sint64();
        default: throw new Error(`protobuf: field type ${type} is not a scalar`);
      }
    }
  }

  function defaultOf(f) {
    if (f.repeated) return [];
    switch (f.type) {
      case T.STRING: return f.defaultValue !== undefined ? f.defaultValue : "";
      case T.BYTES: return new Uint8Array(0);
      case T.BOOL: return f.defaultValue === "true";
      case T.MESSAGE: case T.GROUP: return null;
      default: {
        const d = f.defaultValue;
        if (d === undefined || d === "") return 0;
        const n = Number(d);
        return Number.isNaN(n) ? 0 : n;  // an enum default is a name: 0 is close enough
      }
    }
  }

  // Message types by full name ("vtp.v1.ContactSet", no leading dot). Each type is
  // { name, fields: [{ name, number, type, label, repeated, typeName, defaultValue }],
  //   byNumber: Map, mapEntry }; enums are { name, values: Map(number -> name) }.
  class Registry {
    constructor() {
      this.types = new Map();
      this.enums = new Map();
    }

    // Adds the types of decoded FileDescriptorProtos (objects as BOOTSTRAP decodes them).
    addFiles(files) {
      const pending = [];
      const addEnum = (scope, e) => {
        const values = new Map();
        for (const v of e.value) if (!values.has(v.number)) values.set(v.number, v.name);
        this.enums.set(scope + e.name, { name: scope + e.name, values });
      };
      const addMessage = (scope, m) => {
        const full = scope + m.name;
        const type = {
          name: full, fields: [], byNumber: new Map(),
          mapEntry: !!(m.options && m.options.map_entry),
        };
        for (const f of m.field) {
          const field = {
            name: f.name, number: f.number, type: f.type, label: f.label,
            repeated: f.label === LABEL_REPEATED, typeName: f.type_name,
            defaultValue: f.default_value === "" ? undefined : f.default_value,
          };
          type.fields.push(field);
          type.byNumber.set(field.number, field);
          pending.push([full, field]);
        }
        this.types.set(full, type);
        for (const n of m.nested_type) addMessage(full + ".", n);
        for (const e of m.enum_type) addEnum(full + ".", e);
      };
      for (const file of files) {
        const scope = file.package ? file.package + "." : "";
        for (const m of file.message_type) addMessage(scope, m);
        for (const e of file.enum_type) addEnum(scope, e);
      }
      for (const [owner, field] of pending) field.typeName = this.resolve(owner, field);
      return this;
    }

    // The full name a field's type_name refers to (".a.B" absolute, else relative to
    // the message's scopes, innermost first, as protoc resolves it).
    resolve(owner, field) {
      const name = field.typeName;
      if (!name) return "";
      if (name.startsWith(".")) return name.slice(1);
      const known = (n) => this.types.has(n) || this.enums.has(n);
      const parts = owner.split(".");
      for (let i = parts.length; i >= 0; i--) {
        const candidate = parts.slice(0, i).concat(name).join(".");
        if (known(candidate)) return candidate;
      }
      return name;
    }

    static fromDescriptorSet(bytes) {
      const fds = BOOTSTRAP.decode("google.protobuf.FileDescriptorSet", bytes);
      return new Registry().addFiles(fds.file);
    }

    has(typeName) { return this.types.has(typeName); }

    // The name of an enum value ("FUSION_PHASE_GRASP_FORCE"), or the number as text.
    enumName(enumType, number) {
      const e = this.enums.get(enumType);
      const n = e && e.values.get(number);
      return n !== undefined ? n : String(number);
    }

    decode(typeName, bytes) {
      if (!(bytes instanceof Uint8Array)) bytes = new Uint8Array(bytes);
      const type = this.types.get(typeName);
      if (!type) throw new Error(`protobuf: unknown message type ${typeName}`);
      return this.decodeMessage(type, new Reader(bytes), bytes.length, -1);
    }

    newObject(type) {
      const obj = {};
      for (const f of type.fields) obj[f.name] = defaultOf(f);
      return obj;
    }

    // Reads fields up to `end` (or up to the end tag of group `group`).
    decodeMessage(type, r, end, group, into) {
      const obj = into || this.newObject(type);
      const savedEnd = r.end;
      r.end = end;
      while (r.pos < end) {
        const tag = r.uint32();
        const wire = tag & 7, number = tag >>> 3;
        if (number === 0) throw new Error(`protobuf: field number 0 in ${type.name}`);
        if (wire === 4) {
          if (number !== group) throw new Error(`protobuf: unexpected group end in ${type.name}`);
          r.end = savedEnd;
          return obj;
        }
        const f = type.byNumber.get(number);
        if (!f) { r.skip(wire, number); continue; }
        this.decodeField(obj, f, r, wire, type);
      }
      if (group >= 0) throw new Error(`protobuf: group ${group} of ${type.name} not closed`);
      r.end = savedEnd;
      if (r.pos !== end) throw new Error(`protobuf: ${type.name} overruns its length`);
      return obj;
    }

    decodeField(obj, f, r, wire, owner) {
      const put = (v) => { if (f.repeated) obj[f.name].push(v); else obj[f.name] = v; };
      switch (f.type) {
        case T.STRING: case T.BYTES: {
          if (wire !== 2) throw new Error(`protobuf: ${owner.name}.${f.name}: wire type ${wire}`);
          const [s, e] = r.delimited();
          put(f.type === T.STRING ? utf8.decode(r.buf.subarray(s, e)) : r.buf.slice(s, e));
          return;
        }
        case T.MESSAGE: case T.GROUP: {
          const sub = this.types.get(f.typeName);
          if (!sub) throw new Error(`protobuf: unknown type ${f.typeName} of ${owner.name}.${f.name}`);
          let v;
          if (wire === 2) {
            const [s, e] = r.delimited();
            const saved = r.pos;
            r.pos = s;
            // A singular sub-message seen twice merges, as protobuf says.
            v = this.decodeMessage(sub, r, e, -1, f.repeated ? undefined : obj[f.name] || undefined);
            r.pos = saved;
          } else if (wire === 3) {
            v = this.decodeMessage(sub, r, r.end, f.number,
                                   f.repeated ? undefined : obj[f.name] || undefined);
          } else {
            throw new Error(`protobuf: ${owner.name}.${f.name}: wire type ${wire}`);
          }
          put(v);
          return;
        }
        default: {
          if (wire === 2 && wireTypeOf(f.type) !== 2) {  // packed repeated scalars
            const [s, e] = r.delimited();
            const saved = r.pos, savedEnd = r.end;
            r.pos = s;
            r.end = e;
            const out = f.repeated ? obj[f.name] : [];
            while (r.pos < e) out.push(r.scalar(f.type));
            r.pos = saved;
            r.end = savedEnd;
            if (!f.repeated && out.length) obj[f.name] = out[out.length - 1];
            return;
          }
          if (wire !== wireTypeOf(f.type)) {
            throw new Error(`protobuf: ${owner.name}.${f.name}: wire type ${wire}`);
          }
          put(r.scalar(f.type));
        }
      }
    }
  }

  // The part of google/protobuf/descriptor.proto a Registry needs, as addFiles takes it.
  function msg(name, fields, nested = []) {
    return {
      name, nested_type: nested, enum_type: [], options: null,
      field: fields.map(([fname, number, type, label, typeName]) => ({
        name: fname, number, type, label: label || 1, type_name: typeName || "",
        default_value: "",
      })),
    };
  }
  const R = LABEL_REPEATED;
  const BOOTSTRAP = new Registry().addFiles([{
    package: "google.protobuf", enum_type: [],
    message_type: [
      msg("FileDescriptorSet", [["file", 1, T.MESSAGE, R, ".google.protobuf.FileDescriptorProto"]]),
      msg("FileDescriptorProto", [
        ["name", 1, T.STRING], ["package", 2, T.STRING], ["dependency", 3, T.STRING, R],
        ["message_type", 4, T.MESSAGE, R, ".google.protobuf.DescriptorProto"],
        ["enum_type", 5, T.MESSAGE, R, ".google.protobuf.EnumDescriptorProto"],
        ["syntax", 12, T.STRING],
      ]),
      msg("DescriptorProto", [
        ["name", 1, T.STRING],
        ["field", 2, T.MESSAGE, R, ".google.protobuf.FieldDescriptorProto"],
        ["nested_type", 3, T.MESSAGE, R, ".google.protobuf.DescriptorProto"],
        ["enum_type", 4, T.MESSAGE, R, ".google.protobuf.EnumDescriptorProto"],
        ["options", 7, T.MESSAGE, 1, ".google.protobuf.MessageOptions"],
      ]),
      msg("MessageOptions", [["map_entry", 7, T.BOOL]]),
      msg("FieldDescriptorProto", [
        ["name", 1, T.STRING], ["number", 3, T.INT32], ["label", 4, T.ENUM],
        ["type", 5, T.ENUM], ["type_name", 6, T.STRING], ["default_value", 7, T.STRING],
        ["oneof_index", 9, T.INT32], ["json_name", 10, T.STRING],
        ["proto3_optional", 17, T.BOOL],
      ]),
      msg("EnumDescriptorProto", [
        ["name", 1, T.STRING],
        ["value", 2, T.MESSAGE, R, ".google.protobuf.EnumValueDescriptorProto"],
      ]),
      msg("EnumValueDescriptorProto", [["name", 1, T.STRING], ["number", 2, T.INT32]]),
    ],
  }]);

  // Bytes of a base64 string (the schema field of an advertised channel).
  function base64ToBytes(text) {
    const bin = atob(text);
    const out = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
    return out;
  }

  global.VtpProtobuf = { Registry, Reader, FieldType: T, base64ToBytes };
})(typeof window !== "undefined" ? window : globalThis);
