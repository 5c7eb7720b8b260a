#!/usr/bin/env node
// An independent ROS 2 CDR encoder/decoder (Foxglove's @foxglove/rosmsg2-serialization, the one
// Foxglove Studio and the MCAP tools use). Reads a JSON array of requests on stdin, prints a JSON
// array of results, one per request, in order:
//   {"schema_name": "geometry_msgs/msg/WrenchStamped", "op": "decode", "hex": "00010000..."} -> {"value": {...}}
//   {"schema_name": "...", "op": "encode", "value": {...}}                                   -> {"hex": "..."}
//   anything that fails                                                                    -> {"error": "..."}
// "schema" (ros2msg text, dependencies after "MSG: " separators) is optional; without it the
// definition comes from @foxglove/rosmsg-msgs-common ("distro": "ros2humble" | "ros2jazzy" | ...,
// default ros2jazzy). JSON conventions: README.md.
//
// Usage: RSOI_NODE_MODULES=<build>/node/node_modules node ros2_cdr.mjs < requests.json

import { createRequire } from "node:module";
import path from "node:path";

function die(message) {
  process.stderr.write(`ros2_cdr.mjs: ${message}\n`);
  process.exit(1);
}

if (!process.env.RSOI_NODE_MODULES) {
  die("RSOI_NODE_MODULES is not set (it names <build>/node/node_modules; scripts/setup installs it)");
}
const require = createRequire(path.join(process.env.RSOI_NODE_MODULES, "noop.js"));
const { parse: parseMessageDefinition } = require("@foxglove/rosmsg");
const { MessageReader, MessageWriter } = require("@foxglove/rosmsg2-serialization");
const common = require("@foxglove/rosmsg-msgs-common");

// ---- definitions --------------------------------------------------------------------------------
// "pkg/msg/Name" -> "pkg/Name", the spelling of @foxglove/rosmsg's type names.
const shortName = (name) => name.replace(/^([^/]+)\/msg\/([^/]+)$/, "$1/$2");

function definitionsFor(request) {
  if (typeof request.schema_name !== "string") throw new Error('"schema_name" (a string) is required');
  if (request.schema !== undefined) {
    if (typeof request.schema !== "string") throw new Error('"schema" must be a string');
    return parseMessageDefinition(request.schema, { ros2: true });
  }
  const distro = request.distro ?? "ros2jazzy";
  const all = common[distro];
  if (!all || distro === "ros1") {
    throw new Error(`unknown distro "${distro}" (valid: ${Object.keys(common).filter((k) => k !== "ros1").join(", ")})`);
  }
  const root = all[shortName(request.schema_name)];
  if (!root) throw new Error(`${request.schema_name} is not in @foxglove/rosmsg-msgs-common's ${distro} definitions`);
  return [root, ...Object.values(all).filter((d) => d !== root)];
}

// ---- JSON -> message values (strict: a missing, extra or mistyped field is an error) -----------
const intRange = {
  int8: [-128, 127],
  uint8: [0, 255],
  byte: [0, 255],
  char: [0, 255],
  int16: [-32768, 32767],
  uint16: [0, 65535],
  int32: [-2147483648, 2147483647],
  uint32: [0, 4294967295],
};
const bigRange = {
  int64: [-(1n << 63n), (1n << 63n) - 1n],
  uint64: [0n, (1n << 64n) - 1n],
};

function primitiveFromJson(type, v, where) {
  if (type in intRange) {
    const [lo, hi] = intRange[type];
    if (!Number.isInteger(v) || v < lo || v > hi) throw new Error(`${where}: expected ${type}, got ${JSON.stringify(v)}`);
    return v;
  }
  if (type in bigRange) {
    let b;
    if (typeof v === "string" && /^-?\d+$/.test(v)) b = BigInt(v);
    else if (Number.isSafeInteger(v)) b = BigInt(v);
    else throw new Error(`${where}: expected ${type} (a decimal string or a safe integer), got ${JSON.stringify(v)}`);
    const [lo, hi] = bigRange[type];
    if (b < lo || b > hi) throw new Error(`${where}: ${v} is out of range for ${type}`);
    return b;
  }
  if (type === "float32" || type === "float64") {
    if (typeof v === "number") return v;
    if (v === "-0") return -0;
    if (v === "NaN") return NaN;
    if (v === "Infinity") return Infinity;
    if (v === "-Infinity") return -Infinity;
    throw new Error(`${where}: expected ${type}, got ${JSON.stringify(v)}`);
  }
  if (type === "bool") {
    if (typeof v !== "boolean") throw new Error(`${where}: expected bool, got ${JSON.stringify(v)}`);
    return v;
  }
  if (type === "string" || type === "wstring") {
    if (typeof v !== "string") throw new Error(`${where}: expected string, got ${JSON.stringify(v)}`);
    return v;
  }
  if (type === "time" || type === "duration") {
    if (typeof v !== "object" || v === null) throw new Error(`${where}: expected {"sec", "nanosec"}, got ${JSON.stringify(v)}`);
    const keys = Object.keys(v).sort().join(",");
    if (keys !== "nanosec,sec") throw new Error(`${where}: expected exactly {"sec", "nanosec"}, got keys ${keys}`);
    return {
      sec: primitiveFromJson("int32", v.sec, `${where}.sec`),
      nanosec: primitiveFromJson("uint32", v.nanosec, `${where}.nanosec`),
    };
  }
  throw new Error(`${where}: unsupported primitive type ${type}`);
}

