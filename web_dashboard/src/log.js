// Reading a recorded MCAP log: records with @mcap/core, messages decoded with protobufjs from the
// FileDescriptorSet that each protobuf schema record carries (what the recorder writes). Runs in
// the browser and in Node (tests/web_dashboard decode_check.mjs uses it as is).
//
// Logs are read from a random-access source (an HTTP Range reader, a Blob, bytes) and never held
// decoded as a whole: `scan` streams the topics the panels ask for through their handlers in one
// pass, chunk by chunk through the MCAP index, and `messageAt` reads one message back by its log
// time (the topology frame at the cursor) without touching the rest of the file.
//
// Time line: `felis record` stamps each message's log time with its own wall clock and its
// publish time with the writer's (DDS source timestamp), so both are wall time. The header stamps
// are the node clocks: simulated time when the stack ran with --use-sim-time. A log with a /clock
// topic is put on simulated time: t = header.stamp_ns of the message, or for a message without a
// usable stamp the simulated time of the last /clock recorded before it. Other logs run on log
// time since the first message.
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import protobuf from "protobufjs/light.js";
import "protobufjs/ext/descriptor.js";

// toObject options: 64-bit integers as decimal strings (exact), enums by name, every field
// present with its default, so that panels never test for missing fields.
export const DECODE_OPTIONS = { longs: String, enums: String, defaults: true, arrays: true };

export const CLOCK_TOPIC = "/clock";
// A header stamp further ahead of the last recorded /clock than this is not simulated time
// (a node on the wall clock in a simulated run): such messages take the clock's time.
const SIM_STAMP_SLACK_NS = 1e9;
// Bytes per read of a log that has no index (streamed).
const STREAM_SLICE = 16 << 20;

// Random-access sources: {size(): Promise<bigint>, read(offset: bigint, size: bigint): Promise<Uint8Array>}.
export function bytesSource(bytes) {
  const b = bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes);
  return {
    kind: "memory",
    size: async () => BigInt(b.byteLength),
    read: async (offset, size) => b.subarray(Number(offset), Number(offset + size)),
  };
}

export function blobSource(blob) {
  return {
    kind: "file",
    size: async () => BigInt(blob.size),
    read: async (offset, size) => new Uint8Array(await blob.slice(Number(offset), Number(offset + size)).arrayBuffer()),
  };
}

// A URL read by HTTP Range requests when the server honours them (tools/serve.mjs does); else the
// whole response kept as a Blob (which the browser may page to disk), e.g. python3 -m http.server.
export async function urlSource(url) {
  const probe = await fetch(url, { headers: { Range: "bytes=0-0" } });
  if (!probe.ok) throw new Error(`HTTP ${probe.status} for ${url}`);
  const total = probe.status === 206 ? /\/(\d+)\s*$/.exec(probe.headers.get("Content-Range") ?? "")?.[1] : null;
  if (total == null) return { ...blobSource(await probe.blob()), kind: "download" };
  await probe.arrayBuffer();
  return {
    kind: "range",
    size: async () => BigInt(total),
    read: async (offset, size) => {
      if (size === 0n) return new Uint8Array(0);
      const r = await fetch(url, { headers: { Range: `bytes=${offset}-${offset + size - 1n}` } });
      if (r.status !== 206) throw new Error(`HTTP ${r.status} for a range of ${url}`);
      const bytes = new Uint8Array(await r.arrayBuffer());
      if (BigInt(bytes.byteLength) !== size) throw new Error(`short range read of ${url}: ${bytes.byteLength} of ${size} bytes`);
      return bytes;
    },
  };
}

// One decoder per schema: protobufjs types built from the schema's FileDescriptorSet. `stamp`
// reads only the header's stamp (field `header` of the message), for bulky topics whose contents
// are read back one message at a time.
function decoderOf(schema) {
  if (!schema || schema.encoding !== "protobuf") return null;
  const root = protobuf.Root.fromDescriptor(schema.data, { keepCase: true });
  const type = root.lookupType(schema.name);
  const headerField = type.fields.header;
  const headerType = headerField?.resolve().resolvedType;
  const headerId = headerType ? headerField.id : -1;
  return {
    decode: (data, options) => type.toObject(type.decode(data), options),
    stamp(data) {
      const r = protobuf.Reader.create(data);
      while (r.pos < r.len) {
        const tag = r.uint32();
        if (tag >>> 3 === headerId && (tag & 7) === 2) return stampOf(headerType.toObject(headerType.decode(r.bytes()), DECODE_OPTIONS));
        r.skipType(tag & 7);
      }
      return 0;
    },
  };
}

