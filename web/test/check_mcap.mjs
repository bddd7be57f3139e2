// Reads gesture2path's MCAP logs with the official TypeScript reader (@mcap/core) and checks them:
// the summary (schemas, channels, statistics, chunk indexes), that every message decodes as the
// JSON its schema names and that the per-channel counts agree with the statistics, once through
// the indexed reader (seeking, as viewers do) and once through the streaming reader (CRCs checked).
// A truncated or corrupt file is reported as such, never crashed on.
//
//   node web/test/check_mcap.mjs [--expect-truncated] FILE.mcap ...
// Prints one JSON line per file; exits 1 when a check fails.
import { readFile } from "node:fs/promises";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { decompress } from "fzstd";

const decompressHandlers = { zstd: (buffer, size) => decompress(buffer, new Uint8Array(Number(size))) };

// the channels every episode log has, with the fields each message must carry
export const EXPECTED = {
  "/camera/image": ["foxglove.CompressedImage", ["timestamp", "frame_id", "data", "format"]],
  "/occupancy": ["foxglove.Grid", ["timestamp", "frame_id", "pose", "column_count", "cell_size", "row_stride", "cell_stride", "fields", "data"]],
  "/scene": ["foxglove.SceneUpdate", ["deletions", "entities"]],
  "/prediction": ["foxglove.PosesInFrame", ["timestamp", "frame_id", "poses"]],
  "/mpc/plan": ["foxglove.PosesInFrame", ["timestamp", "frame_id", "poses"]],
  "/tf": ["foxglove.FrameTransforms", ["transforms"]],
  "/status": ["gesture2path.Status", ["timestamp", "status", "phase"]],
  "/events": ["foxglove.Log", ["timestamp", "level", "message"]],
};

function fail(msg) { throw new Error(msg); }

function checkMessage(topic, schemaName, data) {
  let m;
  try { m = JSON.parse(new TextDecoder().decode(data)); } catch (e) { fail(`${topic}: a message is not JSON: ${e.message}`); }
  const [expectedSchema, fields] = EXPECTED[topic] || [schemaName, []];
  if (schemaName !== expectedSchema) fail(`${topic}: schema ${schemaName}, expected ${expectedSchema}`);
  for (const f of fields) if (!(f in m)) fail(`${topic}: a message lacks '${f}'`);
  if (topic === "/camera/image") {
    const png = Buffer.from(m.data, "base64");
    if (m.format !== "png" || png.subarray(1, 4).toString() !== "PNG") fail(`${topic}: data is not a PNG`);
  }
  if (topic === "/occupancy") {
    const cells = new Int8Array(Buffer.from(m.data, "base64"));
    if (cells.length === 0 || cells.length % m.row_stride !== 0 || m.row_stride !== m.column_count * m.cell_stride)
      fail(`${topic}: ${cells.length} bytes of cells for rows of ${m.row_stride} bytes, ${m.column_count} columns`);
    if (m.fields[0].type !== 2 || cells.some((v) => v < -1 || v > 100))
      fail(`${topic}: cells are not nav_msgs occupancy values (int8 -1..100)`);
  }
  return m;
}

// the indexed reader over a file's bytes (also used by replay_browser.mjs)
export function openIndexed(bytes) {
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  return McapIndexedReader.Initialize({ readable, decompressHandlers });
}

async function indexed(bytes) {
  const reader = await openIndexed(bytes);
  const topics = {};
  for (const ch of reader.channelsById.values()) {
    const schema = reader.schemasById.get(ch.schemaId);
    if (!schema) fail(`channel ${ch.topic} has no schema`);
    if (ch.messageEncoding !== "json" || schema.encoding !== "jsonschema") fail(`${ch.topic}: encodings ${ch.messageEncoding}/${schema.encoding}`);
    JSON.parse(new TextDecoder().decode(schema.data));
    topics[ch.topic] = { id: ch.id, schema: schema.name, count: 0 };
  }
  for (const topic of Object.keys(EXPECTED)) if (!(topic in topics)) fail(`missing channel ${topic}`);
  let last = -1n, tf = [];
  for await (const msg of reader.readMessages()) {
    const ch = reader.channelsById.get(msg.channelId);
    if (msg.logTime < last) fail(`messages out of log-time order at ${msg.logTime}`);
    last = msg.logTime;
    const m = checkMessage(ch.topic, topics[ch.topic].schema, msg.data);
    ++topics[ch.topic].count;
    if (ch.topic === "/tf") {
      const base = m.transforms.find((t) => t.child_frame_id === "base_link");
      tf.push([Number(msg.logTime) / 1e9, base.translation.x, base.translation.y]);
    }
  }
  const stats = reader.statistics;
  if (!stats) fail("no statistics record");
  let total = 0;
  for (const [topic, t] of Object.entries(topics)) {
    const counted = Number(stats.channelMessageCounts.get(t.id) ?? 0n);
    if (counted !== t.count) fail(`${topic}: ${t.count} messages read, statistics say ${counted}`);
    total += t.count;
  }
  if (Number(stats.messageCount) !== total) fail(`statistics count ${stats.messageCount} messages, read ${total}`);
  if (reader.chunkIndexes.length === 0) fail("no chunk indexes");
  for (const c of reader.chunkIndexes) if (c.compression !== "zstd") fail(`chunk compression '${c.compression}'`);
  for (const t of ["/camera/image", "/occupancy", "/tf", "/status", "/scene", "/events"])
    if (topics[t].count === 0) fail(`${t} has no messages`);
  return { topics, chunks: reader.chunkIndexes.length, messages: total, tf };
}

// the whole file through the streaming reader (validates every CRC); "truncated" when it ends early
function streamed(bytes) {
  const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  reader.append(bytes);
  let messages = 0;
  for (let rec; (rec = reader.nextRecord()); ) if (rec.type === "Message") ++messages;
  return { messages, complete: reader.done() };
}

export async function checkFile(path) {
  const bytes = new Uint8Array(await readFile(path));
  let stream;
  try { stream = streamed(bytes); } catch (e) { return { file: path, ok: false, state: "corrupt", error: e.message }; }
  if (!stream.complete) return { file: path, ok: false, state: "truncated", messages_before_end: stream.messages };
  const summary = await indexed(bytes);
  if (summary.messages !== stream.messages) fail(`indexed reader read ${summary.messages} messages, streaming ${stream.messages}`);
  return { file: path, ok: true, state: "complete", bytes: bytes.length, ...summary };
}

if (import.meta.url === `file://${process.argv[1]}`) {
  const args = process.argv.slice(2);
  const expectTruncated = args[0] === "--expect-truncated";
  const files = expectTruncated ? args.slice(1) : args;
  if (files.length === 0) { console.error("usage: check_mcap.mjs [--expect-truncated] FILE.mcap ..."); process.exit(2); }
  let bad = 0;
  for (const f of files) {
    let r;
    try { r = await checkFile(f); } catch (e) { r = { file: f, ok: false, state: "invalid", error: e.message }; }
    const { tf, ...shown } = r;
    if (shown.topics) shown.topics = Object.fromEntries(Object.entries(shown.topics).map(([k, v]) => [k, `${v.schema} x${v.count}`]));
    console.log(JSON.stringify(shown));
    if (expectTruncated ? r.state !== "truncated" : !r.ok) ++bad;
  }
  process.exit(bad ? 1 : 0);
}
