// Decodes every message of an MCAP file through the schema embedded in the file alone, as a
// generic reader (Foxglove) does: @mcap/core reads the records (chunks decompressed by
// decompress.mjs), protobufjs builds the types from
// each schema's FileDescriptorSet. Prints one JSON line: {"messages": [{topic, schema, log_time,
// message}], "error": "..." | null}, messages in file order, each decoded message as protobufjs'
// toObject gives it (field names as in the .proto, 64-bit integers as decimal strings, enums by
// name, every field present: defaults included, unset sub-messages null).
import { McapStreamReader } from "@mcap/core";
import protobuf from "protobufjs";
import descriptor from "protobufjs/ext/descriptor/index.js";
import { readFile } from "node:fs/promises";
import { decompressHandlers } from "./decompress.mjs";

const out = { messages: [], error: null };
try {
  const reader = new McapStreamReader({ validateCrcs: true, decompressHandlers });
  reader.append(await readFile(process.argv[2]));
  const types = new Map();  // schema id -> protobufjs Type
  const channels = new Map();  // channel id -> {topic, schemaId, schema name}
  const names = new Map();
  for (let record; (record = reader.nextRecord()); ) {
    if (record.type === "Schema") {
      if (record.encoding !== "protobuf") throw new Error(`schema ${record.name}: encoding ${record.encoding}`);
      const root = protobuf.Root.fromDescriptor(descriptor.FileDescriptorSet.decode(record.data));
      types.set(record.id, root.lookupType(record.name));
      names.set(record.id, record.name);
    }
    if (record.type === "Channel") channels.set(record.id, { topic: record.topic, schemaId: record.schemaId });
    if (record.type === "Message") {
      const channel = channels.get(record.channelId);
      const type = types.get(channel.schemaId);
      const message = type.toObject(type.decode(record.data), { longs: String, enums: String, defaults: true, arrays: true });
      out.messages.push({ topic: channel.topic, schema: names.get(channel.schemaId), log_time: String(record.logTime), message });
    }
  }
} catch (e) {
  out.error = String(e && e.stack ? e.stack : e);
}
console.log(JSON.stringify(out));
