// IMU tilt: roll and pitch (deg) of the /sensors/imu orientation.
import { lastAtOrBefore, tilt } from "../analysis.js";
import { Panel, TimeChart, fmt } from "../ui.js";

const DEG = 180 / Math.PI;

export class ImuPanel {
  constructor(container, log, setCursor) {
    this.p = new Panel(container, "imu", "IMU tilt", ["/sensors/imu"]);
    this.setCursor = setCursor;
    this.ts = [];
    this.roll = [];
    this.pitch = [];
    this.handlers = {
      "/sensors/imu": (e) => {
        const a = tilt(e.msg.orientation);
        if (!a) return;
        this.ts.push(e.t);
        this.roll.push(a.roll * DEG);
        this.pitch.push(a.pitch * DEG);
      },
    };
  }

  build() {
    this.p.counts({ count: this.ts.length });
    if (!this.ts.length) {
      this.p.empty("No /sensors/imu orientation in this log.");
      return;
    }
    this.p.filled();
    const box = document.createElement("div");
    this.p.body.replaceChildren(box);
    this.chart = new TimeChart(box, {
      yLabel: "deg",
      series: [{ label: "roll" }, { label: "pitch" }],
      data: [this.ts, this.roll, this.pitch],
      onPick: this.setCursor,
    });
  }

  update(t) {
    if (!this.chart) return;
    this.chart.setCursor(t);
    const i = Math.max(0, lastAtOrBefore(this.ts, t));
    this.p.read(`at ${fmt(this.ts[i], 4)} s: roll ${fmt(this.roll[i], 2)}°, pitch ${fmt(this.pitch[i], 2)}°`);
  }
}