const stampOf = (msg) => Number(msg?.header?.stamp_ns ?? msg?.stamp_ns ?? 0);

export class Log {
  // records: {reader, schemas, channels, source, indexed (McapIndexedReader or null), counts, startNs, endNs, problem}
  constructor(records) {
    Object.assign(this, { reader: records.reader, problem: records.problem, source: records.source });
    this.indexed = records.indexed;
    this.startNs = records.startNs;
    this.endNs = records.endNs;
    this.topics = new Map();
    this.byChannel = new Map();
    const decoders = new Map();
    for (const c of records.channels.values()) {
      const schema = records.schemas.get(c.schemaId);
      if (!decoders.has(c.schemaId)) {
        try {
          decoders.set(c.schemaId, c.messageEncoding === "protobuf" ? decoderOf(schema) : null);
        } catch (e) {
          decoders.set(c.schemaId, null);
          this.problem = `${this.problem ? this.problem + "; " : ""}schema ${schema?.name}: ${e.message ?? e}`;
        }
      }
      if (!this.topics.has(c.topic)) this.topics.set(c.topic, { topic: c.topic, type: schema?.name ?? "", decoder: decoders.get(c.schemaId), count: 0 });
      const entry = this.topics.get(c.topic);
      entry.count += Number(records.counts.get(c.id) ?? 0);
      this.byChannel.set(c.id, entry);
    }
    this.messageCount = [...this.topics.values()].reduce((a, t) => a + t.count, 0);
    this.simTime = this.count(CLOCK_TOPIC) > 0;
    this.durationS = Number(this.endNs - this.startNs) / 1e9;
    this.recordedS = this.durationS;
    this.scanned = false;
  }

  count(topic) {
    return this.topics.get(topic)?.count ?? 0;
  }

  // One pass over the log, in log-time order, for the topics of `handlers` ({topic: fn(entry)})
  // and of `stampOnly` ({topic: fn(entry)}: bulky topics, only their stamps are decoded). An entry
  // is {t (s on the time line), ns (integer ns on it), logTime (bigint), sequence, msg} with `msg`
  // only during the call (handlers keep what they need), or {t, ns, logTime, sequence, ref} for
  // stamp-only topics, `ref` for messageAt. Sets durationS to the end of the time line.
  async scan(handlers = {}, { stampOnly = {}, options = DECODE_OPTIONS, onProgress } = {}) {
    const wanted = new Set([...Object.keys(handlers), ...Object.keys(stampOnly)]);
    if (this.simTime) wanted.add(CLOCK_TOPIC);
    let clockNs = 0;
    let endNs = 0;
    const span = Number(this.endNs - this.startNs) || 1;
    let lastProgress = -1;
    const onMessage = (m, keep) => {
      const entry = this.byChannel.get(m.channelId);
      if (!entry?.decoder || !wanted.has(entry.topic)) return;
      const full = handlers[entry.topic];
      const stamps = stampOnly[entry.topic];
      const msg = full || entry.topic === CLOCK_TOPIC ? entry.decoder.decode(m.data, options) : null;
      let ns;
      if (this.simTime) {
        const stamp = msg ? stampOf(msg) : entry.decoder.stamp(m.data);
        if (entry.topic === CLOCK_TOPIC) clockNs = Math.max(clockNs, stamp);
        ns = stamp > 0 && stamp <= clockNs + SIM_STAMP_SLACK_NS ? stamp : clockNs;
      } else {
        ns = Number(m.logTime - this.startNs);
      }
      endNs = Math.max(endNs, ns);
      const e = { t: ns / 1e9, ns, logTime: m.logTime, sequence: m.sequence };
      if (full) full({ ...e, msg });
      if (stamps) stamps({ ...e, ref: keep ? { data: m.data } : { logTime: m.logTime, channelId: m.channelId, sequence: m.sequence } });
      const progress = Math.floor((100 * Number(m.logTime - this.startNs)) / span);
      if (onProgress && progress !== lastProgress) onProgress((lastProgress = progress));
    };
    if (this.indexed) {
      const topics = [...wanted].filter((t) => this.topics.has(t));
      if (topics.length) for await (const m of this.indexed.readMessages({ topics })) onMessage(m, false);
    } else {
      await streamRecords(this.source, (rec) => rec.type === "Message" && onMessage(rec, true));
    }
    this.durationS = this.simTime ? endNs / 1e9 : this.recordedS;
    this.scanned = true;
  }

