// The walking provision the behaviour gives locomotion (/meso/behavior/walking_provision):
// sagittal and coronal speed (m/s) with the turning rate (rad/s) on a second axis, and the speed
// stimulus S_STIM with the gait hint. A provision holds until the next one: drawn as steps.
import uPlot from "uplot";
import { lastAtOrBefore, num } from "../analysis.js";
import { Panel, TimeChart, el, fmt } from "../ui.js";

// felis.v1.GaitHint in enum order; the plot's levels.
export const GAIT_HINTS = ["GAIT_HINT_UNSPECIFIED", "GAIT_HINT_STAND", "GAIT_HINT_WALK", "GAIT_HINT_AMBLE", "GAIT_HINT_PACE", "GAIT_HINT_SYMMETRICAL_WALK", "GAIT_HINT_TROT"];
const hintName = (code) => (GAIT_HINTS[code] ?? String(code)).replace("GAIT_HINT_", "").toLowerCase().replaceAll("_", " ");

export class ProvisionPanel {
  constructor(container, log, setCursor) {
    this.p = new Panel(container, "provision", "Walking provision", ["/meso/behavior/walking_provision"]);
    this.setCursor = setCursor;
    this.ts = [];
    this.sagittal = [];
    this.coronal = [];
    this.turning = [];
    this.stimulus = [];
    this.hint = [];
    this.handlers = {
      "/meso/behavior/walking_provision": (e) => {
        const m = e.msg;
        this.ts.push(e.t);
        this.sagittal.push(num(m.sagittal_speed));
        this.coronal.push(num(m.coronal_speed));
        this.turning.push(num(m.turning_rate));
        this.stimulus.push(num(m.speed_stimulus));
        const code = GAIT_HINTS.indexOf(m.gait_hint);
        this.hint.push(code >= 0 ? code : num(m.gait_hint));
      },
    };
  }

  build() {
    const n = this.ts.length;
    this.p.counts({ count: n });
    if (!n) {
      this.p.empty("No /meso/behavior/walking_provision in this log (behaviour not running or not recorded).");
      return;
    }
    this.p.filled();
    const perHint = new Map();
    for (const h of this.hint) perHint.set(h, (perHint.get(h) ?? 0) + 1);
    const levels = [...perHint.keys()].sort((a, b) => a - b);
    let sagittalMax = -Infinity, turningAbsMax = 0, walking = 0;
    for (let i = 0; i < n; ++i) {
      sagittalMax = Math.max(sagittalMax, this.sagittal[i]);
      turningAbsMax = Math.max(turningAbsMax, Math.abs(this.turning[i]));
      if (this.stimulus[i] > 0) ++walking;
    }
    this.p.counts({ sagittalMax, turningAbsMax, walking, hints: levels.map((h) => `${GAIT_HINTS[h] ?? h}:${perHint.get(h)}`).join(" ") });
    const stats = el("div", {
      class: "stats",
      text: `${n} provisions, ${walking} with S_STIM > 0; max sagittal ${fmt(sagittalMax, 3)} m/s, max |turning| ${fmt(turningAbsMax, 3)} rad/s; gait hints: ` + levels.map((h) => `${hintName(h)} ${perHint.get(h)}`).join(", "),
    });
    const speeds = el("div", { class: "chart" });
    const stim = el("div", { class: "chart" });
    this.p.body.replaceChildren(stats, speeds, stim);
    const steps = uPlot.paths.stepped({ align: 1 });
    this.speeds = new TimeChart(speeds, {
      yLabel: "m/s",
      height: 170,
      series: [
        { label: "sagittal (m/s)", paths: steps },
        { label: "coronal (m/s)", paths: steps },
        { label: "turning rate (rad/s)", scale: "r", paths: steps },
      ],
      right: { label: "rad/s" },
      data: [this.ts, this.sagittal, this.coronal, this.turning],
      onPick: this.setCursor,
    });
    this.stim = new TimeChart(stim, {
      yLabel: "S_STIM",
      height: 150,
      series: [
        { label: "S_STIM", paths: steps },
        { label: "gait hint", scale: "r", paths: steps, value: (u, v) => (v == null ? "–" : hintName(v)) },
      ],
      right: { label: "gait hint", size: 85, range: [levels[0] - 0.5, levels[levels.length - 1] + 0.5], splits: () => levels, values: (u, splits) => splits.map(hintName) },
      data: [this.ts, this.stimulus, this.hint],
      onPick: this.setCursor,
    });
  }

  update(t) {
    if (!this.speeds) return;
    this.speeds.setCursor(t);
    this.stim.setCursor(t);
    const i = Math.max(0, lastAtOrBefore(this.ts, t));
    this.p.read(
      `at ${fmt(this.ts[i], 3)} s: sagittal ${fmt(this.sagittal[i], 3)} m/s, coronal ${fmt(this.coronal[i], 3)} m/s, ` +
        `turning ${fmt(this.turning[i], 3)} rad/s, S_STIM ${fmt(this.stimulus[i], 2)}, gait hint ${hintName(this.hint[i])}`,
    );
  }
}
