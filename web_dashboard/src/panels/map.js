// Robot path on the map: base_link of /sim/ground_truth in map, the goal of /macro/planner/goal
// (with its tolerance) and the planned path of /macro/planner/path in effect at the cursor;
// obstacles of the ground truth as boxes.
import { byTime, entryAt, extent, lastAtOrBefore, num, yaw } from "../analysis.js";
import { Panel, el, fmt } from "../ui.js";

export class MapPanel {
  constructor(container, log, setCursor) {
    this.p = new Panel(container, "map", "Path on the map", ["/sim/ground_truth", "/macro/planner/goal", "/macro/planner/path"]);
    this.setCursor = setCursor;
    this.truth = { ts: [], xs: [], ys: [], yaws: [] };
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
      "/macro/planner/goal": (e) => this.goals.push({ t: e.t, x: num(e.msg.target?.position?.x), y: num(e.msg.target?.position?.y), tol: num(e.msg.position_tolerance) }),
      "/macro/planner/path": (e) => this.paths.push({ t: e.t, poses: e.msg.poses.map((p) => ({ x: num(p.position?.x), y: num(p.position?.y) })), planner: e.msg.planner }),
    };
  }

  build() {
    const truth = this.truth;
    byTime(this.goals);
    byTime(this.paths);
    this.obstacles = this.obstacles.filter((o) => o.present);
    this.p.counts({ count: truth.ts.length, goals: this.goals.length, paths: this.paths.length, planPoses: this.paths.length ? this.paths[this.paths.length - 1].poses.length : 0 });
    if (!truth.ts.length && !this.goals.length && !this.paths.length) {
      this.p.empty("No /sim/ground_truth, goal or planned path in this log.");
      return;
    }
    this.p.filled();
    this.canvas = el("canvas", { width: "560", height: "320" });
    this.p.body.replaceChildren(this.canvas);
    const bx = extent(truth.xs), by = extent(truth.ys);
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
    ctx.strokeStyle = "#1f77b4";
    ctx.lineWidth = 2;
    const { xs, ys } = this.truth;
    if (xs.length > 1) {
      ctx.beginPath();
      const [x0, y0] = this.project(xs[0], ys[0]);
      ctx.moveTo(x0, y0);
      for (let i = 1; i < xs.length; ++i) {
        const [x, y] = this.project(xs[i], ys[i]);
        ctx.lineTo(x, y);
      }
      ctx.stroke();
    }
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
    const plan = entryAt(this.paths, t);
    if (plan) {
      ctx.setLineDash([6, 4]);
      ctx.strokeStyle = "#9467bd";
      ctx.lineWidth = 2;
      line(ctx, plan.poses.map((p) => this.project(p.x, p.y)));
      ctx.setLineDash([]);
    }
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
    const i = this.truth.ts.length ? Math.max(0, lastAtOrBefore(this.truth.ts, t)) : -1;
    const here = i >= 0 ? { x: this.truth.xs[i], y: this.truth.ys[i], yaw: this.truth.yaws[i] } : null;
    if (here) {
      const [px, py] = this.project(here.x, here.y);
      ctx.fillStyle = "#d62728";
      ctx.beginPath();
      ctx.arc(px, py, 5, 0, 2 * Math.PI);
      ctx.fill();
      ctx.strokeStyle = "#d62728";
      line(ctx, [[px, py], [px + 18 * Math.cos(here.yaw), py - 18 * Math.sin(here.yaw)]]);
    }
    this.p.read(
      (here ? `base (${fmt(here.x, 3)}, ${fmt(here.y, 3)}) m, yaw ${fmt((here.yaw * 180) / Math.PI, 1)}°` : "no pose yet") +
        (goal ? `; goal (${fmt(goal.x, 2)}, ${fmt(goal.y, 2)}) m, ${here ? fmt(Math.hypot(goal.x - here.x, goal.y - here.y), 2) + " m away" : ""}` : "") +
        (plan ? `; plan ${plan.poses.length} poses (${plan.planner})` : ""),
    );
  }
}

function line(ctx, pts) {
  if (pts.length < 2) return;
  ctx.beginPath();
  ctx.moveTo(pts[0][0], pts[0][1]);
  for (let i = 1; i < pts.length; ++i) ctx.lineTo(pts[i][0], pts[i][1]);
  ctx.stroke();
}
