// Gait diagram: one row per leg, a bar per stance (README "Gait diagram" for the footfall rule),
// gait labels of /sim/annotations (kind "gait") as bands above. SVG, so that every bar is an
// element (rect.stance, data-leg, data-footfall) and clicking sets the cursor. A log longer than
// WINDOW_MAX_S shows a WINDOW_S window that follows the cursor (every bar stays in the SVG).
import { ContactTrack, LEGS, annotationOf, boardContact, byTime, indexAt, legOf, stances, truthContact } from "../analysis.js";
import { LEG_COLORS, Panel, fmt } from "../ui.js";

const SVG = "http://www.w3.org/2000/svg";
const svg = (tag, attrs) => {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  return e;
};
const LABEL_COLORS = ["#c6dbef", "#fdd0a2", "#c7e9c0", "#dadaeb", "#fcbba1", "#d9d9d9"];
const WINDOW_MAX_S = 30;
const WINDOW_S = 20;

export class GaitPanel {
  constructor(container, log, setCursor) {
    this.p = new Panel(container, "gait", "Gait diagram (stance per leg)", ["/sim/ground_truth", "/sensors/foot_contacts", "/sim/annotations"]);
    this.setCursor = setCursor;
    this.truth = {};
    this.board = {};
    this.annotations = [];
    const track = (tracks, leg) => (tracks[leg] ??= new ContactTrack());
    this.handlers = {
      "/sim/ground_truth": (e) => {
        for (const f of e.msg.feet) track(this.truth, legOf(f.name)).add(e.ns, truthContact(f));
      },
      "/sensors/foot_contacts": (e) => {
        for (const f of e.msg.feet) track(this.board, legOf(f.name)).add(e.ns, boardContact(f));
      },
      "/sim/annotations": (e) => {
        const a = annotationOf(e, "gait");
        if (a) this.annotations.push(a);
      },
    };
  }

  build(log) {
    const source = Object.keys(this.truth).length ? "/sim/ground_truth" : Object.keys(this.board).length ? "/sensors/foot_contacts" : null;
    const tracks = source === "/sim/ground_truth" ? this.truth : this.board;
    this.labels = byTime(this.annotations);
    this.stances = {};
    for (const [leg, track] of Object.entries(tracks)) this.stances[leg] = stances(track.all);
    this.truth = this.board = null;
    this.legs = [...LEGS.filter((l) => this.stances[l]), ...Object.keys(this.stances).filter((l) => !LEGS.includes(l))];
    const counts = { source: source ?? "none", labels: this.labels.length, bars: 0, footfalls: 0 };
    for (const leg of this.legs) {
      counts[`footfalls_${leg}`] = this.stances[leg].filter((s) => s.footfall).length;
      counts.footfalls += counts[`footfalls_${leg}`];
      counts.bars += this.stances[leg].length;
    }
    this.p.counts(counts);
    if (!source) {
      this.p.empty("No foot contacts: neither /sim/ground_truth nor /sensors/foot_contacts is in this log.");
      return;
    }
    this.p.filled();
    this.duration = Math.max(log.durationS, 1e-9);
    this.span = this.duration > WINDOW_MAX_S ? WINDOW_S : this.duration;
    const W = 560, left = 40, right = 10, rowH = 26, top = 26;
    const H = top + rowH * this.legs.length + 22;
    this.geom = { W, H, left, top, rowH, width: W - left - right, k: (W - left - right) / this.span };
    this.root = svg("svg", { viewBox: `0 0 ${W} ${H}`, width: "100%", class: "gait" });
    const clip = svg("clipPath", { id: "gait-clip" });
    clip.append(svg("rect", { x: left, y: 0, width: this.geom.width, height: H }));
    this.root.append(clip);
    const view = svg("g", { "clip-path": "url(#gait-clip)" });
    // Bars in seconds, scaled into the window by the group's transform.
    this.bars = svg("g", { class: "bars" });
    view.append(this.bars);
    this.root.append(view);
    const minW = 1 / this.geom.k;
    const distinct = [...new Set(this.labels.map((l) => l.label))];
    for (const a of this.labels) {
      this.bars.append(svg("rect", { class: "gait-label", x: a.t, y: 2, width: Math.max(minW, a.end - a.t), height: 18, fill: LABEL_COLORS[distinct.indexOf(a.label) % LABEL_COLORS.length] }));
    }
    this.legs.forEach((leg, row) => {
      const y = top + row * rowH;
      const name = svg("text", { x: 4, y: y + rowH * 0.65, "font-size": 12 });
      name.textContent = leg;
      this.root.append(name);
      for (const s of this.stances[leg]) {
        this.bars.append(svg("rect", { class: "stance", "data-leg": leg, "data-footfall": String(s.footfall), x: s.start / 1e9, y: y + 3, width: Math.max(minW, (s.end - s.start) / 1e9), height: rowH - 6, fill: LEG_COLORS[leg] ?? "#555" }));
      }
    });
    // Label names and time ticks are redrawn for the window (text must not be scaled).
    this.texts = svg("g", { class: "texts" });
    this.root.append(this.texts);
    this.line = svg("line", { class: "cursor", x1: left, x2: left, y1: 0, y2: H - 18, stroke: "#000", "stroke-width": 1.5 });
    this.root.append(this.line);
    this.root.addEventListener("click", (ev) => {
      const r = this.root.getBoundingClientRect();
      const px = ((ev.clientX - r.left) / r.width) * W;
      this.setCursor(this.x0 + (px - left) / this.geom.k);
    });
    this.p.body.replaceChildren(this.root);
  }

  window(t) {
    const x0 = Math.min(Math.max(t - this.span / 2, 0), Math.max(0, this.duration - this.span));
    if (x0 === this.x0) return;
    this.x0 = x0;
    const { left, k, H } = this.geom;
    this.bars.setAttribute("transform", `translate(${left - x0 * k} 0) scale(${k} 1)`);
    const x = (s) => left + (s - x0) * k;
    const texts = [];
    for (const a of this.labels) {
      if (a.end < x0 || a.t > x0 + this.span) continue;
      const text = svg("text", { x: x(Math.max(a.t, x0)) + 3, y: 15, "font-size": 11 });
      text.textContent = a.label;
      texts.push(text);
    }
    const step = this.span > 40 ? 10 : this.span > 8 ? 2 : this.span > 2 ? 1 : 0.5;
    for (let tick = Math.ceil(x0 / step) * step; tick <= x0 + this.span + 1e-9; tick += step) {
      const tx = svg("text", { x: x(tick), y: H - 6, "font-size": 10, "text-anchor": "middle" });
      tx.textContent = `${+tick.toFixed(1)}`;
      texts.push(tx);
    }
    this.texts.replaceChildren(...texts);
  }

  update(t) {
    if (!this.root) return;
    this.window(t);
    const x = this.geom.left + (t - this.x0) * this.geom.k;
    this.line.setAttribute("x1", x);
    this.line.setAttribute("x2", x);
    const ns = t * 1e9;
    const phases = this.legs.map((leg) => `${leg} ${this.stances[leg].some((s) => s.start <= ns && ns < s.end) ? "stance" : "swing"}`);
    const i = indexAt(this.labels, t);
    const label = i >= 0 && t <= this.labels[i].end ? this.labels[i].label : "–";
    this.p.read(`t = ${fmt(t, 3)} s: ${phases.join(", ")}; gait ${label}`);
  }
}
