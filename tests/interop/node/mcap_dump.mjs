#!/usr/bin/env node
// An independent MCAP checker built on the MCAP project's own TypeScript reader (@mcap/core) and
// Foxglove's ROS 2 CDR decoder: opens FILE.mcap, validates it (CRCs included) and prints one JSON
// document describing it and every decoded message. Exit 1, with the file and the reason on stderr,
// on any validation or decode failure. See README.md for the output and the conventions.
//
// Usage: RSOI_NODE_MODULES=<build>/node/node_modules node mcap_dump.mjs [--max-array N] [--no-messages] FILE.mcap

import fs from "node:fs/promises";
import { createRequire } from "node:module";
import path from "node:path";
import zlib from "node:zlib";

const usage = "usage: mcap_dump.mjs [--max-array N] [--no-messages] FILE.mcap";

function fail(message) {
  process.stderr.write(`mcap_dump.mjs: ${message}\n`);
  process.exit(1);
}

if (!process.env.RSOI_NODE_MODULES) {
  fail("RSOI_NODE_MODULES is not set (it names <build>/node/node_modules; scripts/setup installs it)");
}
const require = createRequire(path.join(process.env.RSOI_NODE_MODULES, "noop.js"));
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { loadDecompressHandlers } = require("@mcap/support");
const { FileHandleReadable } = require("@mcap/nodejs");
const { parse: parseMessageDefinition } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");

// ---- arguments ----------------------------------------------------------------------------------
let maxArray = 64;
let printMessages = true;
let file;
{
  const args = process.argv.slice(2);
  for (let i = 0; i < args.length; ++i) {
    const a = args[i];
    if (a === "--max-array") {
      const n = Number(args[++i]);
      if (!Number.isInteger(n) || n < 0) fail(`--max-array needs a non-negative integer (${usage})`);
      maxArray = n;
    } else if (a === "--no-messages") {
      printMessages = false;
    } else if (a.startsWith("--")) {
      fail(`unknown option ${a} (${usage})`);
    } else if (file === undefined) {
      file = a;
    } else {
      fail(`one file only (${usage})`);
    }
  }
  if (file === undefined) fail(usage);
}

// ---- JSON conventions ---------------------------------------------------------------------------
// BigInt: decimal string. NaN/Infinity: "NaN", "Infinity", "-Infinity". TypedArrays and arrays:
// plain arrays; longer than maxArray: {"length": n, "head": [the first maxArray elements]}.
// Maps: objects.
function toJson(v) {
  if (typeof v === "bigint") return v.toString();
  if (typeof v === "number") return Number.isFinite(v) ? v : String(v);
  if (v === null || v === undefined) return null;
  if (ArrayBuffer.isView(v) || Array.isArray(v)) {
    const n = v.length;
    const head = [];
    for (let i = 0; i < Math.min(n, maxArray); ++i) head.push(toJson(v[i]));
    return n > maxArray ? { length: n, head } : head;
  }
  if (v instanceof Map) return Object.fromEntries([...v].map(([k, x]) => [String(k), toJson(x)]));
  if (typeof v === "object") return Object.fromEntries(Object.entries(v).map(([k, x]) => [k, toJson(x)]));
  return v;
}
const mapToObject = (m) => Object.fromEntries(m ?? new Map());
// The Statistics record as @mcap/core parses it (camelCase fields), without its "type".
function statisticsJson(s) {
  const { type: _type, ...fields } = s;
  return toJson(fields);
}

// ---- decoding ---------------------------------------------------------------------------------
// One decoder per channel: ros2msg + cdr through @foxglove/rosmsg2-serialization; json parsed;
// other encodings are not decoded (value null, size in bytes).
function makeDecoder(channel, schema) {
  const enc = channel.messageEncoding;
  if (enc === "cdr") {
    if (!schema) throw new Error(`channel ${channel.id} (${channel.topic}): cdr messages without a schema`);
    if (schema.encoding !== "ros2msg") {
      throw new Error(`channel ${channel.id} (${channel.topic}): schema encoding "${schema.encoding}" is not supported (ros2msg only)`);
    }
    const text = new TextDecoder("utf-8", { fatal: true }).decode(schema.data);
    const reader = new MessageReader(parseMessageDefinition(text, { ros2: true }));
    return (data) => {
      const value = reader.readMessage(data);
      const trailing = data.byteLength - reader.lastReadByteLength();
      return { value, trailing };
    };
  }
  if (enc === "json") return (data) => ({ value: JSON.parse(new TextDecoder().decode(data)), trailing: 0 });
  return (data) => ({ value: null, size: data.byteLength, trailing: 0 });
}

// Reads a whole file region through a fresh buffer per read (FileHandleReadable reuses one).
function copyingReadable(handle) {
  const inner = new FileHandleReadable(handle);
  return { size: () => inner.size(), read: async (offset, length) => (await inner.read(offset, length)).slice() };
}

