// What the panels show, computed from decoded messages (src/log.js). Pure functions, no DOM: the
// tests run the same rules and the fixture generator (tests/web_dashboard) implements the
// footfall rule independently in C++ to check them.

export const LEGS = ["lf", "rf", "lh", "rh"];

// Contact debouncing of the gait diagram, ns.
export const GAIT_MIN_GAP_NS = 20e6;
export const GAIT_MIN_STANCE_NS = 20e6;
// Ground contact from the foot board when no ground truth exists: touch switch, or at least
// this normal force, N.
export const FOOT_CONTACT_FORCE_N = 2.0;

export const num = (v) => (typeof v === "number" ? v : Number(v ?? 0));

// Index of the last entry with t <= time (entries sorted by t); -1 before the first.
export function indexAt(entries, time) {
  let lo = 0;
  let hi = entries.length - 1;
  let best = -1;
  while (lo <= hi) {
    const mid = (lo + hi) >> 1;
    if (entries[mid].t <= time) {
      best = mid;
      lo = mid + 1;
    } else hi = mid - 1;
  }
  return best;
}

// Index of the last value <= time in a sorted array of numbers; -1 before the first.
export function lastAtOrBefore(times, time) {
  let lo = 0;
  let hi = times.length - 1;
  let best = -1;
  while (lo <= hi) {
    const mid = (lo + hi) >> 1;
    if (times[mid] <= time) {
      best = mid;
      lo = mid + 1;
    } else hi = mid - 1;
  }
  return best;
}

// Minimum and maximum of numbers by a loop: spreading a large array into Math.min/max
// overflows the call stack (a log of the main job has millions of samples).
export function extent(values, into = [Infinity, -Infinity]) {
  for (const v of values) {
    if (v < into[0]) into[0] = v;
    if (v > into[1]) into[1] = v;
  }
  return into;
}

// Entries (objects with t) in time order: stamps of several publishers on one topic interleave.
export function byTime(entries) {
  for (let i = 1; i < entries.length; ++i) if (entries[i].t < entries[i - 1].t) return entries.sort((a, b) => a.t - b.t);
  return entries;
}

// Contact samples of one leg, kept compact: the first sample, every change and the last sample
// are all that the footfall rule looks at (a run starts at its first contact sample and ends at
// the next sample without contact, or at the last sample).
export class ContactTrack {
  constructor() {
    this.samples = [];
    this.last = null;
  }

  add(ns, contact) {
    const prev = this.samples[this.samples.length - 1];
    if (!prev || prev.contact !== contact) {
      this.samples.push({ ns, contact });
      this.last = null;
    } else this.last = { ns, contact };
  }

  get all() {
    return this.last ? [...this.samples, this.last] : this.samples;
  }
}

// The entry in effect at `time`: the last one at or before it, else the first.
export function entryAt(entries, time) {
  if (!entries.length) return null;
  return entries[Math.max(0, indexAt(entries, time))];
}

// Leg of a foot or leg name: "lf_foot" -> "lf".
export function legOf(name) {
  return String(name).split("_")[0];
}

// Ground contact of a foot: the plant's flag in /sim/ground_truth, the touch switch or normal
// force in /sensors/foot_contacts.
export const truthContact = (f) => Boolean(f.contact);
export const boardContact = (f) => Boolean(f.touch) || num(f.normal_force) >= FOOT_CONTACT_FORCE_N;

// Contact samples per leg: {leg: [{ns, contact}]}, from /sim/ground_truth feet when present,
// else /sensors/foot_contacts.
export function contactSamples(groundTruth, footContacts) {
  const out = {};
  const source = groundTruth.length ? "/sim/ground_truth" : footContacts.length ? "/sensors/foot_contacts" : null;
  const [entries, contact] = source === "/sim/ground_truth" ? [groundTruth, truthContact] : [footContacts, boardContact];
  if (source) for (const e of entries) for (const f of e.msg.feet) (out[legOf(f.name)] ??= []).push({ ns: e.ns, contact: contact(f) });
  return { source, legs: out };
}

