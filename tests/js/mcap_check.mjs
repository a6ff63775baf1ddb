// Reads an MCAP file with Foxglove's own reader (@mcap/core), once through its index and once as a
// stream with every CRC checked, and prints what it found as JSON: the independent check of ndtloc's
// MCAP writer.  Usage: node mcap_check.mjs FILE.mcap
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import { decompress } from "fzstd";
import { open, readFile } from "node:fs/promises";

const path = process.argv[2];
const decompressHandlers = { zstd: (data, size) => decompress(data, new Uint8Array(Number(size))) };

const handle = await open(path);
const readable = {
  size: async () => BigInt((await handle.stat()).size),
  read: async (offset, length) => {
    const buf = new Uint8Array(Number(length));
    await handle.read(buf, 0, Number(length), Number(offset));
    return buf;
  },
};
const indexed = await McapIndexedReader.Initialize({ readable, decompressHandlers });
// The first message of each topic decoded from its CDR bytes by the schema's ros2msg text.
const readers = new Map(), first = {};
const reader_of = (channelId) => {
  if (!readers.has(channelId)) {
    const schema = indexed.schemasById.get(indexed.channelsById.get(channelId).schemaId);
    readers.set(channelId, schema && schema.encoding === "ros2msg"
      ? new MessageReader(parse(new TextDecoder().decode(schema.data), { ros2: true })) : null);
  }
  return readers.get(channelId);
};
const plain = (v) => JSON.parse(JSON.stringify(v, (k, x) => typeof x === "bigint" ? Number(x)
  : ArrayBuffer.isView(x) ? { bytes: x.length } : x));
const byTopic = {};
let messages = 0, last = -1n, ordered = true;
for await (const m of indexed.readMessages()) {
  const topic = indexed.channelsById.get(m.channelId).topic;
  byTopic[topic] = (byTopic[topic] ?? 0) + 1;
  if (!(topic in first) && reader_of(m.channelId)) first[topic] = plain(reader_of(m.channelId).readMessage(m.data));
  if (m.logTime < last) ordered = false;
  last = m.logTime;
  ++messages;
}
const channels = [...indexed.channelsById.values()].map((c) => ({
  topic: c.topic, encoding: c.messageEncoding, schema: indexed.schemasById.get(c.schemaId)?.name ?? "",
  schemaEncoding: indexed.schemasById.get(c.schemaId)?.encoding ?? "", qos: c.metadata.has("offered_qos_profiles"),
}));
await handle.close();

const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
stream.append(await readFile(path));
let streamed = 0, footer = false;
for (let r; (r = stream.nextRecord()); ) {
  if (r.type === "Message") ++streamed;
  if (r.type === "Footer") footer = true;
}
console.log(JSON.stringify({
  profile: indexed.header.profile, messages, ordered, byTopic, channels,
  statistics: indexed.statistics ? Number(indexed.statistics.messageCount) : null,
  chunks: indexed.chunkIndexes.length, streamed, footer, done: stream.done(), first,
}));