  // The message of a stamp-only entry, decoded.
  async messageAt(topic, ref, options = DECODE_OPTIONS) {
    const entry = this.topics.get(topic);
    if (!entry?.decoder) return null;
    if (ref.data) return entry.decoder.decode(ref.data, options);
    for await (const m of this.indexed.readMessages({ topics: [topic], startTime: ref.logTime, endTime: ref.logTime })) {
      if (m.channelId === ref.channelId && m.sequence === ref.sequence) return entry.decoder.decode(m.data, options);
    }
    throw new Error(`${topic}: no message at log time ${ref.logTime}`);
  }
}

// Every record of a log without an index (a crashed recorder), streamed slice by slice up to its
// last complete record, as the C++ reader does. Returns a problem note or "".
async function streamRecords(source, onRecord) {
  const size = await source.size();
  const reader = new McapStreamReader({ validateCrcs: true });
  try {
    for (let offset = 0n; offset < size; ) {
      const n = size - offset < BigInt(STREAM_SLICE) ? size - offset : BigInt(STREAM_SLICE);
      reader.append(await source.read(offset, n));
      offset += n;
      for (let rec; (rec = reader.nextRecord()); ) onRecord(rec);
    }
    return reader.done() ? "" : "file ends inside a record";
  } catch (e) {
    return `stopped: ${e.message ?? e}`;
  }
}

// A complete file opens with the indexed reader (summary, chunk indexes, statistics); a file cut
// short is streamed once here for its schemas, channels, counts and time span.
export async function openLog(source) {
  try {
    const indexed = await McapIndexedReader.Initialize({ readable: source });
    const counts = indexed.statistics?.channelMessageCounts ?? new Map();
    let startNs = indexed.statistics?.messageStartTime;
    let endNs = indexed.statistics?.messageEndTime;
    if (startNs == null || !indexed.statistics?.messageCount) {
      startNs = indexed.chunkIndexes.reduce((a, c) => (a == null || c.messageStartTime < a ? c.messageStartTime : a), null) ?? 0n;
      endNs = indexed.chunkIndexes.reduce((a, c) => (a == null || c.messageEndTime > a ? c.messageEndTime : a), null) ?? 0n;
    }
    return new Log({ reader: "indexed", indexed, source, schemas: indexed.schemasById, channels: indexed.channelsById, counts, startNs, endNs, problem: null });
  } catch (indexedError) {
    const schemas = new Map();
    const channels = new Map();
    const counts = new Map();
    let startNs = null;
    let endNs = 0n;
    const note = await streamRecords(source, (rec) => {
      if (rec.type === "Schema") schemas.set(rec.id, rec);
      else if (rec.type === "Channel") channels.set(rec.id, rec);
      else if (rec.type === "Message") {
        counts.set(rec.channelId, (counts.get(rec.channelId) ?? 0) + 1);
        if (startNs == null || rec.logTime < startNs) startNs = rec.logTime;
        if (rec.logTime > endNs) endNs = rec.logTime;
      }
    });
    const problem = `not indexed (${indexedError.message ?? indexedError})${note ? `; ${note}` : ""}`;
    return new Log({ reader: "stream", indexed: null, source, schemas, channels, counts, startNs: startNs ?? 0n, endNs, problem });
  }
}
