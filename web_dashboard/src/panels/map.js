// Robot path on the map: base_link of /sim/ground_truth and the localized pose of
// /meso/localization/pose in map, the goal of /macro/planner/goal (with its tolerance), the
// planned path of /macro/planner/path in effect at the cursor over the earlier ones (replans,
// faint); a path without poses (no solution) is marked at the robot. Obstacles of the ground
// truth as boxes.
import { byTime, entryAt, extent, indexAt, lastAtOrBefore, num, yaw } from "../analysis.js";
import { Panel, el, fmt } from "../ui.js";

const COLORS = { truth: "#1f77b4", estimate: "#ff7f0e", plan: "#9467bd", earlier: "rgba(148,103,189,0.28)", goal: "#2ca02c", robot: "#d62728", noPath: "#b00" };
const trajectory = () => ({ ts: [], xs: [], ys: [], yaws: [] });
const statusName = (s) => String(s ?? "").replace("PLANNER_STATUS_", "");

export class MapPanel {
  constructor(container, log, setCursor) {
    this.p = new Panel(container, "map", "Path on the map", ["/sim/ground_truth", "/meso/localization/pose", "/macro/planner/goal", "/macro/planner/path"]);
    this.setCursor = setCursor;
    this.truth = trajectory();
    this.estimate = trajectory();
    this.goals = [];
    this.paths = [];
    this.obstacles = [];
    this.handlers = {
      "/sim/ground_truth": (e) => {
        const pose = e.msg.base?.pose;
        this.truth.ts.push(e.t);
        this.truth.xs.push(num(pose?.position?.x));
        this.truth.ys.push(num(pose?.position?.y));
        this.truth.yaws.push(yaw(pose?.orientation));
        this.obstacles = e.msg.obstacles;  // of the last ground truth
      },
      "/meso/localization/pose": (e) => {
        // Only an estimate in map shares the ground truth's frame.
        const frame = e.msg.header?.frame_id;
        if (frame && frame !== "map") return;
        const pose = e.msg.pose;
        this.estimate.ts.push(e.t);
        this.estimate.xs.push(num(pose?.position?.x));
        this.estimate.ys.push(num(pose?.position?.y));
        this.estimate.yaws.push(yaw(pose?.orientation));
      },
      "/macro/planner/goal": (e) => this.goals.push({ t: e.t, x: num(e.msg.target?.position?.x), y: num(e.msg.target?.position?.y), tol: num(e.msg.position_tolerance) }),
      "/macro/planner/path": (e) =>
        this.paths.push({
          t: e.t,
          poses: e.msg.poses.map((p) => ({ x: num(p.position?.x), y: num(p.position?.y) })),
          planner: e.msg.planner,
          status: statusName(e.msg.status),
          replanned: e.msg.replanned,
        }),
    };
  }

  build() {
    const truth = this.truth;
    const estimate = this.estimate;
    byTime(this.goals);
    byTime(this.paths);
    // In lock-step the planner repeats its path with every pose (and says UNSPECIFIED before its
    // first plan): a plan is a path that differs from the one before it.
    const same = (a, b) =>
      a.status === b.status && a.poses.length === b.poses.length && a.poses.every((q, i) => q.x === b.poses[i].x && q.y === b.poses[i].y);
    const unplanned = (p) => ["", "0", "UNSPECIFIED"].includes(p.status);
    this.paths = this.paths.filter((p, i, all) => !unplanned(p) && (i === 0 || !same(p, all[i - 1])));
    this.obstacles = this.obstacles.filter((o) => o.present);
    const noPaths = this.paths.filter((p) => !p.poses.length).length;
    this.p.counts({
      count: truth.ts.length,
      poses: estimate.ts.length,
      goals: this.goals.length,
      paths: this.paths.length,
      noPaths,
      planPoses: this.paths.length ? this.paths[this.paths.length - 1].poses.length : 0,
    });
    if (!truth.ts.length && !estimate.ts.length && !this.goals.length && !this.paths.length) {
      this.p.empty("No /sim/ground_truth, localized pose, goal or planned path in this log.");
      return;
    }
    this.p.filled();
    this.canvas = el("canvas", { width: "560", height: "320" });
    const item = (kind, color, text) => el("span", { class: `swatch ${kind}`, style: `--c:${color}`, text });
    this.legend = el(
      "div",
      { class: "legend" },
      truth.ts.length ? item("line", COLORS.truth, "ground truth") : null,
      estimate.ts.length ? item("line", COLORS.estimate, "localized pose") : null,
      this.paths.length ? item("dashed", COLORS.plan, "path in effect") : null,
      this.paths.length > 1 ? item("line", COLORS.earlier, `earlier paths (${this.paths.length - 1} replans)`) : null,
      this.goals.length ? item("ring", COLORS.goal, "goal") : null,
      noPaths ? item("cross", COLORS.noPath, `no path (${noPaths} of ${this.paths.length} plans)`) : null,
    );
    this.p.body.replaceChildren(this.canvas, this.legend);
    const bx = extent(truth.xs), by = extent(truth.ys);
    extent(estimate.xs, bx);
    extent(estimate.ys, by);
    const more = [...this.goals, ...this.obstacles.map((o) => ({ x: num(o.pose?.position?.x), y: num(o.pose?.position?.y) }))];
    for (const p of this.paths) for (const q of p.poses) more.push(q);
    extent(more.map((p) => p.x), bx);
    extent(more.map((p) => p.y), by);
    this.box = { x0: bx[0] - 0.3, x1: bx[1] + 0.3, y0: by[0] - 0.3, y1: by[1] + 0.3 };
    this.canvas.addEventListener("click", (ev) => {
      // Clicking the map puts the cursor on the nearest ground-truth pose.
      const [mx, my] = this.unproject(ev.offsetX * (this.canvas.width / this.canvas.clientWidth), ev.offsetY * (this.canvas.height / this.canvas.clientHeight));
      let best = -1, bestD = Infinity;
      for (let i = 0; i < truth.ts.length; ++i) {
        const d = Math.hypot(truth.xs[i] - mx, truth.ys[i] - my);
        if (d < bestD) (best = i), (bestD = d);
      }
      if (best >= 0) this.setCursor(truth.ts[best]);
    });
    this.drawBackground();
  }

