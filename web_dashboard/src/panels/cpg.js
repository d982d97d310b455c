// CPG of /micro/locomotion/state: RG outputs y_i of the four legs, and for a chosen leg its PF
// neuron activations and muscle activations (Th. 3.2, 3.3.4, App. B). Kept as columns per leg
// (one number per state), not as messages: a main-job log has 30 000 states.
import { LEGS, lastAtOrBefore, num } from "../analysis.js";
import { LEG_COLORS, Panel, TimeChart, el, fmt } from "../ui.js";

export class CpgPanel {
  constructor(container, log, setCursor) {
    this.p = new Panel(container, "cpg", "CPG: RG / PF neurons, muscle activations", ["/micro/locomotion/state"]);
    this.setCursor = setCursor;
    this.xs = [];
    this.ticks = [];
    this.stim = [];
    this.legs = new Map();  // name -> {rg, firing, pf: [[]], muscles: Map(name -> [])}
    this.handlers = { "/micro/locomotion/state": (e) => this.add(e) };
  }

  add(e) {
    const k = this.xs.length;
    this.xs.push(e.t);
    this.ticks.push(e.msg.tick);
    this.stim.push(num(e.msg.speed_stimulus));
    for (const l of e.msg.legs) {
      let c = this.legs.get(l.name);
      if (!c) this.legs.set(l.name, (c = { rg: [], firing: [], pf: [], muscles: new Map() }));
      // Columns padded with NaN where a state lacks the leg, PF neuron or muscle.
      c.rg[k] = num(l.rg_output);
      c.firing[k] = l.firing;
      l.pf_activation.forEach((v, n) => ((c.pf[n] ??= [])[k] = num(v)));
      for (const m of l.muscles) {
        if (!c.muscles.has(m.name)) c.muscles.set(m.name, []);
        c.muscles.get(m.name)[k] = num(m.activation);
      }
    }
  }

  build() {
    const n = this.xs.length;
    const pad = (a) => Array.from({ length: n }, (_, i) => a[i] ?? NaN);
    for (const c of this.legs.values()) {
      c.rg = pad(c.rg);
      c.pf = c.pf.map(pad);
      for (const [m, a] of c.muscles) c.muscles.set(m, pad(a));
    }
    const legs = [...this.legs.keys()];
    this.p.counts({ count: n, legs: legs.length });
    if (!n) {
      this.p.empty("No /micro/locomotion/state in this log (locomotion not running or not recorded).");
      return;
    }
    this.p.filled();
    const picker = el("select", { class: "leg-picker" });
    for (const l of legs) picker.append(el("option", { value: l, text: l }));
    const rg = el("div", { class: "chart" });
    this.legBox = el("div", {});
    this.p.body.replaceChildren(rg, el("label", { text: "leg " }, picker), this.legBox);
    const legOrder = [...LEGS.filter((l) => this.legs.has(l)), ...legs.filter((l) => !LEGS.includes(l))];
    this.rg = new TimeChart(rg, {
      yLabel: "RG y_i",
      series: legOrder.map((l) => ({ label: `${l} y`, stroke: LEG_COLORS[l] })),
      data: [this.xs, ...legOrder.map((l) => this.legs.get(l).rg)],
      onPick: this.setCursor,
    });
    picker.addEventListener("change", () => this.pick(picker.value));
    this.pick(legs[0]);
  }

  pick(leg) {
    this.leg = leg;
    const c = this.legs.get(leg);
    const pfBox = el("div", { class: "chart" });
    const muscleBox = el("div", { class: "chart" });
    this.legBox.replaceChildren(pfBox, muscleBox);
    this.pf = new TimeChart(pfBox, {
      yLabel: `PF ${leg}`,
      series: c.pf.map((_, k) => ({ label: `PF${k + 1}` })),
      data: [this.xs, ...c.pf],
      onPick: this.setCursor,
    });
    const muscles = [...c.muscles.keys()];
    this.muscle = new TimeChart(muscleBox, {
      yLabel: `activation ${leg}`,
      series: muscles.map((m) => ({ label: m })),
      data: [this.xs, ...muscles.map((m) => c.muscles.get(m))],
      onPick: this.setCursor,
    });
    this.p.counts({ pf: c.pf.length, muscles: muscles.length });
    if (this.t != null) this.update(this.t);
  }

  update(t) {
    if (!this.rg) return;
    this.t = t;
    for (const c of [this.rg, this.pf, this.muscle]) c.setCursor(t);
    const i = Math.max(0, lastAtOrBefore(this.xs, t));
    const legs = [...this.legs].filter(([, c]) => !Number.isNaN(c.rg[i])).map(([name, c]) => `${name} y=${fmt(c.rg[i], 2)}${c.firing[i] ? " firing" : ""}`).join(", ");
    const mine = this.legs.get(this.leg);
    const acts = [...mine.muscles].filter(([, a]) => !Number.isNaN(a[i])).map(([m, a]) => `${m} ${fmt(a[i], 2)}`).join(" ");
    this.p.read(`tick ${this.ticks[i]}, S_STIM ${fmt(this.stim[i], 2)}: ${legs}; ${this.leg}: ${acts}`);
  }
}
