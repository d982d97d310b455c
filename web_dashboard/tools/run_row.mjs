// One main-job run as one JSON line: the README's per-seed table row, from the run directory's
// result.json and run.mcap (read with the dashboard's own log reader).
//   node tools/run_row.mjs <run dir> [<run dir> ...]
// Fields: seed, success, time_to_goal_s (first time within the goal tolerance, from the result's
// metrics), final_distance_m (to the goal), walked_m (ground-truth path sampled once a second up
// to the goal, or to the end), planned_m (the first plan's polyline), replans (later paths that
// differ from the one before), falls, pose_error_end_m and pose_error_max_m (localized pose
// against ground truth, x-y), obstacle events.
import { open, readFile } from "node:fs/promises";
import path from "node:path";
import { openLog } from "../src/log.js";

const dirs = process.argv.slice(2);
if (!dirs.length || dirs.includes("--help")) {
  console.error("usage: run_row.mjs <run dir> [<run dir> ...]   (each holds result.json and run.mcap)");
  process.exit(dirs.length ? 0 : 2);
}

const num = (v) => (typeof v === "number" ? v : Number(v ?? 0));
const xy = (p) => [num(p?.x), num(p?.y)];
const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1]);
const polyline = (pts) => pts.slice(1).reduce((s, p, i) => s + dist(p, pts[i]), 0);
const round = (v, d = 3) => (v == null || !Number.isFinite(v) ? null : Number(v.toFixed(d)));

async function fileSource(file) {
  const handle = await open(file, "r");
  const size = BigInt((await handle.stat()).size);
  return {
    size: async () => size,
    read: async (offset, n) => {
      const buf = Buffer.alloc(Number(n));
      await handle.read(buf, 0, Number(n), Number(offset));
      return new Uint8Array(buf.buffer, buf.byteOffset, buf.length);
    },
  };
}

async function row(dir) {
  const result = JSON.parse(await readFile(path.join(dir, "result.json"), "utf8"));
  const metrics = Object.fromEntries((result.metrics ?? []).map((kv) => [kv.key, kv.value]));
  const log = await openLog(await fileSource(path.join(dir, "run.mcap")));
  const truth = [];
  const poses = [];
  const paths = [];
  let goal = null;
  let tolerance = null;
  await log.scan({
    "/sim/ground_truth": (e) => truth.push({ t: e.t, p: xy(e.msg.base?.pose?.position) }),
    "/meso/localization/pose": (e) => poses.push({ t: e.t, p: xy(e.msg.pose?.position) }),
    "/macro/planner/path": (e) => paths.push((e.msg.poses ?? []).map((q) => xy(q.position))),
    "/macro/planner/goal": (e) => {
      goal = xy(e.msg.pose?.position ?? e.msg.position);
      tolerance = e.msg.tolerance ?? tolerance;
    },
  });
  const reach = (result.criteria ?? []).find((c) => c.name === "reach_goal");
  const timeToGoal = metrics.time_to_goal_s != null ? num(metrics.time_to_goal_s) : null;
  const end = truth.length ? truth[truth.length - 1] : null;
  const until = result.success && timeToGoal != null ? timeToGoal : Infinity;
  const sampled = [];
  for (const s of truth) if (s.t <= until && (!sampled.length || s.t - sampled[sampled.length - 1].t >= 1)) sampled.push(s);
  let replans = 0;
  for (let i = 1; i < paths.length; ++i) if (JSON.stringify(paths[i]) !== JSON.stringify(paths[i - 1])) ++replans;
  let errEnd = null;
  let errMax = null;
  for (let i = 0, j = 0; i < poses.length; ++i) {
    while (j + 1 < truth.length && truth[j + 1].t <= poses[i].t) ++j;
    if (!truth.length || Math.abs(truth[j].t - poses[i].t) > 0.05) continue;
    errEnd = dist(poses[i].p, truth[j].p);
    errMax = Math.max(errMax ?? 0, errEnd);
  }
  return {
    run: path.basename(dir),
    seed: num(result.seed),
    success: Boolean(result.success),
    time_to_goal_s: result.success ? round(timeToGoal, 1) : null,
    final_distance_m: round(reach ? num(reach.value) : goal && end ? dist(goal, end.p) : null, 2),
    walked_m: round(polyline(sampled.map((s) => s.p)), 2),
    planned_m: paths.length ? round(polyline(paths[0]), 2) : null,
    replans,
    falls: num(metrics.falls),
    pose_error_end_m: round(errEnd, 2),
    pose_error_max_m: round(errMax, 2),
    end: end ? [round(end.p[0], 2), round(end.p[1], 2), round(end.t, 1)] : null,
    events: (result.events ?? []).map((e) => `${(num(e.header?.stamp_ns) / 1e9).toFixed(1)} s ${e.text}`),
    tolerance,
  };
}

for (const dir of dirs) {
  try {
    console.log(JSON.stringify(await row(dir)));
  } catch (e) {
    console.log(JSON.stringify({ run: path.basename(dir), error: String(e.message ?? e) }));
  }
}
