// Reads an MCAP file with @mcap/core, the reference TypeScript reader, and prints what it found
// as one JSON line: {"stream": {messages, channels, schemas, topics}, "indexed": {...} | null,
// "error": "..."}. The stream reader is what a crashed (unfinished) file must satisfy; the
// indexed reader needs the summary of a closed file.
import { McapStreamReader, McapIndexedReader } from "@mcap/core";
import { open, readFile } from "node:fs/promises";

const path = process.argv[2];
const out = { stream: null, indexed: null, error: null };
try {
  const bytes = await readFile(path);
  const reader = new McapStreamReader({ validateCrcs: true });
  reader.append(bytes);
  const stream = { messages: 0, channels: 0, schemas: 0, topics: {}, schema_names: [], last_log_time: 0 };
  const channels = new Map();
  for (let record; (record = reader.nextRecord()); ) {
    if (record.type === "Schema") { stream.schemas++; stream.schema_names.push(record.name); }
    if (record.type === "Channel") { stream.channels++; channels.set(record.id, record.topic); }
    if (record.type === "Message") {
      stream.messages++;
      const topic = channels.get(record.channelId);
      stream.topics[topic] = (stream.topics[topic] ?? 0) + 1;
      stream.last_log_time = Number(record.logTime);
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
    const indexed = await McapIndexedReader.Initialize({ readable });
    let n = 0;
    for await (const _ of indexed.readMessages()) n++;
    out.indexed = { messages: n, channels: indexed.channelsById.size, chunks: indexed.chunkIndexes.length };
    await handle.close();
  } catch (e) {
    out.indexed = { error: String(e) };
  }
} catch (e) {
  out.error = String(e);
}
console.log(JSON.stringify(out));