  // Grid, obstacles and the whole path once, in an offscreen canvas: the cursor only redraws
  // the plan, goal and robot over it.
  drawBackground() {
    this.background = document.createElement("canvas");
    this.background.width = this.canvas.width;
    this.background.height = this.canvas.height;
    const ctx = this.background.getContext("2d");
    const { s } = this.scale();
    ctx.fillStyle = "#fff";
    ctx.fillRect(0, 0, this.background.width, this.background.height);
    ctx.strokeStyle = "#eee";
    ctx.lineWidth = 1;
    for (let gx = Math.ceil(this.box.x0 * 2) / 2; gx <= this.box.x1; gx += 0.5) line(ctx, [this.project(gx, this.box.y0), this.project(gx, this.box.y1)]);
    for (let gy = Math.ceil(this.box.y0 * 2) / 2; gy <= this.box.y1; gy += 0.5) line(ctx, [this.project(this.box.x0, gy), this.project(this.box.x1, gy)]);
    ctx.fillStyle = "rgba(120,120,120,0.5)";
    for (const o of this.obstacles) {
      const [cx, cy] = this.project(num(o.pose?.position?.x), num(o.pose?.position?.y));
      const w = num(o.size?.x) * s, h = num(o.size?.y) * s;
      ctx.fillRect(cx - w / 2, cy - h / 2, w, h);
    }
    ctx.lineWidth = 2;
    ctx.strokeStyle = COLORS.truth;
    this.polyline(ctx, this.truth);
    ctx.lineWidth = 1.5;
    ctx.strokeStyle = COLORS.estimate;
    this.polyline(ctx, this.estimate);
  }

  // A trajectory of columns, without building an array of points (10^4-10^5 samples).
  polyline(ctx, { xs, ys }) {
    if (xs.length < 2) return;
    ctx.beginPath();
    const [x0, y0] = this.project(xs[0], ys[0]);
    ctx.moveTo(x0, y0);
    for (let i = 1; i < xs.length; ++i) {
      const [x, y] = this.project(xs[i], ys[i]);
      ctx.lineTo(x, y);
    }
    ctx.stroke();
  }

  scale() {
    const { width, height } = this.canvas;
    const s = Math.min((width - 20) / (this.box.x1 - this.box.x0), (height - 20) / (this.box.y1 - this.box.y0));
    return { s, ox: 10 + (width - 20 - s * (this.box.x1 - this.box.x0)) / 2, oy: 10 + (height - 20 - s * (this.box.y1 - this.box.y0)) / 2 };
  }

  // map x forward/y left: x to the right on screen, y up.
  project(x, y) {
    const { s, ox, oy } = this.scale();
    return [ox + (x - this.box.x0) * s, this.canvas.height - (oy + (y - this.box.y0) * s)];
  }

  unproject(px, py) {
    const { s, ox, oy } = this.scale();
    return [(px - ox) / s + this.box.x0, (this.canvas.height - py - oy) / s + this.box.y0];
  }

