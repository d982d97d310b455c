// Decodes every message of an MCAP log with the dashboard's reader (web_dashboard/src/log.js:
// @mcap/core + protobufjs from the FileDescriptorSet schemas) and compares each with the
// protobuf JSON (preserve_proto_field_names, always_print_primitive_fields) that the C++ writer
// recorded for it in <expected.jsonl>, matched by topic and channel sequence.
//   node decode_check.mjs <web_dashboard dir> <log.mcap> <expected.jsonl>
// Prints one JSON summary; exit status 0 when every message matched and none is missing.
import { readFile } from "node:fs/promises";
import path from "node:path";
import { pathToFileURL } from "node:url";

const [dashDir, logPath, expectedPath] = process.argv.slice(2);
if (!expectedPath) {
  console.error("usage: decode_check.mjs <web_dashboard dir> <log.mcap> <expected.jsonl>");
  process.exit(2);
}
const { bytesSource, openLog } = await import(pathToFileURL(path.join(dashDir, "src", "log.js")).href);

// protobufjs's JSON form: int64 as decimal strings, enums by name, NaN/Infinity as strings;
// unset sub-messages come out null where protobuf's JSON printer leaves them out.
const OPTIONS = { longs: String, enums: String, defaults: true, arrays: true, json: true };
function dropNulls(v) {
  if (Array.isArray(v)) return v.map(dropNulls);
  if (v && typeof v === "object") return Object.fromEntries(Object.entries(v).filter(([, x]) => x !== null).map(([k, x]) => [k, dropNulls(x)]));
  return v;
}

// First difference between the decoded value and the expected one, as "path: got X, want Y".
function diff(got, want, where = "") {
  if (typeof want === "number" && typeof got === "number") {
    // float fields: C++ prints the float's shortest form, protobufjs the double it widens to.
    return got === want || Math.fround(got) === Math.fround(want) ? null : `${where}: got ${got}, want ${want}`;
  }
  if (Array.isArray(want)) {
    if (!Array.isArray(got) || got.length !== want.length) return `${where}: got ${JSON.stringify(got)?.slice(0, 80)}, want ${want.length} elements`;
    for (let i = 0; i < want.length; ++i) {
      const d = diff(got[i], want[i], `${where}[${i}]`);
      if (d) return d;
    }
    return null;
  }
  if (want && typeof want === "object") {
    if (!got || typeof got !== "object") return `${where}: got ${JSON.stringify(got)}, want an object`;
    const keys = new Set([...Object.keys(want), ...Object.keys(got)]);
    for (const k of keys) {
      const d = diff(got[k], want[k], `${where}.${k}`);
      if (d) return d;
    }
    return null;
  }
  return got === want ? null : `${where}: got ${JSON.stringify(got)}, want ${JSON.stringify(want)}`;
}

const log = await openLog(bytesSource(await readFile(logPath)));
const expected = (await readFile(expectedPath, "utf8")).split("\n").filter(Boolean).map((l) => JSON.parse(l));
const decoded = new Map();
const perTopic = {};
// One pass over every topic, as the dashboard reads the topics of its panels.
const handlers = {};
for (const topic of log.topics.keys()) {
  perTopic[topic] = 0;
  handlers[topic] = (e) => {
    decoded.set(`${topic}#${e.sequence}`, dropNulls(e.msg));
    ++perTopic[topic];
  };
}
await log.scan(handlers, { options: OPTIONS });
const problems = [];
let compared = 0;
for (const x of expected) {
  const key = `${x.topic}#${x.sequence}`;
  if (!decoded.has(key)) {
    problems.push(`${key}: not in the log`);
    continue;
  }
  const d = diff(decoded.get(key), x.message, key);
  if (d) problems.push(d);
  decoded.delete(key);
  ++compared;
}
for (const key of decoded.keys()) problems.push(`${key}: in the log but not expected`);
const summary = { reader: log.reader, problem: log.problem, expected: expected.length, compared, perTopic, mismatches: problems.length, first: problems.slice(0, 10) };
console.log(JSON.stringify(summary));
process.exit(problems.length || !expected.length ? 1 : 0);
