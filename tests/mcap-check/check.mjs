#!/usr/bin/env node
// Independent checker of an MCAP file with the readers Foxglove's own tools use.
// Usage: node check.mjs FILE.mcap [--sample TOPIC N]...
// Prints one JSON document on stdout (see README.md); exit 0 = no error, 1 = errors found,
// 2 = usage or read error (message on stderr).
import { open } from "node:fs/promises";

// Imported dynamically so that a missing `npm ci` is a usage error (exit 2), not exit 1.
let McapIndexedReader, McapStreamReader, loadDecompressHandlers, protobuf, descriptor;
let foxgloveJsonSchemas, Ajv, Ajv2019, Ajv2020, addFormats;
try {
  ({ McapIndexedReader, McapStreamReader } = await import("@mcap/core"));
  ({ loadDecompressHandlers } = await import("@mcap/support"));
  protobuf = (await import("protobufjs")).default;
  descriptor = (await import("protobufjs/ext/descriptor/index.js")).default;
  foxgloveJsonSchemas = (await import("@foxglove/schemas/jsonschema.js")).default;
  Ajv = (await import("ajv")).default;
  Ajv2019 = (await import("ajv/dist/2019.js")).default;
  Ajv2020 = (await import("ajv/dist/2020.js")).default;
  addFormats = (await import("ajv-formats")).default;
} catch (e) {
  process.stderr.write(`check.mjs: cannot load its dependencies (run \`npm ci\` in ${import.meta.dirname}): ${e.message}\n`);
  process.exit(2);
}

const MAX_ERRORS = 50;

class UsageError extends Error {}

function parseArgs(argv) {
  const samples = [];
  let file;
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === "--sample") {
      const topic = argv[i + 1];
      const n = Number(argv[i + 2]);
      if (topic === undefined || !Number.isInteger(n) || n < 0) {
        throw new UsageError("--sample needs TOPIC and a message index N >= 0");
      }
      samples.push({ topic, index: n });
      i += 2;
    } else if (a === "-h" || a === "--help") {
      throw new UsageError("");
    } else if (a.startsWith("--")) {
      throw new UsageError(`unknown option ${a}`);
    } else if (file === undefined) {
      file = a;
    } else {
      throw new UsageError(`more than one file: ${file}, ${a}`);
    }
  }
  if (file === undefined) throw new UsageError("no file given");
  return { file, samples };
}

// ---- JSON Schema validators -------------------------------------------------------------

function newAjv(cls, strict) {
  const ajv = new cls({ allErrors: true, strict });
  addFormats(ajv);
  return ajv;
}
const ajvs = {
  published: newAjv(Ajv, true),
  draft07: newAjv(Ajv, false),
  2019: newAjv(Ajv2019, false),
  2020: newAjv(Ajv2020, false),
};

// Published Foxglove JSON schemas, by title ("foxglove.SceneUpdate"). The package also
// exports `Time` as an alias of Timestamp (same title): the first one wins.
const published = new Map();
for (const schema of Object.values(foxgloveJsonSchemas)) {
  if (schema && typeof schema.title === "string" && !published.has(schema.title)) {
    published.set(schema.title, schema);
  }
}
const publishedValidators = new Map();
function publishedValidator(name) {
  if (!published.has(name)) return undefined;
  if (!publishedValidators.has(name)) {
    publishedValidators.set(name, ajvs.published.compile(published.get(name)));
  }
  return publishedValidators.get(name);
}

function embeddedValidator(schemaJson) {
  const s = typeof schemaJson.$schema === "string" ? schemaJson.$schema : "";
  const ajv = s.includes("2020-12") ? ajvs[2020] : s.includes("2019-09") ? ajvs[2019] : ajvs.draft07;
  // A schema with an $id can be compiled only once per Ajv instance.
  const { $id, ...rest } = schemaJson;
  return ajv.compile($id === undefined ? schemaJson : rest);
}

// ---- protobuf -> Foxglove JSON form -----------------------------------------------------

const LONG_TYPES = new Set(["int64", "uint64", "sint64", "fixed64", "sfixed64"]);

function toNumber(v) {
  if (v === null || v === undefined) return 0;
  if (typeof v === "number") return v;
  if (typeof v === "bigint") return Number(v);
  return Number(v.toString()); // protobufjs Long
}

function bytesToBase64(v) {
  if (v === null || v === undefined) return "";
  return Buffer.from(v.buffer, v.byteOffset, v.byteLength).toString("base64");
}

