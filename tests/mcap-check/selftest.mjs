// Self-test of check.mjs: writes small MCAP files with @mcap/core's McapWriter and checks
// what check.mjs says about them. Run with `npm test` in this folder.
//
// The protobuf messages are encoded with a FileDescriptorSet built here from the .proto text
// that @foxglove/schemas generates for its own schemas (its `internal` generateProto), so the
// test does not depend on the Rust `foxglove` crate it is meant to check.
import { test } from "node:test";
import assert from "node:assert/strict";
import { spawnSync } from "node:child_process";
import { mkdtempSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { McapWriter, TempBuffer } from "@mcap/core";
import protobuf from "protobufjs";
import descriptor from "protobufjs/ext/descriptor/index.js";
import internal from "@foxglove/schemas/internal.js";
import foxgloveJsonSchemas from "@foxglove/schemas/jsonschema.js";
import * as zstd from "@foxglove/wasm-zstd";

const CHECK = join(import.meta.dirname, "check.mjs");
const dir = mkdtempSync(join(tmpdir(), "mcap-check-"));
// MCAP_CHECK_KEEP=1 keeps the written files (their folder is printed) for a look.
if (process.env.MCAP_CHECK_KEEP) console.log(`files kept in ${dir}`);
else process.on("exit", () => rmSync(dir, { recursive: true, force: true }));

// ---- a protobuf Root for some Foxglove schemas, from Foxglove's own .proto generator -----

const WKT = {
  "google.protobuf.Timestamp": 'syntax = "proto3"; package google.protobuf; message Timestamp { int64 seconds = 1; int32 nanos = 2; }',
  "google.protobuf.Duration": 'syntax = "proto3"; package google.protobuf; message Duration { int64 seconds = 1; int32 nanos = 2; }',
};

function foxgloveRoot(names) {
  const root = new protobuf.Root();
  const done = new Set();
  const add = (schema) => {
    const key = schema.protoEquivalent ?? schema.name;
    if (done.has(key)) return;
    done.add(key);
    if (schema.protoEquivalent !== undefined) {
      protobuf.parse(WKT[schema.protoEquivalent], root, { keepCase: true });
      return;
    }
    const enums = Object.values(internal.foxgloveEnumSchemas).filter((e) => e.parentSchemaName === schema.name);
    protobuf.parse(internal.generateProto(schema, enums), root, { keepCase: true });
    for (const f of schema.fields) if (f.type.type === "nested") add(f.type.schema);
  };
  for (const n of names) add(internal.foxgloveMessageSchemas[n]);
  root.resolveAll();
  return root;
}

const root = foxgloveRoot(["FrameTransforms", "SceneUpdate"]);
const fds = descriptor.FileDescriptorSet.encode(root.toDescriptor("proto3")).finish();
const FrameTransforms = root.lookupType("foxglove.FrameTransforms");
const SceneUpdate = root.lookupType("foxglove.SceneUpdate");
const enc = (type, obj) => {
  const err = type.verify(obj);
  if (err) throw new Error(`${type.name}: ${err}`);
  return type.encode(type.fromObject(obj)).finish();
};

// A descriptor for a protobuf type with no published Foxglove JSON schema.
const otherRoot = protobuf.parse('syntax = "proto3"; package pgsel; message Thing { double x = 1; }', { keepCase: true }).root;
const otherFds = descriptor.FileDescriptorSet.encode(otherRoot.toDescriptor("proto3")).finish();

// ---- writing ----------------------------------------------------------------------------

const T0 = 1_700_000_000_000_000_000n;
const utf8 = (s) => new TextEncoder().encode(s);

async function writeMcap(name, { library = "pgsel-selftest", compress = false, build, afterBuild }) {
  await zstd.isLoaded;
  const buf = new TempBuffer();
  const w = new McapWriter({
    writable: buf,
    chunkSize: 512,
    compressChunk: compress ? (d) => ({ compression: "zstd", compressedData: zstd.compress(d) }) : undefined,
  });
  await w.start({ library, profile: "" });
  const channel = async (topic, schemaName, schemaEncoding, data, messageEncoding) => {
    const schemaId = await w.registerSchema({ name: schemaName, encoding: schemaEncoding, data });
    return w.registerChannel({ schemaId, topic, messageEncoding, metadata: new Map() });
  };
  let seq = 0;
  const msg = (channelId, logTime, data) => w.addMessage({ channelId, sequence: seq++, logTime, publishTime: logTime, data });
  await build({ w, channel, msg });
  afterBuild?.(w);
  await w.end();
  const path = join(dir, name);
  writeFileSync(path, buf.get());
  return path;
}

function run(...args) {
  const r = spawnSync(process.execPath, [CHECK, ...args], { encoding: "utf8" });
  let out;
  try {
    out = JSON.parse(r.stdout);
  } catch {
    out = undefined;
  }
  return { status: r.status, out, stdout: r.stdout, stderr: r.stderr };
}

const tf = (sec, nanos, x) => ({
  transforms: [
    {
      timestamp: { seconds: sec, nanos },
      parent_frame_id: "world",
      child_frame_id: "tool",
      translation: { x, y: 2, z: 3 },
      rotation: { x: 0, y: 0, z: 0, w: 1 },
    },
  ],
});
const pose = { position: { x: 0, y: 0, z: 0 }, orientation: { x: 0, y: 0, z: 0, w: 1 } };
const color = { r: 1, g: 0.5, b: 0, a: 1 };
const MODEL = Uint8Array.from([0, 1, 2, 250, 255]);
const scene = {
  entities: [
    {
      timestamp: { seconds: 1_700_000_000, nanos: 5 },
      frame_id: "world",
      id: "grasp-0",
      lifetime: { seconds: 2, nanos: 500 },
      frame_locked: true,
      cubes: [{ pose, size: { x: 0.1, y: 0.2, z: 0.3 }, color }],
      lines: [{ type: 2, pose, thickness: 2, scale_invariant: true, points: [{ x: 0, y: 0, z: 0 }, { x: 1, y: 0, z: 0 }], color, indices: [0, 1] }],
      texts: [{ pose, billboard: true, font_size: 12, scale_invariant: true, color, text: "rank 1" }],
      triangles: [{ pose, points: [{ x: 0, y: 0, z: 0 }, { x: 1, y: 0, z: 0 }, { x: 0, y: 1, z: 0 }], color }],
      models: [{ pose, scale: { x: 1, y: 1, z: 1 }, color, media_type: "model/stl", data: MODEL }],
    },
  ],
};
const statusSchema = utf8(
  JSON.stringify({
    $schema: "https://json-schema.org/draft/2020-12/schema",
    type: "object",
    properties: { rank: { type: "integer", minimum: 0 }, label: { type: "string" } },
    required: ["rank", "label"],
  }),
);
const logSchema = utf8(JSON.stringify(foxgloveJsonSchemas.Log));
const logMsg = { timestamp: { sec: 1_700_000_000, nsec: 0 }, level: 2, message: "ok", name: "pgsel", file: "x.rs", line: 3 };

// ---- tests ------------------------------------------------------------------------------

test("valid protobuf (FrameTransforms, SceneUpdate) and json messages: exit 0", async () => {
  const path = await writeMcap("valid.mcap", {
    compress: true,
    build: async ({ w, channel, msg }) => {
      const t = await channel("/tf", "foxglove.FrameTransforms", "protobuf", fds, "protobuf");
      const s = await channel("/scene", "foxglove.SceneUpdate", "protobuf", fds, "protobuf");
      const st = await channel("/status", "pgsel.Status", "jsonschema", statusSchema, "json");
      const lg = await channel("/log", "foxglove.Log", "jsonschema", logSchema, "json");
      await msg(t, T0, enc(FrameTransforms, tf(1_700_000_000, 0, 1)));
      await msg(s, T0, enc(SceneUpdate, scene));
      await msg(st, T0 + 1n, utf8(JSON.stringify({ rank: 0, label: "best" })));
      await msg(lg, T0 + 1n, utf8(JSON.stringify(logMsg)));
      await msg(t, T0 + 10n, enc(FrameTransforms, tf(1_700_000_001, 999_999_999, 1.5)));
      await w.addAttachment({ name: "ranking.json", mediaType: "application/json", logTime: 0n, createTime: 0n, data: utf8("{}") });
      await w.addMetadata({ name: "pgsel", metadata: new Map([["version", "0.1.0"]]) });
    },
  });
  const r = run(path, "--sample", "/tf", "1", "--sample", "/scene", "0");
  assert.equal(r.status, 0, r.stdout + r.stderr);
  assert.equal(r.out.errorCount, 0);
  assert.deepEqual(r.out.errors, []);
  assert.equal(r.out.library, "pgsel-selftest");
  const byTopic = Object.fromEntries(r.out.channels.map((c) => [c.topic, c]));
  assert.deepEqual(byTopic["/tf"], {
    topic: "/tf",
    schema: "foxglove.FrameTransforms",
    schemaEncoding: "protobuf",
    encoding: "protobuf",
    count: 2,
    firstLogTime: String(T0),
    lastLogTime: String(T0 + 10n),
  });
  assert.equal(byTopic["/status"].count, 1);
  assert.equal(byTopic["/log"].count, 1);
  assert.deepEqual(r.out.attachments, [{ name: "ranking.json", mediaType: "application/json", size: "2", logTime: "0" }]);
  assert.deepEqual(r.out.metadata, [{ name: "pgsel", map: { version: "0.1.0" } }]);
  assert.deepEqual(r.out.warnings, []);
  // The JSON form: Timestamp -> {sec, nsec}, Duration likewise, bytes -> base64, enum -> number.
  const [tfSample, sceneSample] = r.out.samples;
  assert.equal(tfSample.index, 1);
  assert.deepEqual(tfSample.data.transforms[0].timestamp, { sec: 1_700_000_001, nsec: 999_999_999 });
  assert.deepEqual(tfSample.data.transforms[0].translation, { x: 1.5, y: 2, z: 3 });
  const e = sceneSample.data.entities[0];
  assert.deepEqual(e.lifetime, { sec: 2, nsec: 500 });
  assert.deepEqual(e.timestamp, { sec: 1_700_000_000, nsec: 5 });
  assert.equal(e.lines[0].type, 2);
  assert.equal(e.models[0].data, Buffer.from(MODEL).toString("base64"));
  assert.equal(e.models[0].url, ""); // a proto3 default, present in the JSON form
  assert.deepEqual(e.triangles[0].colors, []);
  assert.deepEqual(e.arrows, []);
});

test("invalid messages: exit 1, errors name topic, index and path", async () => {
  const path = await writeMcap("invalid.mcap", {
    library: "",
    build: async ({ channel, msg }) => {
      const t = await channel("/tf", "foxglove.FrameTransforms", "protobuf", fds, "protobuf");
      const st = await channel("/status", "pgsel.Status", "jsonschema", statusSchema, "json");
      const lg = await channel("/log", "foxglove.Log", "jsonschema", utf8("{}"), "json");
      const th = await channel("/thing", "pgsel.Thing", "protobuf", otherFds, "protobuf");
      const ros = await channel("/ros", "std_msgs/String", "ros1msg", utf8("string data"), "ros1");
      const ord = await channel("/order", "pgsel.Status", "jsonschema", statusSchema, "json");
      await msg(t, T0, enc(FrameTransforms, tf(1_700_000_000, 0, 1))); // valid
      // nanos out of range, translation unset: both break the published FrameTransforms schema
      const bad = tf(1_700_000_000, 1_500_000_000, 1);
      delete bad.transforms[0].translation;
      await msg(t, T0 + 1n, enc(FrameTransforms, bad));
      await msg(st, T0, utf8(JSON.stringify({ rank: 1, label: "ok" }))); // valid
      await msg(st, T0 + 2n, utf8(JSON.stringify({ rank: "first" }))); // wrong type, no label
      await msg(st, T0 + 3n, utf8("{not json"));
      await msg(lg, T0, utf8(JSON.stringify({ ...logMsg, level: "INFO" }))); // embedded {} passes, published fails
      await msg(th, T0, otherRoot.lookupType("pgsel.Thing").encode({ x: 1 }).finish());
      await msg(ros, T0, utf8("xx"));
      await msg(ord, T0 + 5n, utf8(JSON.stringify({ rank: 1, label: "a" })));
      await msg(ord, T0 + 4n, utf8(JSON.stringify({ rank: 2, label: "b" }))); // earlier than the one before, in file order
    },
  });
  const r = run(path);
  assert.equal(r.status, 1, r.stdout + r.stderr);
  assert.ok(r.out.errorCount >= 9, JSON.stringify(r.out.errors, null, 1));
  assert.equal(r.out.errorCount, r.out.errors.length);
  const has = (pred, what) => assert.ok(r.out.errors.some(pred), `${what}: ${JSON.stringify(r.out.errors, null, 1)}`);
  has((e) => e.kind === "header" && /library/.test(e.message), "empty library");
  has((e) => e.topic === "/tf" && e.index === 1 && e.logTime === String(T0 + 1n) && e.path === "/transforms/0/timestamp/nsec", "nsec > 999999999");
  has((e) => e.topic === "/tf" && e.index === 1 && e.path === "/transforms/0/translation", "unset translation");
  assert.ok(!r.out.errors.some((e) => e.topic === "/tf" && e.index === 0), "valid /tf message 0 flagged");
  has((e) => e.topic === "/status" && e.index === 1 && e.against === "embedded" && e.path === "/rank", "rank not an integer");
  has((e) => e.topic === "/status" && e.index === 1 && /label/.test(e.message), "label missing");
  has((e) => e.topic === "/status" && e.index === 2 && e.kind === "decode", "not JSON");
  assert.ok(!r.out.errors.some((e) => e.topic === "/status" && e.index === 0), "valid /status message 0 flagged");
  has((e) => e.topic === "/log" && e.against === "published" && e.path === "/level", "published foxglove.Log");
  has((e) => e.topic === "/thing" && /no published Foxglove JSON schema/.test(e.message), "unknown protobuf schema name");
  has((e) => e.topic === "/ros" && /unsupported/.test(e.message), "ros1msg");
  has((e) => e.topic === "/order" && e.kind === "order", "file order");
});

test("a message outside the statistics' time range: exit 1", async () => {
  const path = await writeMcap("stats.mcap", {
    build: async ({ channel, msg }) => {
      const st = await channel("/status", "pgsel.Status", "jsonschema", statusSchema, "json");
      await msg(st, T0, utf8(JSON.stringify({ rank: 1, label: "a" })));
      await msg(st, T0 + 100n, utf8(JSON.stringify({ rank: 2, label: "b" })));
    },
    afterBuild: (w) => {
      w.statistics.messageEndTime = T0 + 50n; // the writer's own bookkeeping, made wrong
    },
  });
  const r = run(path);
  assert.equal(r.status, 1, r.stdout + r.stderr);
  assert.ok(r.out.errors.some((e) => e.kind === "logTime" && e.topic === "/status" && e.index === 1), JSON.stringify(r.out.errors));
  assert.equal(r.out.errorCount, 1, JSON.stringify(r.out.errors));
});

test("usage and read errors: exit 2", () => {
  assert.equal(run().status, 2);
  assert.equal(run(join(dir, "missing.mcap")).status, 2);
  const junk = join(dir, "junk.mcap");
  writeFileSync(junk, "not an mcap file at all");
  const r = run(junk);
  assert.equal(r.status, 2);
  assert.match(r.stderr, /McapIndexedReader/);
});