async function crcOfRange(handle, end) {
  let crc = 0;
  const step = 16 << 20;
  const buf = Buffer.alloc(step);
  for (let pos = 0; pos < end; pos += step) {
    const n = Math.min(step, end - pos);
    const { bytesRead } = await handle.read(buf, 0, n, pos);
    if (bytesRead !== n) throw new Error(`short read at byte ${pos}`);
    crc = zlib.crc32(buf.subarray(0, n), crc);
  }
  return crc >>> 0;
}

async function main() {
  const decompressHandlers = await loadDecompressHandlers();
  const out = {
    indexed: true,
    profile: "",
    library: "",
    channels: [],
    metadata: [],
    statistics: null,
    messages: [],
  };
  const schemas = new Map();
  const channels = new Map();
  const counts = new Map();
  const decoders = new Map();
  const raw = []; // [{channelId, sequence, logTime, publishTime, data}]

  let handle;
  try {
    handle = await fs.open(file, "r");
  } catch (e) {
    fail(`${file}: ${e.message}`);
  }

  let indexed;
  let indexedError;
  try {
    indexed = await McapIndexedReader.Initialize({ readable: copyingReadable(handle), decompressHandlers });
  } catch (e) {
    indexedError = e;
  }

  if (indexed) {
    out.profile = indexed.header.profile;
    out.library = indexed.header.library;
    for (const [id, s] of indexed.schemasById) schemas.set(id, s);
    for (const [id, c] of indexed.channelsById) channels.set(id, c);
    if (indexed.statistics) out.statistics = statisticsJson(indexed.statistics);
    for await (const m of indexed.readMetadata()) out.metadata.push({ name: m.name, metadata: mapToObject(m.metadata) });
    // The data section CRC, which readMessages does not check.
    if (indexed.dataSectionCrc !== undefined && indexed.dataEndOffset !== undefined) {
      const crc = await crcOfRange(handle, Number(indexed.dataEndOffset));
      if (crc !== indexed.dataSectionCrc) {
        throw new Error(`data section CRC mismatch: DataEnd says ${indexed.dataSectionCrc}, computed ${crc}`);
      }
    }
    for await (const m of indexed.readMessages({ validateCrcs: true })) raw.push(m);
  } else {
    // No usable index (a truncated file): read forward as far as the records are complete.
    out.indexed = false;
    out.indexed_error = String(indexedError?.message ?? indexedError);
    const reader = new McapStreamReader({ includeChunks: true, decompressHandlers, validateCrcs: true });
    reader.append(await fs.readFile(file));
    for (let r; (r = reader.nextRecord()); ) {
      switch (r.type) {
        case "Header":
          out.profile = r.profile;
          out.library = r.library;
          break;
        case "Schema":
          schemas.set(r.id, r);
          break;
        case "Channel":
          channels.set(r.id, r);
          break;
        case "Message":
          raw.push(r);
          break;
        case "Metadata":
          out.metadata.push({ name: r.name, metadata: mapToObject(r.metadata) });
          break;
        case "Statistics":
          out.statistics = statisticsJson(r);
          break;
        default:
          break;
      }
    }
    out.complete = reader.done();
    out.unparsed_bytes = reader.bytesRemaining();
    // Stream order is file order: sort by log time (stable) like the indexed reader.
    raw.sort((a, b) => (a.logTime < b.logTime ? -1 : a.logTime > b.logTime ? 1 : 0));
  }
  await handle.close();

  for (const m of raw) {
    const channel = channels.get(m.channelId);
    if (!channel) throw new Error(`message on channel ${m.channelId}, which has no Channel record`);
    let decode = decoders.get(m.channelId);
    if (!decode) {
      const schema = channel.schemaId === 0 ? undefined : schemas.get(channel.schemaId);
      if (channel.schemaId !== 0 && !schema) {
        throw new Error(`channel ${channel.id} (${channel.topic}) names schema ${channel.schemaId}, which has no Schema record`);
      }
      decode = makeDecoder(channel, schema);
      decoders.set(m.channelId, decode);
    }
    counts.set(m.channelId, (counts.get(m.channelId) ?? 0) + 1);
    let decoded;
    try {
      decoded = decode(m.data);
    } catch (e) {
      throw new Error(`channel ${channel.id} (${channel.topic}), message at log time ${m.logTime}: ${e.message}`);
    }
    if (printMessages) {
      const entry = {
        topic: channel.topic,
        log_time: m.logTime.toString(),
        publish_time: m.publishTime.toString(),
        sequence: m.sequence,
        value: toJson(decoded.value),
      };
      if (decoded.size !== undefined) entry.size = decoded.size;
      if (decoded.trailing > 0) entry.trailing_bytes = decoded.trailing;
      out.messages.push(entry);
    }
  }
  for (const [id, c] of [...channels].sort((a, b) => a[0] - b[0])) {
    const schema = schemas.get(c.schemaId);
    out.channels.push({
      id,
      topic: c.topic,
      schema: schema?.name ?? "",
      schema_encoding: schema?.encoding ?? "",
      message_encoding: c.messageEncoding,
      metadata: mapToObject(c.metadata),
      count: counts.get(id) ?? 0,
    });
  }
  if (!printMessages) delete out.messages;
  process.stdout.write(JSON.stringify(out, null, 1) + "\n");
}

main().catch((e) => fail(`${file}: ${e?.message ?? e}`));
