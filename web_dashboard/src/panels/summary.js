// Scenario summary from /sim/scenario_result (result, criteria, distance, falls, duration), with
// the ground-truth distance walked up to the cursor.
import { lastAtOrBefore, num } from "../analysis.js";
import { Panel, el, fmt } from "../ui.js";

const metric = (r, key) => r.metrics.find((m) => m.key === key)?.value;

export class SummaryPanel {
  constructor(container, log) {
    this.p = new Panel(container, "summary", "Scenario", ["/sim/scenario_result", "/sim/ground_truth"]);
    this.results = 0;
    this.result = null;
    // x-y path of the base as columns, with the distance walked up to each pose.
    this.ts = [];
    this.xs = [];
    this.ys = [];
    this.walked = [];
    this.handlers = {
      "/sim/scenario_result": (e) => {
        ++this.results;
        this.result = e.msg;
      },
      "/sim/ground_truth": (e) => {
        const p = e.msg.base?.pose?.position;
        const x = num(p?.x), y = num(p?.y), k = this.xs.length;
        this.walked.push(k ? this.walked[k - 1] + Math.hypot(x - this.xs[k - 1], y - this.ys[k - 1]) : 0);
        this.ts.push(e.t);
        this.xs.push(x);
        this.ys.push(y);
      },
    };
  }

  build() {
    const r = this.result;
    this.p.counts({ count: this.results, criteria: r ? r.criteria.length : 0 });
    if (!r) {
      this.p.empty("No /sim/scenario_result in this log (not a scenario run, or it ended early).");
      return;
    }
    this.p.filled();
    const noFall = r.criteria.find((c) => c.name === "no_fall");
    const falls = metric(r, "falls") ?? (noFall ? String(noFall.value) : "–");
    const distance = metric(r, "distance_m");
    this.p.root.dataset.result = r.success ? "success" : "failure";
    const facts = el(
      "dl",
      { class: "facts" },
      el("dt", { text: "scenario" }), el("dd", { text: `${r.scenario} (seed ${r.seed})` }),
      el("dt", { text: "result" }), el("dd", { class: r.success ? "ok" : "bad", text: r.success ? "SUCCESS" : "FAILURE" }),
      el("dt", { text: "distance" }), el("dd", { text: distance != null ? `${fmt(num(distance), 2)} m` : "–" }),
      el("dt", { text: "falls" }), el("dd", { text: String(falls) }),
      el("dt", { text: "duration" }), el("dd", { text: `${fmt(num(r.sim_duration_ns) / 1e9, 2)} s simulated, ${fmt(num(r.wall_duration_ns) / 1e9, 2)} s wall` }),
    );
    const table = el("table", { class: "criteria" }, el("tr", {}, ...["criterion", "", "value", "threshold", "unit"].map((h) => el("th", { text: h }))));
    for (const c of r.criteria) {
      table.append(el("tr", { class: c.passed ? "ok" : "bad" }, el("td", { text: c.name }), el("td", { text: c.passed ? "✔" : "✘" }), el("td", { text: fmt(num(c.value), 3) }), el("td", { text: fmt(num(c.threshold), 3) }), el("td", { text: c.unit })));
    }
    this.p.body.replaceChildren(facts, table);
  }

  update(t, log) {
    if (!this.result) return;
    const i = lastAtOrBefore(this.ts, t);
    const here = this.ts.length ? Math.max(0, i) : -1;
    this.p.read(`t = ${fmt(t, 3)} s of ${fmt(log.durationS, 3)} s` + (here >= 0 ? `; walked ${fmt(i >= 0 ? this.walked[i] : 0, 3)} m, at (${fmt(this.xs[here], 2)}, ${fmt(this.ys[here], 2)}) m` : ""));
  }
}
