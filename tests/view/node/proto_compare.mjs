// Compares a message decoded by protobufjs with the same message as Python's
// MessageToDict(preserving_proto_field_name=True) printed it (expect_from_vtlog.py):
// integers exactly (64-bit ones as decimal strings, never through a double), doubles
// bit for bit (Object.is: NaN equals NaN, -0 differs from 0), floats as the float32
// the expected value rounds to, enums by name, bytes as base64, repeated fields element
// by element, maps key by key. Returns null when equal, else {field, expected, actual}.

import protobuf from "protobufjs";

const INT64 = new Set(["int64", "uint64", "sint64", "fixed64", "sfixed64"]);
const INT32 = new Set(["int32", "uint32", "sint32", "fixed32", "sfixed32"]);

// protobufjs' own view of a decoded message, in the same JSON-ish form as MessageToDict.
export function toPlain(type, message) {
  return type.toObject(message, { longs: String, enums: String, bytes: String, json: true });
}

function scalarDefault(field) {
  if (INT64.has(field.type)) return "0";
  if (INT32.has(field.type) || field.type === "double" || field.type === "float") return 0;
  if (field.type === "bool") return false;
  if (field.type === "string" || field.type === "bytes") return "";
  if (field.resolvedType instanceof protobuf.Enum) {
    const [first] = Object.keys(field.resolvedType.values).filter(
      (k) => field.resolvedType.values[k] === 0);
    return first ?? 0;
  }
  return undefined;
}

function show(v) {
  return typeof v === "string" ? JSON.stringify(v) : JSON.stringify(v) ?? String(v);
}

function compareScalar(field, e, a, path) {
  let equal;
  if (field.resolvedType instanceof protobuf.Type) {
    return compareMessage(field.resolvedType, e, a, path);
  } else if (INT64.has(field.type)) {
    equal = String(e) === String(a) && /^-?\d+$/.test(String(a));
  } else if (field.type === "double" || field.type === "float") {
    const special = (v) => typeof v === "string";  // "NaN", "Infinity", "-Infinity"
    if (special(e) || special(a)) equal = String(e) === String(a);
    else equal = Object.is(field.type === "float" ? Math.fround(e) : e, a);
  } else {
    equal = e === a;  // 32-bit ints, bool, string, enum name, bytes base64
  }
  return equal ? null : { field: path, expected: show(e), actual: show(a) };
}

export function compareMessage(type, expected, actual, path = "") {
  if ((expected === undefined) !== (actual === undefined)) {
    return { field: path || "(message)", expected: expected === undefined ? "absent" : "present",
             actual: actual === undefined ? "absent" : "present" };
  }
  if (expected === undefined) return null;
  for (const key of Object.keys(expected)) {
    if (!type.fields[key]) return { field: `${path}${key}`, expected: "a field", actual: `no field ${key} in ${type.fullName}` };
  }
  for (const field of type.fieldsArray) {
    field.resolve();
    const name = path + field.name;
    let e = expected[field.name];
    let a = actual[field.name];
    if (field.map) {
      e = e ?? {}; a = a ?? {};
      const keys = new Set([...Object.keys(e), ...Object.keys(a)]);
      for (const k of keys) {
        if (!(k in e) || !(k in a)) return { field: `${name}[${k}]`, expected: k in e ? "present" : "absent", actual: k in a ? "present" : "absent" };
        const d = compareScalar(field, e[k], a[k], `${name}[${k}].`);
        if (d) return d;
      }
    } else if (field.repeated) {
      e = e ?? []; a = a ?? [];
      if (e.length !== a.length) return { field: `${name}.length`, expected: String(e.length), actual: String(a.length) };
      for (let i = 0; i < e.length; i++) {
        const d = compareScalar(field, e[i], a[i], field.resolvedType instanceof protobuf.Type ? `${name}[${i}].` : `${name}[${i}]`);
        if (d) return d;
      }
    } else if (field.resolvedType instanceof protobuf.Type) {
      const d = compareMessage(field.resolvedType, e, a, `${name}.`);
      if (d) return { ...d, field: d.field.endsWith(".") ? d.field.slice(0, -1) : d.field };
    } else {
      // Absent in one and default in the other is the same value (proto3, no presence).
      if (e === undefined && !field.partOf) e = scalarDefault(field);
      if (a === undefined && !field.partOf) a = scalarDefault(field);
      if (e === undefined && a === undefined) continue;
      const d = compareScalar(field, e, a, name);
      if (d) return d;
    }
  }
  return null;
}
