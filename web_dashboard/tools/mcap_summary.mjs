// Reads an MCAP file with @mcap/core (an implementation independent of felis's C++ writer) and
// prints one JSON summary: with the indexed reader when the file is complete, with the
// streaming reader (which stops at a cut) otherwise.
//   node tools/mcap_summary.mjs <file.mcap>
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { open, readFile } from "node:fs/promises";

const path = process.argv[2];
if (!path) {
  console.error("usage: mcap_summary.mjs <file.mcap>");
  process.exit(2);
}

function summarize(reader, schemas, channels, messages, extra) {
  const perTopic = {};
  for (const m of messages) {
    const topic = channels.get(m.channelId)?.topic ?? `?${m.channelId}`;
    perTopic[topic] = (perTopic[topic] ?? 0) + 1;
  }
  return {
    reader,
    schemas: [...schemas.values()].map((s) => ({ id: s.id, name: s.name, encoding: s.encoding, bytes: s.data.length })),
    channels: [...channels.values()].map((c) => ({ id: c.id, topic: c.topic, encoding: c.messageEncoding, schemaId: c.schemaId })),
    messages: messages.length,
    perTopic,
    firstLogTime: messages.length ? String(messages[0].logTime) : null,
    firstSequences: messages.slice(0, 5).map((m) => m.sequence),
    ...extra,
  };
}

async function indexed() {
  const handle = await open(path, "r");
  const readable = {
    size: async () => BigInt((await handle.stat()).size),
    read: async (offset, size) => {
      const buf = Buffer.alloc(Number(size));
      await handle.read(buf, 0, Number(size), Number(offset));
      return buf;
    },
  };
  try {
    const reader = await McapIndexedReader.Initialize({ readable });
    const messages = [];
    for await (const m of reader.readMessages()) messages.push(m);
    return summarize("indexed", reader.schemasById, reader.channelsById, messages, {
      statisticsMessageCount: reader.statistics ? Number(reader.statistics.messageCount) : null,
      chunks: reader.chunkIndexes.length,
      library: reader.header.library,
    });
  } finally {
    await handle.close();
  }
}

async function streamed() {
  const reader = new McapStreamReader({ validateCrcs: true });
  reader.append(await readFile(path));
  const schemas = new Map();
  const channels = new Map();
  const messages = [];
  let library = null;
  let error = null;
  try {
    for (let rec; (rec = reader.nextRecord()); ) {
      if (rec.type === "Header") library = rec.library;
      if (rec.type === "Schema") schemas.set(rec.id, rec);
      if (rec.type === "Channel") channels.set(rec.id, rec);
      if (rec.type === "Message") messages.push(rec);
    }
  } catch (e) {
    error = String(e.message ?? e);
  }
  return summarize("stream", schemas, channels, messages, { done: reader.done(), library, error });
}

let result;
try {
  result = await indexed();
} catch (e) {
  result = { ...(await streamed()), indexedError: String(e.message ?? e) };
}
console.log(JSON.stringify(result));