function scalarToJson(field, v) {
  if (field.resolvedType instanceof protobuf.Enum) return v ?? 0;
  if (field.type === "bytes") return bytesToBase64(v);
  if (LONG_TYPES.has(field.type)) return toNumber(v);
  return v ?? field.typeDefault;
}

function valueToJson(field, v) {
  if (field.resolvedType instanceof protobuf.Type) {
    return v === null || v === undefined ? null : messageToJson(field.resolvedType, v);
  }
  return scalarToJson(field, v);
}

// The JSON form Foxglove's JSON schemas describe: google.protobuf.Timestamp and Duration as
// {sec, nsec}, bytes as base64, enums and 64-bit integers as numbers, proto3 defaults
// present, unset singular sub-messages as null (so a required one fails validation), unset
// fields with explicit presence (proto3 `optional`, oneof members) left out.
function messageToJson(type, msg) {
  const name = type.fullName;
  if (name === ".google.protobuf.Timestamp" || name === ".google.protobuf.Duration") {
    return { sec: toNumber(msg.seconds), nsec: msg.nanos ?? 0 };
  }
  const out = {};
  for (const field of type.fieldsArray) {
    field.resolve();
    const v = msg[field.name];
    if (field.map) {
      const obj = {};
      for (const [k, mv] of Object.entries(v ?? {})) obj[k] = valueToJson(field, mv);
      out[field.name] = obj;
    } else if (field.repeated) {
      out[field.name] = (v ?? []).map((e) => valueToJson(field, e));
    } else if (field.partOf && !Object.prototype.hasOwnProperty.call(msg, field.name)) {
      // explicit presence and not set: absent from the JSON form
    } else {
      out[field.name] = valueToJson(field, v);
    }
  }
  return out;
}

// Fields of the protobuf type that the published JSON schema does not describe (recursive):
// not an error (a viewer decodes protobuf with the file's own descriptor) but worth a warning.
function extraFields(type, schema, path, out, seen = new Set()) {
  if (!schema || typeof schema !== "object") return out;
  const key = `${type.fullName} ${path}`;
  if (seen.has(key)) return out;
  seen.add(key);
  const name = type.fullName;
  if (name === ".google.protobuf.Timestamp" || name === ".google.protobuf.Duration") return out;
  const props = schema.properties ?? {};
  for (const field of type.fieldsArray) {
    field.resolve();
    const p = `${path}/${field.name}`;
    if (!(field.name in props)) {
      out.push(p);
      continue;
    }
    if (field.resolvedType instanceof protobuf.Type) {
      const sub = field.repeated ? props[field.name].items : props[field.name];
      extraFields(field.resolvedType, sub, p, out, seen);
    }
  }
  return out;
}

// ---- reading ----------------------------------------------------------------------------

class FileReadable {
  constructor(handle, size) {
    this.handle = handle;
    this.fileSize = size;
  }
  async size() {
    return BigInt(this.fileSize);
  }
  async read(offset, size) {
    const n = Number(size);
    const buf = new Uint8Array(n);
    let done = 0;
    while (done < n) {
      const { bytesRead } = await this.handle.read(buf, done, n - done, Number(offset) + done);
      if (bytesRead === 0) throw new Error(`read past end of file at ${Number(offset) + done}`);
      done += bytesRead;
    }
    return buf;
  }
}

function ajvErrors(errors) {
  return (errors ?? []).map((e) => ({ path: e.instancePath || "/", message: e.message, schemaPath: e.schemaPath }));
}