  update(t) {
    if (!this.canvas) return;
    const ctx = this.canvas.getContext("2d");
    const { s } = this.scale();
    ctx.drawImage(this.background, 0, 0);
    // The path in effect: the last one at or before the cursor, else the first.
    const k = this.paths.length ? Math.max(0, indexAt(this.paths, t)) : -1;
    const plan = k >= 0 ? this.paths[k] : null;
    let earlier = 0;
    ctx.strokeStyle = COLORS.earlier;
    ctx.lineWidth = 1.5;
    for (let j = 0; j < k; ++j) {
      if (this.paths[j].poses.length < 2) continue;
      line(ctx, this.paths[j].poses.map((p) => this.project(p.x, p.y)));
      ++earlier;
    }
    if (plan?.poses.length) {
      ctx.setLineDash([6, 4]);
      ctx.strokeStyle = COLORS.plan;
      ctx.lineWidth = 2;
      line(ctx, plan.poses.map((p) => this.project(p.x, p.y)));
      ctx.setLineDash([]);
    }
    const noPath = Boolean(plan && !plan.poses.length);
    this.p.counts({ plan: k, planPosesAt: plan ? plan.poses.length : 0, earlier, noPath });
    const goal = entryAt(this.goals, t);
    if (goal) {
      const [gx, gy] = this.project(goal.x, goal.y);
      ctx.strokeStyle = "#2ca02c";
      ctx.lineWidth = 2;
      ctx.beginPath();
      ctx.arc(gx, gy, Math.max(4, goal.tol * s), 0, 2 * Math.PI);
      ctx.stroke();
      ctx.fillStyle = "#2ca02c";
      ctx.fillText("goal", gx + 6, gy - 6);
    }
    const here = at(this.truth, t);
    const guess = at(this.estimate, t);
    if (guess) {
      const [px, py] = this.project(guess.x, guess.y);
      ctx.strokeStyle = COLORS.estimate;
      ctx.lineWidth = 2;
      ctx.beginPath();
      ctx.arc(px, py, 5, 0, 2 * Math.PI);
      ctx.stroke();
      line(ctx, [[px, py], [px + 18 * Math.cos(guess.yaw), py - 18 * Math.sin(guess.yaw)]]);
    }
    if (here) {
      const [px, py] = this.project(here.x, here.y);
      ctx.fillStyle = COLORS.robot;
      ctx.beginPath();
      ctx.arc(px, py, 5, 0, 2 * Math.PI);
      ctx.fill();
      ctx.strokeStyle = COLORS.robot;
      ctx.lineWidth = 2;
      line(ctx, [[px, py], [px + 18 * Math.cos(here.yaw), py - 18 * Math.sin(here.yaw)]]);
    }
    if (noPath) {
      // At the robot, where the plan would start; in a corner when no pose is known.
      const robot = here ?? guess;
      const [px, py] = robot ? this.project(robot.x, robot.y) : [20, 20];
      ctx.save();
      ctx.strokeStyle = COLORS.noPath;
      ctx.lineWidth = 3;
      line(ctx, [[px - 8, py - 8], [px + 8, py + 8]]);
      line(ctx, [[px - 8, py + 8], [px + 8, py - 8]]);
      ctx.fillStyle = COLORS.noPath;
      ctx.font = "bold 13px system-ui, sans-serif";
      ctx.fillText(`no path${plan.status ? ` (${plan.status})` : ""}`, px + 11, py + 16);
      ctx.restore();
    }
    const planText = !plan
      ? ""
      : `; plan ${k + 1} of ${this.paths.length}${plan.replanned ? " (replanned)" : ""}: ` +
        (noPath ? `no path (${plan.status || "no status"})` : `${plan.poses.length} poses (${plan.planner})`);
    this.p.read(
      (here ? `base (${fmt(here.x, 3)}, ${fmt(here.y, 3)}) m, yaw ${fmt((here.yaw * 180) / Math.PI, 1)}°` : "no pose yet") +
        (guess ? `; estimate (${fmt(guess.x, 3)}, ${fmt(guess.y, 3)}) m` : "") +
        (goal ? `; goal (${fmt(goal.x, 2)}, ${fmt(goal.y, 2)}) m, ${here ? fmt(Math.hypot(goal.x - here.x, goal.y - here.y), 2) + " m away" : ""}` : "") +
        planText,
    );
  }
}

// The sample of a trajectory at or before time t (the first before it starts); null when empty.
function at(c, t) {
  if (!c.ts.length) return null;
  const i = Math.max(0, lastAtOrBefore(c.ts, t));
  return { x: c.xs[i], y: c.ys[i], yaw: c.yaws[i] };
}

function line(ctx, pts) {
  if (pts.length < 2) return;
  ctx.beginPath();
  ctx.moveTo(pts[0][0], pts[0][1]);
  for (let i = 1; i < pts.length; ++i) ctx.lineTo(pts[i][0], pts[i][1]);
  ctx.stroke();
}
