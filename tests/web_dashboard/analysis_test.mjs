// The dashboard's pure rules (web_dashboard/src/analysis.js) on hand-made samples: the footfall
// rule's chatter bridging and blip dropping, the contact source, tilt, percentiles, health and
// the pose estimate's error against the nearest ground truth.
//   node analysis_test.mjs <web_dashboard dir>
import assert from "node:assert/strict";
import path from "node:path";
import { test } from "node:test";
import { pathToFileURL } from "node:url";

const a = await import(pathToFileURL(path.resolve(process.argv[2], "src", "analysis.js")).href);
const ms = 1e6;
// Samples every 5 ms; `pattern` one character per sample: "#" contact, "." none.
const samples = (pattern) => [...pattern].map((c, i) => ({ ns: i * 5 * ms, contact: c === "#" }));

test("a stance from the first sample is a bar but not a footfall; later touch-downs are footfalls", () => {
  const s = a.stances(samples("########........########........######"));
  assert.deepEqual(s.map((x) => x.footfall), [false, true, true]);
  assert.deepEqual(s.map((x) => [x.start / ms, x.end / ms]), [[0, 40], [80, 120], [160, 185]]);
});

test("gaps shorter than 20 ms are bridged (touch-down chatter), 20 ms or more are not", () => {
  assert.equal(a.stances(samples("......######...######......")).length, 1);  // 15 ms gap
  assert.equal(a.stances(samples("......######....######......")).length, 2);  // 20 ms gap
});

test("stances shorter than 20 ms are dropped, also after bridging", () => {
  assert.equal(a.stances(samples("......###......")).length, 0);  // 15 ms
  assert.equal(a.stances(samples("......####.....")).length, 1);  // 20 ms
  assert.equal(a.stances(samples("....##..##.......")).length, 1);  // 10 + 10 ms gap + 10 = 30 ms
});

test("ground truth is the contact source when present, else the foot board's touch or force", () => {
  const gt = [{ ns: 0, msg: { feet: [{ name: "lf_foot", contact: true }] } }];
  const fc = [
    { ns: 0, msg: { feet: [{ name: "lf_foot", touch: false, normal_force: 5 }, { name: "rh_foot", touch: false, normal_force: 1 }] } },
    { ns: 5 * ms, msg: { feet: [{ name: "lf_foot", touch: true, normal_force: 0 }, { name: "rh_foot", touch: false, normal_force: 0 }] } },
  ];
  assert.equal(a.contactSamples(gt, fc).source, "/sim/ground_truth");
  const board = a.contactSamples([], fc);
  assert.equal(board.source, "/sensors/foot_contacts");
  assert.deepEqual(board.legs.lf.map((s) => s.contact), [true, true]);
  assert.deepEqual(board.legs.rh.map((s) => s.contact), [false, false]);
  assert.equal(a.contactSamples([], []).source, null);
});

test("tilt: roll and pitch of a rotation, null when the orientation is not provided", () => {
  const half = 0.2 / 2;
  const roll = a.tilt({ x: Math.sin(half), y: 0, z: 0, w: Math.cos(half) });
  assert.ok(Math.abs(roll.roll - 0.2) < 1e-12 && Math.abs(roll.pitch) < 1e-12);
  const pitch = a.tilt({ x: 0, y: Math.sin(-0.15), z: 0, w: Math.cos(-0.15) });
  assert.ok(Math.abs(pitch.pitch + 0.3) < 1e-12 && Math.abs(pitch.roll) < 1e-12);
  assert.equal(a.tilt({ x: 0, y: 0, z: 0, w: 0 }), null);
});

test("nearest-rank percentiles", () => {
  const v = [5, 1, 4, 2, 3, 10, 9, 8, 7, 6];
  assert.equal(a.percentile(v, 50), 5);
  assert.equal(a.percentile(v, 95), 10);
  assert.equal(a.percentile(v, 10), 1);
  assert.ok(Number.isNaN(a.percentile([], 50)));
});

test("health: rate, percentiles and restarts per node, restarts of nodes that never beat too", () => {
  const beat = (t, node, exec) => ({ t, msg: { node, loops: [{ exec_mean_ns: String(exec), exec_max_ns: "900", jitter_p99_ns: "40" }] } });
  const hb = [beat(0, "a", 100), beat(1, "a", 300), beat(2, "a", 200), beat(0.5, "b", 50)];
  const ev = [
    { t: 1, msg: { kind: "restart_scheduled", source: "a" } },
    { t: 1.5, msg: { kind: "exited", source: "a" } },
    { t: 2, msg: { kind: "restart_scheduled", source: "c" } },
  ];
  const h = a.health(hb, ev);
  assert.deepEqual(h.map((n) => n.node), ["a", "b", "c"]);
  assert.equal(h[0].rateHz, 1);
  assert.equal(h[0].execP50, 200);
  assert.equal(h[0].restarts, 1);
  assert.ok(Number.isNaN(h[1].rateHz));
  assert.equal(h[2].restarts, 1);
  assert.ok(Number.isNaN(h[2].execMax));
});