// The footfall rule (README "Gait diagram"). A contact run is a maximal stretch of samples with
// contact, from its first sample's time to the time of the next sample without contact (the last
// sample's time for a run that lasts to the end). Gaps shorter than GAIT_MIN_GAP_NS between runs
// are bridged (touch-down chatter), then stances shorter than GAIT_MIN_STANCE_NS are dropped. A
// footfall is a stance that starts after the first sample (a touch-down that was seen).
export function stances(samples) {
  const runs = [];
  let open = null;
  for (const s of samples) {
    if (s.contact && !open) open = { start: s.ns, end: s.ns, first: s === samples[0] };
    else if (!s.contact && open) {
      open.end = s.ns;
      runs.push(open);
      open = null;
    }
  }
  if (open) {
    open.end = samples[samples.length - 1].ns;
    runs.push(open);
  }
  const merged = [];
  for (const r of runs) {
    const last = merged[merged.length - 1];
    if (last && r.start - last.end < GAIT_MIN_GAP_NS) last.end = r.end;
    else merged.push({ ...r });
  }
  return merged
    .filter((r) => r.end - r.start >= GAIT_MIN_STANCE_NS)
    .map((r) => ({ start: r.start, end: r.end, footfall: !r.first }));
}

// A gait annotation mapped onto the log's time line: the annotation's own stamps may be
// simulation time while the log time is wall time, so keep its duration; null for other kinds.
export function annotationOf(e, kind) {
  if (e.msg.kind !== kind) return null;
  const duration = Math.max(0, Number(BigInt(e.msg.end_ns) - BigInt(e.msg.header?.stamp_ns ?? 0)) / 1e9);
  return { t: e.t, end: e.t + duration, label: e.msg.label, source: e.msg.source };
}

// Roll and pitch (rad) of a quaternion, ZYX convention; null when "not provided" (all zero).
export function tilt(q) {
  const x = num(q?.x), y = num(q?.y), z = num(q?.z), w = num(q?.w);
  const n = Math.hypot(x, y, z, w);
  if (!(n > 0)) return null;
  const [qx, qy, qz, qw] = [x / n, y / n, z / n, w / n];
  const roll = Math.atan2(2 * (qw * qx + qy * qz), 1 - 2 * (qx * qx + qy * qy));
  const pitch = Math.asin(Math.max(-1, Math.min(1, 2 * (qw * qy - qz * qx))));
  return { roll, pitch };
}

export function yaw(q) {
  const x = num(q?.x), y = num(q?.y), z = num(q?.z), w = num(q?.w);
  return Math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
}

// Nearest-rank percentile of an unsorted array; NaN when empty.
export function percentile(values, p) {
  if (!values.length) return NaN;
  const sorted = [...values].sort((a, b) => a - b);
  return sorted[Math.max(0, Math.ceil((p / 100) * sorted.length) - 1)];
}

// Per node: heartbeat count and rate, loop execution-time percentiles over the heartbeats (the
// mean execution time each heartbeat reports, all loops), worst jitter, restarts (launcher
// events "restart_scheduled" naming the node as source) and its entries for the cursor.
export function health(heartbeats, events) {
  const nodes = new Map();
  for (const e of heartbeats) {
    const name = e.msg.node;
    if (!nodes.has(name)) nodes.set(name, { node: name, beats: [], exec: [], jitterP99: 0, execMax: 0, restarts: 0 });
    const n = nodes.get(name);
    n.beats.push(e);
    for (const l of e.msg.loops) {
      n.exec.push(num(l.exec_mean_ns));
      n.execMax = Math.max(n.execMax, num(l.exec_max_ns));
      n.jitterP99 = Math.max(n.jitterP99, num(l.jitter_p99_ns));
    }
  }
  for (const e of events) {
    if (e.msg.kind !== "restart_scheduled") continue;
    const n = nodes.get(e.msg.source);
    if (n) n.restarts += 1;
    else nodes.set(e.msg.source, { node: e.msg.source, beats: [], exec: [], jitterP99: 0, execMax: 0, restarts: 1 });
  }
  return [...nodes.values()]
    .sort((a, b) => a.node.localeCompare(b.node))
    .map((n) => {
      const span = n.beats.length > 1 ? n.beats[n.beats.length - 1].t - n.beats[0].t : 0;
      return {
        ...n,
        rateHz: span > 0 ? (n.beats.length - 1) / span : NaN,
        execP50: percentile(n.exec, 50),
        execP95: percentile(n.exec, 95),
        execP99: percentile(n.exec, 99),
        execMax: n.exec.length ? n.execMax : NaN,
        jitterP99: n.exec.length ? n.jitterP99 : NaN,
      };
    });
}

