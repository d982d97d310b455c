// Joint position tracking: measured position (/sensors/joint_states) against the commanded one
// (/actuators/joint_commands, the last command naming the joint at each measurement) for a
// joint picked from the list, with the tracking error. Kept per joint as columns.
import { lastAtOrBefore, num, valuesAt } from "../analysis.js";
import { Panel, TimeChart, el, fmt } from "../ui.js";

export class JointsPanel {
  constructor(container, log, setCursor) {
    this.p = new Panel(container, "joints", "Joint tracking", ["/sensors/joint_states", "/actuators/joint_commands"]);
    this.setCursor = setCursor;
    this.stateCount = 0;
    this.commandCount = 0;
    this.measured = new Map();  // joint -> {ts, position, velocity}
    this.commands = new Map();  // joint -> [{t, v}]
    this.handlers = {
      "/sensors/joint_states": (e) => {
        ++this.stateCount;
        for (const j of e.msg.joints) {
          let m = this.measured.get(j.name);
          if (!m) this.measured.set(j.name, (m = { ts: [], position: [], velocity: [] }));
          m.ts.push(e.t);
          m.position.push(num(j.position));
          m.velocity.push(num(j.velocity));
        }
      },
      "/actuators/joint_commands": (e) => {
        ++this.commandCount;
        for (const j of e.msg.joints) {
          if (!this.commands.has(j.name)) this.commands.set(j.name, []);
          this.commands.get(j.name).push({ t: e.t, v: num(j.position) });
        }
      },
    };
  }

  build() {
    const names = [...this.measured.keys()];
    for (const series of this.commands.values()) series.sort((a, b) => a.t - b.t);
    this.p.counts({ count: this.stateCount, commands: this.commandCount, joints: names.length });
    if (!this.stateCount) {
      this.p.empty("No /sensors/joint_states in this log.");
      return;
    }
    this.p.filled();
    this.picker = el("select", { class: "joint-picker" });
    for (const n of names) this.picker.append(el("option", { value: n, text: n }));
    this.chartBox = el("div", { class: "chart" });
    this.stats = el("div", { class: "stats" });
    this.p.body.replaceChildren(el("label", { text: "joint " }, this.picker), this.stats, this.chartBox);
    this.picker.addEventListener("change", () => this.pick(this.picker.value));
    this.pick(names[0]);
  }

  pick(joint) {
    this.joint = joint;
    const m = this.measured.get(joint);
    this.xs = m.ts;
    this.commanded = valuesAt(this.commands.get(joint) ?? [], m.ts);
    let n = 0, sq = 0, maxAbs = 0;
    for (let i = 0; i < m.ts.length; ++i) {
      if (this.commanded[i] == null) continue;
      const err = m.position[i] - this.commanded[i];
      ++n;
      sq += err * err;
      maxAbs = Math.max(maxAbs, Math.abs(err));
    }
    const rms = n ? Math.sqrt(sq / n) : NaN;
    this.stats.textContent = `${m.ts.length} samples, ${n} with a command; RMS error ${fmt(rms, 4)} rad, max ${fmt(n ? maxAbs : NaN, 4)} rad`;
    this.p.counts({ joint, samples: m.ts.length, commandedSamples: n });
    this.chartBox.replaceChildren();
    this.chart = new TimeChart(this.chartBox, {
      yLabel: `${joint} (rad)`,
      series: [{ label: "measured" }, { label: "commanded", dash: [5, 3] }],
      data: [m.ts, m.position, this.commanded],
      onPick: this.setCursor,
    });
    if (this.t != null) this.update(this.t);
  }

  update(t) {
    if (!this.chart) return;
    this.t = t;
    this.chart.setCursor(t);
    const m = this.measured.get(this.joint);
    const i = Math.max(0, lastAtOrBefore(m.ts, t));
    const c = this.commanded[i];
    this.p.read(`${this.joint} at ${fmt(m.ts[i], 3)} s: measured ${fmt(m.position[i], 4)} rad, commanded ${fmt(c, 4)} rad, error ${c == null ? "–" : fmt(m.position[i] - c, 4)} rad, velocity ${fmt(m.velocity[i], 3)} rad/s`);
  }
}