async function check({ file, samples }) {
  let handle;
  try {
    handle = await open(file, "r");
  } catch (e) {
    throw new UsageError(`cannot open ${file}: ${e.message}`);
  }
  const errors = [];
  let errorCount = 0;
  const warnings = [];
  const addError = (e) => {
    errorCount++;
    if (errors.length < MAX_ERRORS) errors.push(e);
  };
  try {
    const { size } = await handle.stat();
    const decompressHandlers = await loadDecompressHandlers();
    let reader;
    try {
      reader = await McapIndexedReader.Initialize({
        readable: new FileReadable(handle, size),
        decompressHandlers,
      });
    } catch (e) {
      throw new UsageError(`McapIndexedReader cannot open ${file}: ${e.message}`);
    }

    const library = reader.header.library;
    if (typeof library !== "string" || library.trim() === "") {
      addError({ kind: "header", message: "header library field is empty" });
    }
    const stats = reader.statistics;
    if (stats === undefined) addError({ kind: "statistics", message: "no Statistics record in the summary" });

    // One decoder per channel.
    const channels = new Map();
    for (const [id, ch] of [...reader.channelsById].sort((a, b) => a[0] - b[0])) {
      const schema = reader.schemasById.get(ch.schemaId);
      const info = {
        id,
        topic: ch.topic,
        schema: schema?.name ?? null,
        schemaEncoding: schema?.encoding ?? null,
        encoding: ch.messageEncoding,
        count: 0,
        firstLogTime: null,
        lastLogTime: null,
        decode: undefined,
      };
      const chError = (message) => addError({ kind: "channel", topic: ch.topic, message });
      try {
        if (schema === undefined) {
          chError(`channel has no schema (schemaId ${ch.schemaId}), message encoding ${ch.messageEncoding}`);
        } else if (schema.encoding === "protobuf" && ch.messageEncoding === "protobuf") {
          const root = protobuf.Root.fromDescriptor(descriptor.FileDescriptorSet.decode(schema.data));
          const type = root.lookupType(schema.name);
          const validate = publishedValidator(schema.name);
          if (validate === undefined) {
            chError(`protobuf schema ${schema.name} has no published Foxglove JSON schema`);
          } else {
            for (const p of extraFields(type, published.get(schema.name), "", [])) {
              warnings.push({ topic: ch.topic, message: `protobuf field ${p} of ${schema.name} is not in the published JSON schema` });
            }
            info.decode = (data) => {
              const json = messageToJson(type, type.decode(data));
              return { json, results: [["published", validate]] };
            };
          }
        } else if (schema.encoding === "jsonschema" && ch.messageEncoding === "json") {
          const schemaJson = JSON.parse(new TextDecoder("utf-8", { fatal: true }).decode(schema.data));
          const validators = [["embedded", embeddedValidator(schemaJson)]];
          const pub = publishedValidator(schema.name);
          if (pub !== undefined) validators.push(["published", pub]);
          else if (schema.name.startsWith("foxglove.")) chError(`no published Foxglove JSON schema named ${schema.name}`);
          const text = new TextDecoder("utf-8", { fatal: true });
          info.decode = (data) => ({ json: JSON.parse(text.decode(data)), results: validators });
        } else {
          chError(`unsupported schema encoding ${JSON.stringify(schema.encoding)} with message encoding ${JSON.stringify(ch.messageEncoding)}`);
        }
      } catch (e) {
        chError(`cannot load schema ${schema?.name}: ${e.message}`);
      }
      channels.set(id, info);
    }

    const wanted = new Map(samples.map((s) => [`${s.topic}\u0000${s.index}`, s]));
    const sampleOut = [];
    let total = 0;
    for await (const m of reader.readMessages()) {
      total++;
      const info = channels.get(m.channelId);
      if (info === undefined) {
        addError({ kind: "message", channelId: m.channelId, logTime: String(m.logTime), message: "message on unknown channel" });
        continue;
      }
      const index = info.count++;
      if (info.firstLogTime === null) info.firstLogTime = m.logTime;
      info.lastLogTime = m.logTime;
      const where = { topic: info.topic, index, logTime: String(m.logTime) };
      if (stats !== undefined && (m.logTime < stats.messageStartTime || m.logTime > stats.messageEndTime)) {
        addError({ kind: "logTime", ...where, message: `logTime outside statistics ${stats.messageStartTime}..${stats.messageEndTime}` });
      }
      if (info.decode === undefined) continue;
      let decoded;
      try {
        decoded = info.decode(m.data);
      } catch (e) {
        addError({ kind: "decode", ...where, message: e.message });
        continue;
      }
      for (const [against, validate] of decoded.results) {
        if (!validate(decoded.json)) {
          for (const e of ajvErrors(validate.errors)) addError({ kind: "schema", ...where, against, ...e });
        }
      }
      const s = wanted.get(`${info.topic}\u0000${index}`);
      if (s !== undefined) sampleOut.push({ topic: info.topic, index, logTime: String(m.logTime), data: decoded.json });
    }

    // Statistics against what was read.
    if (stats !== undefined) {
      if (BigInt(total) !== stats.messageCount) {
        addError({ kind: "statistics", message: `statistics messageCount ${stats.messageCount}, read ${total}` });
      }
      for (const info of channels.values()) {
        const n = stats.channelMessageCounts.get(info.id);
        if (n !== undefined && n !== BigInt(info.count)) {
          addError({ kind: "statistics", topic: info.topic, message: `statistics channelMessageCounts ${n}, read ${info.count}` });
        }
      }
    }

    // File order: the indexed reader yields messages sorted by logTime, so per-channel order
    // as written is checked with a streaming pass (McapStreamReader, used for unindexed files).
    await checkFileOrder(handle, size, decompressHandlers, channels, total, addError);

    // Samples in the order asked for.
    const samplesOut = [];
    for (const s of samples) {
      const found = sampleOut.find((o) => o.topic === s.topic && o.index === s.index);
      if (found === undefined) {
        addError({ kind: "sample", topic: s.topic, index: s.index, message: `no decodable message ${s.index} on topic ${s.topic}` });
      } else {
        samplesOut.push(found);
      }
    }

    const attachments = [];
    for (const a of reader.attachmentIndexes) {
      attachments.push({ name: a.name, mediaType: a.mediaType, size: String(a.dataSize), logTime: String(a.logTime) });
    }
    try {
      for await (const _ of reader.readAttachments({ validateCrcs: true })) {
        // reading them checks their offsets and CRCs
      }
    } catch (e) {
      addError({ kind: "attachment", message: e.message });
    }
    const metadata = [];
    try {
      for await (const md of reader.readMetadata()) {
        metadata.push({ name: md.name, map: Object.fromEntries(md.metadata) });
      }
    } catch (e) {
      addError({ kind: "metadata", message: e.message });
    }
    if (metadata.length !== reader.metadataIndexes.length) {
      addError({ kind: "metadata", message: `${reader.metadataIndexes.length} metadata indexes, ${metadata.length} records read` });
    }

    const out = {
      library,
      profile: reader.header.profile,
      channels: [...channels.values()].map((c) => ({
        topic: c.topic,
        schema: c.schema,
        schemaEncoding: c.schemaEncoding,
        encoding: c.encoding,
        count: c.count,
        firstLogTime: c.firstLogTime === null ? null : String(c.firstLogTime),
        lastLogTime: c.lastLogTime === null ? null : String(c.lastLogTime),
      })),
      messageStartTime: stats ? String(stats.messageStartTime) : null,
      messageEndTime: stats ? String(stats.messageEndTime) : null,
      attachments,
      metadata,
      warnings,
      errors,
      errorCount,
    };
    if (samples.length > 0) out.samples = samplesOut;
    return out;
  } finally {
    await handle.close();
  }
}