// Commanded position of `joint` in effect at each of `times` (s): the last command naming the
// joint at or before it; null before the first.
export function commandedAt(commands, joint, times) {
  const series = [];
  for (const e of commands) {
    const j = e.msg.joints.find((c) => c.name === joint);
    if (j) series.push({ t: e.t, v: num(j.position) });
  }
  return valuesAt(series, times);
}

// The value of a series ([{t, v}] in time order) in effect at each of `times`: the last one at
// or before it; null before the first. One merge pass, as both are sorted.
export function valuesAt(series, times) {
  const out = new Array(times.length);
  let i = -1;
  for (let k = 0; k < times.length; ++k) {
    if (k > 0 && times[k] < times[k - 1]) i = -1;
    while (i + 1 < series.length && series[i + 1].t <= times[k]) ++i;
    out[k] = i < 0 ? null : series[i].v;
  }
  return out;
}

// An estimate further in time than this from every ground-truth sample is not compared (the
// ground truth is 200 Hz: its nearest sample is normally within 2.5 ms).
export const POSE_MATCH_MAX_GAP_NS = 50e6;

// Angle in [-pi, pi).
export function wrapAngle(a) {
  const w = (a + Math.PI) % (2 * Math.PI);
  return (w < 0 ? w + 2 * Math.PI : w) - Math.PI;
}

// Error of pose estimates against the ground truth, both {ns, x, y, yaw} of columns (header
// stamps in ns, m, rad): each estimate is compared with the ground-truth sample nearest to it
// in stamp. Returns columns aligned with the estimates: xy (x-y distance, m), yaw (estimate
// minus truth, wrapped, rad) and truth (index of the matched sample), null where no ground
// truth lies within maxGapNs; and the number matched.
export function poseErrors(truth, estimate, maxGapNs = POSE_MATCH_MAX_GAP_NS) {
  const n = estimate.ns.length;
  const out = { xy: new Array(n).fill(null), yaw: new Array(n).fill(null), truth: new Array(n).fill(null), matched: 0 };
  let order = null;  // truth indices by stamp, only when the stamps are not in order already
  for (let i = 1; i < truth.ns.length; ++i) {
    if (truth.ns[i] < truth.ns[i - 1]) {
      order = Array.from(truth.ns, (_, k) => k).sort((a, b) => truth.ns[a] - truth.ns[b]);
      break;
    }
  }
  const stamps = order ? order.map((k) => truth.ns[k]) : truth.ns;
  for (let k = 0; k < n; ++k) {
    const s = estimate.ns[k];
    const i = lastAtOrBefore(stamps, s);
    let best = -1;
    if (i >= 0) best = i;
    if (i + 1 < stamps.length && (best < 0 || stamps[i + 1] - s < s - stamps[best])) best = i + 1;
    if (best < 0 || Math.abs(stamps[best] - s) > maxGapNs) continue;
    const j = order ? order[best] : best;
    out.xy[k] = Math.hypot(estimate.x[k] - truth.x[j], estimate.y[k] - truth.y[j]);
    out.yaw[k] = wrapAngle(estimate.yaw[k] - truth.yaw[j]);
    out.truth[k] = j;
    ++out.matched;
  }
  return out;
}

// Mean, maximum and last of the non-null values; NaN when there are none.
export function summary(values) {
  let n = 0, sum = 0, max = -Infinity, last = NaN;
  for (const v of values) {
    if (v == null || Number.isNaN(v)) continue;
    ++n;
    sum += v;
    if (v > max) max = v;
    last = v;
  }
  return n ? { n, mean: sum / n, max, last } : { n, mean: NaN, max: NaN, last: NaN };
}