function messageFromJson(fields, v, defs, where) {
  if (typeof v !== "object" || v === null || Array.isArray(v)) {
    throw new Error(`${where}: expected an object, got ${JSON.stringify(v)}`);
  }
  const dataFields = fields.filter((f) => f.isConstant !== true);
  const known = new Set(dataFields.map((f) => f.name));
  for (const k of Object.keys(v)) if (!known.has(k)) throw new Error(`${where}: unknown field "${k}"`);
  const out = {};
  for (const f of dataFields) {
    const fw = where ? `${where}.${f.name}` : f.name;
    if (!(f.name in v)) throw new Error(`${fw}: missing`);
    const one = (x, w) => {
      if (f.isComplex === true) {
        const nested = defs.get(f.type);
        if (!nested) throw new Error(`${w}: unknown type ${f.type}`);
        return messageFromJson(nested, x, defs, w);
      }
      return primitiveFromJson(f.type, x, w);
    };
    if (f.isArray === true) {
      const a = v[f.name];
      if (!Array.isArray(a)) throw new Error(`${fw}: expected an array, got ${JSON.stringify(a)}`);
      if (f.arrayLength !== undefined && a.length !== f.arrayLength) {
        throw new Error(`${fw}: expected ${f.arrayLength} elements, got ${a.length}`);
      }
      if (f.arrayUpperBound !== undefined && a.length > f.arrayUpperBound) {
        throw new Error(`${fw}: at most ${f.arrayUpperBound} elements, got ${a.length}`);
      }
      out[f.name] = a.map((x, i) => one(x, `${fw}[${i}]`));
    } else {
      out[f.name] = one(v[f.name], fw);
    }
  }
  return out;
}

// ---- message values -> JSON ---------------------------------------------------------------------
// BigInt: decimal string. NaN/Infinity: "NaN", "Infinity", "-Infinity". Negative zero: "-0"
// (JSON.stringify writes -0 as 0, and encoding that back would change the sign bit). TypedArrays: arrays.
function toJson(v) {
  if (typeof v === "bigint") return v.toString();
  if (typeof v === "number") return Object.is(v, -0) ? "-0" : Number.isFinite(v) ? v : String(v);
  if (v === null || v === undefined) return null;
  if (ArrayBuffer.isView(v) || Array.isArray(v)) return Array.from(v, toJson);
  if (typeof v === "object") return Object.fromEntries(Object.entries(v).map(([k, x]) => [k, toJson(x)]));
  return v;
}

function run(request) {
  if (typeof request !== "object" || request === null) throw new Error("a request must be an object");
  if (request.op !== "decode" && request.op !== "encode") {
    throw new Error(`"op" must be "decode" or "encode", got ${JSON.stringify(request.op)}`);
  }
  const defs = definitionsFor(request);
  const root = defs.find((d) => !(d.definitions.length > 0 && d.definitions.every((f) => f.isConstant === true)));
  if (request.op === "decode") {
    if (typeof request.hex !== "string" || !/^([0-9a-fA-F]{2})*$/.test(request.hex)) {
      throw new Error('"hex" must be a string of hex digit pairs');
    }
    const bytes = Uint8Array.from(Buffer.from(request.hex, "hex"));
    const reader = new MessageReader(defs);
    const value = reader.readMessage(bytes);
    const result = { value: toJson(value) };
    const trailing = bytes.byteLength - reader.lastReadByteLength();
    if (trailing > 0) result.trailing_bytes = trailing;
    return result;
  }
  const byName = new Map(defs.map((d) => [d.name ?? "", d.definitions]));
  const value = messageFromJson(root.definitions, request.value, byName, "");
  const bytes = new MessageWriter(defs).writeMessage(value);
  return { hex: Buffer.from(bytes.buffer, bytes.byteOffset, bytes.byteLength).toString("hex") };
}

const chunks = [];
for await (const c of process.stdin) chunks.push(c);
let requests;
try {
  requests = JSON.parse(Buffer.concat(chunks).toString("utf8"));
} catch (e) {
  die(`stdin is not JSON: ${e.message}`);
}
if (!Array.isArray(requests)) die("stdin must hold a JSON array of requests");
const results = requests.map((r, i) => {
  try {
    return run(r);
  } catch (e) {
    return { error: `request ${i} (${r?.schema_name ?? "?"}): ${e?.message ?? e}` };
  }
});
process.stdout.write(JSON.stringify(results) + "\n");
