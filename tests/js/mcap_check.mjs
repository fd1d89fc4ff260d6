// Reads an MCAP file with @mcap/core, the reference TypeScript reader, and prints what it found
// as one JSON line: {"stream": {messages, channels, schemas, topics}, "indexed": {...} | null,
// "error": "..."}. The stream reader is what a crashed (unfinished) file must satisfy; the
// indexed reader needs the summary of a closed file. Compressed chunks (zstd, lz4) are decoded
// by decompress.mjs's handlers. With --messages after the path, stream.list and indexed.list
// hold every message as [topic, log time (decimal string), data (base64)], in read order.
import { McapStreamReader, McapIndexedReader } from "@mcap/core";
import { open, readFile } from "node:fs/promises";
import { decompressHandlers } from "./decompress.mjs";

const path = process.argv[2];
const withList = process.argv[3] === "--messages";
const entry = (topic, record) => [topic, String(record.logTime), Buffer.from(record.data).toString("base64")];
const out = { stream: null, indexed: null, error: null };
try {
  const bytes = await readFile(path);
  const reader = new McapStreamReader({ validateCrcs: true, decompressHandlers });
  reader.append(bytes);
  const stream = { messages: 0, channels: 0, schemas: 0, topics: {}, schema_names: [], last_log_time: 0 };
  if (withList) stream.list = [];
  const channels = new Map();
  for (let record; (record = reader.nextRecord()); ) {
    if (record.type === "Schema") { stream.schemas++; stream.schema_names.push(record.name); }
    if (record.type === "Channel") { stream.channels++; channels.set(record.id, record.topic); }
    if (record.type === "Message") {
      stream.messages++;
      const topic = channels.get(record.channelId);
      stream.topics[topic] = (stream.topics[topic] ?? 0) + 1;
      stream.last_log_time = Number(record.logTime);
      if (withList) stream.list.push(entry(topic, record));
    }
  }
  stream.done = reader.done();
  out.stream = stream;
  try {
    const handle = await open(path, "r");
    const readable = {
      size: async () => BigInt((await handle.stat()).size),
      read: async (offset, length) => {
        const buf = Buffer.alloc(Number(length));
        await handle.read(buf, 0, Number(length), Number(offset));
        return buf;
      },
    };
    const indexed = await McapIndexedReader.Initialize({ readable, decompressHandlers });
    let n = 0;
    const list = [];
    for await (const m of indexed.readMessages()) {
      n++;
      if (withList) list.push(entry(indexed.channelsById.get(m.channelId).topic, m));
    }
    out.indexed = { messages: n, channels: indexed.channelsById.size, chunks: indexed.chunkIndexes.length,
                    compressions: [...new Set(indexed.chunkIndexes.map((c) => c.compression))] };
    if (withList) out.indexed.list = list;
    await handle.close();
  } catch (e) {
    out.indexed = { error: String(e) };
  }
} catch (e) {
  out.error = String(e);
}
console.log(JSON.stringify(out));
