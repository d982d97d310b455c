// Per-service health from /system/heartbeat: heartbeat rate, loop execution-time percentiles,
// worst jitter, CPU, lifecycle state and health at the cursor; restarts from the launcher's
// /system/events ("restart_scheduled"), and the events up to the cursor.
import { byTime, health, indexAt, num } from "../analysis.js";
import { Panel, el, fmt } from "../ui.js";

const us = (ns) => fmt(ns / 1e3, 1);
const short = (s, prefix) => String(s).replace(prefix, "").toLowerCase();

export class HealthPanel {
  constructor(container) {
    this.p = new Panel(container, "health", "Service health", ["/system/heartbeat", "/system/events"]);
    this.beats = [];
    this.events = [];
    // What the table and the cursor need of each heartbeat and event, not the whole message.
    this.handlers = {
      "/system/heartbeat": (e) => {
        const m = e.msg;
        const loops = m.loops.map((l) => ({ exec_mean_ns: l.exec_mean_ns, exec_max_ns: l.exec_max_ns, jitter_p99_ns: l.jitter_p99_ns }));
        this.beats.push({ t: e.t, msg: { node: m.node, state: m.state, health: m.health, cpu_percent: m.cpu_percent, loops } });
      },
      "/system/events": (e) => this.events.push({ t: e.t, msg: { source: e.msg.source, kind: e.msg.kind, text: e.msg.text } }),
    };
  }

  build() {
    byTime(this.beats);
    byTime(this.events);
    this.nodes = health(this.beats, this.events);
    this.p.counts({ count: this.beats.length, nodes: this.nodes.length, events: this.events.length, restarts: this.nodes.reduce((a, n) => a + n.restarts, 0) });
    if (!this.nodes.length) {
      this.p.empty("No /system/heartbeat or /system/events in this log.");
      return;
    }
    this.p.filled();
    const head = ["service", "beats", "rate Hz", "exec p50 µs", "p95 µs", "p99 µs", "exec max µs", "jitter p99 µs", "restarts", "state", "health", "cpu %"];
    this.table = el("table", { class: "health" }, el("tr", {}, ...head.map((h) => el("th", { text: h }))));
    this.rows = new Map();
    for (const n of this.nodes) {
      const live = [el("td"), el("td"), el("td")];
      const row = el(
        "tr",
        { "data-node": n.node, "data-beats": String(n.beats.length), "data-restarts": String(n.restarts) },
        el("td", { text: n.node }), el("td", { text: String(n.beats.length) }), el("td", { text: fmt(n.rateHz, 2) }),
        el("td", { text: us(n.execP50) }), el("td", { text: us(n.execP95) }), el("td", { text: us(n.execP99) }),
        el("td", { text: us(n.execMax) }), el("td", { text: us(n.jitterP99) }), el("td", { class: n.restarts ? "bad" : "", text: String(n.restarts) }),
        ...live,
      );
      this.rows.set(n.node, live);
      this.table.append(row);
    }
    this.log = el("ul", { class: "events" });
    this.p.body.replaceChildren(this.table, this.log);
  }

  update(t) {
    if (!this.nodes?.length) return;
    const parts = [];
    for (const n of this.nodes) {
      const [state, healthCell, cpu] = this.rows.get(n.node);
      const at = n.beats.length && n.beats[0].t <= t ? indexAt(n.beats, t) : -1;
      const beat = at >= 0 ? n.beats[at] : null;
      state.textContent = beat ? short(beat.msg.state, "LIFECYCLE_STATE_") : "–";
      healthCell.textContent = beat ? short(beat.msg.health, "HEALTH_LEVEL_") : "–";
      healthCell.className = beat && beat.msg.health !== "HEALTH_LEVEL_OK" ? "bad" : "";
      cpu.textContent = beat ? fmt(num(beat.msg.cpu_percent), 1) : "–";
      parts.push(`${n.node} ${beat ? `${healthCell.textContent} (beat ${at + 1} at ${fmt(beat.t, 2)} s)` : "no beat yet"}`);
    }
    const upto = indexAt(this.events, t);
    const shown = this.events.slice(Math.max(0, upto - 5), upto + 1);
    this.log.replaceChildren(...shown.map((e) => el("li", { text: `${fmt(e.t, 2)} s ${e.msg.source}: ${e.msg.kind} — ${e.msg.text}` })));
    this.p.read(`${upto + 1} events so far; ${parts.join("; ")}`);
  }
}
