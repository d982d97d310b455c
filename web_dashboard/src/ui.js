// DOM helpers shared by the panels: the panel frame (title, topics, data counts, empty state,
// cursor readout) and uPlot time charts that draw the shared time cursor and set it on click.
import uPlot from "uplot";
import "uplot/dist/uPlot.min.css";

export const LEG_COLORS = { lf: "#1f77b4", rf: "#d62728", lh: "#2ca02c", rh: "#ff7f0e" };
export const PALETTE = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#7f7f7f", "#bcbd22"];

export function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "class") e.className = v;
    else if (k === "text") e.textContent = v;
    else e.setAttribute(k, v);
  }
  for (const c of children) if (c != null) e.append(c);
  return e;
}

export function fmt(v, digits = 3) {
  if (v == null || Number.isNaN(v)) return "–";
  return Number(v).toFixed(digits);
}

// A panel: <section class="panel" id="panel-<id>" data-empty data-count...> with a body and a
// readout line (what the panel shows at the cursor).
export class Panel {
  constructor(container, id, title, topics) {
    this.root = el("section", { class: "panel", id: `panel-${id}`, "data-empty": "true" });
    this.root.append(el("h2", { text: title }), el("div", { class: "topics", text: topics.join("  ") }));
    this.body = el("div", { class: "body" });
    this.readout = el("div", { class: "readout" });
    this.root.append(this.body, this.readout);
    container.append(this.root);
  }

  // Counts for tests and people: data-<key>="value" on the panel.
  counts(values) {
    for (const [k, v] of Object.entries(values)) this.root.dataset[k] = String(v);
  }

  empty(message) {
    this.root.dataset.empty = "true";
    this.body.replaceChildren(el("p", { class: "nodata", text: message }));
    this.readout.textContent = "";
  }

  filled() {
    this.root.dataset.empty = "false";
  }

  read(text) {
    this.readout.textContent = text;
  }
}

// The time axis every chart shares: its label (simulated or log time) and range, set by
// main.js once the log is read.
export const timeAxis = { label: "t (s)", range: null };

// A uPlot chart of series over time (s). `data` = [xs, ys...]. Clicking sets the shared cursor.
// `right` ({label, range, splits, values, size}) adds an axis on the right for the series with
// scale "r" (a second unit, or named levels such as a gait hint).
export class TimeChart {
  constructor(container, { series, data, yLabel, onPick, height = 200, right = null }) {
    this.cursor = null;
    const cursorLine = {
      hooks: {
        draw: [
          (u) => {
            if (this.cursor == null) return;
            const x = Math.round(u.valToPos(this.cursor, "x", true));
            const ctx = u.ctx;
            ctx.save();
            ctx.strokeStyle = "#000";
            ctx.lineWidth = 1.5 * devicePixelRatio;
            ctx.beginPath();
            ctx.moveTo(x, u.bbox.top);
            ctx.lineTo(x, u.bbox.top + u.bbox.height);
            ctx.stroke();
            ctx.restore();
          },
        ],
      },
    };
    const width = Math.max(300, container.clientWidth || 560);
    this.plot = new uPlot(
      {
        width,
        height,
        plugins: [cursorLine],
        cursor: { drag: { x: false, y: false } },
        scales: {
          x: { time: false, ...(timeAxis.range ? { range: timeAxis.range } : {}) },
          ...(right ? { r: right.range ? { range: right.range } : {} } : {}),
        },
        axes: [
          { label: timeAxis.label },
          { label: yLabel, size: 60 },
          ...(right ? [{ scale: "r", side: 1, label: right.label, size: right.size ?? 60, grid: { show: false }, ...(right.splits ? { splits: right.splits } : {}), ...(right.values ? { values: right.values } : {}) }] : []),
        ],
        series: [{ label: timeAxis.label, value: (u, v) => fmt(v, 3) }, ...series.map((s, i) => ({ stroke: PALETTE[i % PALETTE.length], width: 1.5, spanGaps: true, value: (u, v) => fmt(v, 3), ...s }))],
      },
      data,
      container,
    );
    this.plot.over.addEventListener("click", (ev) => onPick?.(this.plot.posToVal(ev.offsetX, "x")));
  }

  setCursor(t) {
    this.cursor = t;
    this.plot.redraw(false, false);
  }

  setData(data) {
    this.plot.setData(data);
  }
}