test("commanded position: the last command naming the joint at or before each time", () => {
  const cmd = (t, joints) => ({ t, msg: { joints: joints.map(([name, position]) => ({ name, position })) } });
  const commands = [cmd(0.1, [["k", 1]]), cmd(0.2, [["h", 5]]), cmd(0.3, [["k", 2]])];
  assert.deepEqual(a.commandedAt(commands, "k", [0, 0.1, 0.25, 0.3, 1]), [null, 1, 1, 2, 2]);
});

const deg = Math.PI / 180;
// Columns of poses: [[ns, x, y, yaw (deg)], ...].
const poses = (rows) => ({ ns: rows.map((r) => r[0]), x: rows.map((r) => r[1]), y: rows.map((r) => r[2]), yaw: rows.map((r) => r[3] * deg) });

test("pose error: each estimate against the ground-truth sample nearest in stamp, not the one at or before it", () => {
  const truth = poses([[0, 0, 0, 0], [5 * ms, 1, 0, 10], [10 * ms, 2, 0, 20]]);
  const e = a.poseErrors(truth, poses([[8 * ms, 2, 1, 25], [6 * ms, 1, 0, 10], [-1 * ms, 0, 0.5, 0]]));
  assert.deepEqual(e.truth, [2, 1, 0]);
  assert.deepEqual(e.xy, [1, 0, 0.5]);
  assert.ok(Math.abs(e.yaw[0] - 5 * deg) < 1e-12 && e.yaw[1] === 0);
  assert.equal(e.matched, 3);
});

test("pose error: a tie goes to the earlier sample; beyond the last sample the last one is nearest", () => {
  const truth = poses([[0, 0, 0, 0], [10 * ms, 1, 0, 0]]);
  assert.deepEqual(a.poseErrors(truth, poses([[5 * ms, 0, 0, 0], [12 * ms, 1, 0, 0]])).truth, [0, 1]);
});

test("pose error: none for an estimate with no ground truth within 50 ms, or with no ground truth at all", () => {
  const truth = poses([[0, 0, 0, 0], [200 * ms, 1, 0, 0]]);
  const e = a.poseErrors(truth, poses([[100 * ms, 0, 0, 0], [240 * ms, 1, 0.3, 0], [260 * ms, 1, 0, 0]]));
  assert.deepEqual(e.xy, [null, 0.3, null]);
  assert.equal(e.matched, 1);
  assert.equal(a.POSE_MATCH_MAX_GAP_NS, 50 * ms);
  assert.deepEqual(a.poseErrors(poses([]), poses([[0, 0, 0, 0]])), { xy: [null], yaw: [null], truth: [null], matched: 0 });
});

test("pose error: yaw error wraps across +-180 deg", () => {
  const e = a.poseErrors(poses([[0, 0, 0, 179], [5 * ms, 0, 0, -179]]), poses([[0, 0, 0, -179], [5 * ms, 0, 0, 178]]));
  assert.ok(Math.abs(e.yaw[0] - 2 * deg) < 1e-12, `${e.yaw[0] / deg}`);
  assert.ok(Math.abs(e.yaw[1] + 3 * deg) < 1e-12, `${e.yaw[1] / deg}`);
  assert.ok(Math.abs(a.wrapAngle(3 * Math.PI) + Math.PI) < 1e-12 && Math.abs(a.wrapAngle(-0.5) + 0.5) < 1e-15);
});

test("pose error: ground truth out of stamp order (two publishers interleaved) is matched by stamp", () => {
  const truth = poses([[10 * ms, 2, 0, 0], [0, 0, 0, 0], [5 * ms, 1, 0, 0]]);
  const e = a.poseErrors(truth, poses([[1 * ms, 0, 0, 0], [9 * ms, 2, 0, 0], [4 * ms, 1, 0, 0]]));
  assert.deepEqual(e.truth, [1, 0, 2]);
  assert.deepEqual(e.xy, [0, 0, 0]);
});

test("summary of a series skips the gaps", () => {
  assert.deepEqual(a.summary([null, 1, 3, null, 2]), { n: 3, mean: 2, max: 3, last: 2 });
  assert.ok(Number.isNaN(a.summary([null]).mean));
});