async function checkFileOrder(handle, size, decompressHandlers, channels, total, addError) {
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  const last = new Map();
  const perChannel = new Map();
  let count = 0;
  const buf = new Uint8Array(1 << 20);
  let pos = 0;
  const drain = () => {
    for (let r; (r = stream.nextRecord()) !== undefined; ) {
      if (r.type !== "Message") continue;
      count++;
      const fileIndex = perChannel.get(r.channelId) ?? 0;
      perChannel.set(r.channelId, fileIndex + 1);
      const prev = last.get(r.channelId);
      if (prev !== undefined && r.logTime < prev) {
        const topic = channels.get(r.channelId)?.topic;
        addError({ kind: "order", topic, fileIndex, logTime: String(r.logTime), message: `logTime ${r.logTime} after ${prev} on the same channel (file order)` });
      }
      last.set(r.channelId, r.logTime);
    }
  };
  try {
    while (pos < size) {
      const { bytesRead } = await handle.read(buf, 0, buf.length, pos);
      if (bytesRead === 0) break;
      pos += bytesRead;
      stream.append(buf.slice(0, bytesRead));
      drain();
    }
    if (!stream.done()) addError({ kind: "stream", message: "McapStreamReader: file ends before the footer" });
  } catch (e) {
    addError({ kind: "stream", message: `McapStreamReader: ${e.message}` });
    return;
  }
  if (count !== total) addError({ kind: "stream", message: `McapStreamReader read ${count} messages, McapIndexedReader ${total}` });
}

async function main() {
  let args;
  try {
    args = parseArgs(process.argv.slice(2));
    const out = await check(args);
    process.stdout.write(JSON.stringify(out, null, 2) + "\n");
    process.exitCode = out.errorCount === 0 ? 0 : 1;
  } catch (e) {
    if (e instanceof UsageError) {
      if (e.message) process.stderr.write(`check.mjs: ${e.message}\n`);
      process.stderr.write("usage: node check.mjs FILE.mcap [--sample TOPIC N]...\n");
    } else {
      process.stderr.write(`check.mjs: read error: ${e.stack ?? e}\n`);
    }
    process.exitCode = 2;
  }
}

await main();
