// The localized pose (/meso/localization/pose, frame map) against the ground truth
// (/sim/ground_truth base pose): x-y position error (m) and yaw error (deg) over time, each
// estimate compared with the ground-truth sample nearest to it in header stamp (analysis.js
// poseErrors). Both kept as columns.
import { POSE_MATCH_MAX_GAP_NS, lastAtOrBefore, num, poseErrors, summary, yaw } from "../analysis.js";
import { Panel, TimeChart, el, fmt } from "../ui.js";

const DEG = 180 / Math.PI;
const columns = () => ({ ts: [], ns: [], x: [], y: [], yaw: [] });

function push(c, e, stamp, pose) {
  c.ts.push(e.t);
  c.ns.push(Number(stamp ?? 0));
  c.x.push(num(pose?.position?.x));
  c.y.push(num(pose?.position?.y));
  c.yaw.push(yaw(pose?.orientation));
}

export class PosePanel {
  constructor(container, log, setCursor) {
    this.p = new Panel(container, "pose", "Pose estimate against ground truth", ["/meso/localization/pose", "/sim/ground_truth"]);
    this.setCursor = setCursor;
    this.truth = columns();
    this.estimate = columns();
    this.otherFrame = 0;
    this.handlers = {
      "/sim/ground_truth": (e) => push(this.truth, e, e.msg.header?.stamp_ns, e.msg.base?.pose),
      "/meso/localization/pose": (e) => {
        // The ground truth is in map: an estimate in another frame is not comparable with it.
        const frame = e.msg.header?.frame_id;
        if (frame && frame !== "map") ++this.otherFrame;
        else push(this.estimate, e, e.msg.header?.stamp_ns, e.msg.pose);
      },
    };
  }

  build() {
    const est = this.estimate;
    const n = est.ts.length;
    this.p.counts({ count: n, truth: this.truth.ts.length, otherFrame: this.otherFrame });
    if (!n) {
      this.p.empty(`No /meso/localization/pose in map in this log${this.otherFrame ? ` (${this.otherFrame} in another frame)` : ""}.`);
      return;
    }
    if (!this.truth.ts.length) {
      this.p.empty(`No /sim/ground_truth to compare the ${n} poses of /meso/localization/pose with.`);
      return;
    }
    const err = poseErrors(this.truth, est);
    this.xy = err.xy;
    this.yawDeg = err.yaw.map((v) => (v == null ? null : v * DEG));
    this.matchedTruth = err.truth;
    const xy = summary(err.xy);
    const yawAbs = summary(this.yawDeg.map((v) => (v == null ? null : Math.abs(v))));
    // Full precision: the browser test compares them with what the fixture implies.
    this.p.counts({ matched: err.matched, xyMean: xy.mean, xyMax: xy.max, xyLast: xy.last, yawAbsMax: yawAbs.max, yawAbsMean: yawAbs.mean });
    if (!err.matched) {
      this.p.empty(`No /sim/ground_truth sample within ${POSE_MATCH_MAX_GAP_NS / 1e6} ms of any of the ${n} poses of /meso/localization/pose.`);
      return;
    }
    this.p.filled();
    const stats = el("div", {
      class: "stats",
      text:
        `${err.matched} of ${n} estimates matched to the nearest ground truth; x-y error mean ${fmt(xy.mean, 3)} m, max ${fmt(xy.max, 3)} m, ` +
        `last ${fmt(xy.last, 3)} m; |yaw error| mean ${fmt(yawAbs.mean, 2)}°, max ${fmt(yawAbs.max, 2)}°`,
    });
    const box = el("div", { class: "chart" });
    this.p.body.replaceChildren(stats, box);
    this.chart = new TimeChart(box, {
      yLabel: "x-y (m)",
      height: 230,
      // A gap where no ground truth was near: nothing was compared there.
      series: [{ label: "x-y error (m)", spanGaps: false }, { label: "yaw error (°)", scale: "r", spanGaps: false }],
      right: { label: "yaw (°)" },
      data: [est.ts, this.xy, this.yawDeg],
      onPick: this.setCursor,
    });
  }

  update(t) {
    if (!this.chart) return;
    this.chart.setCursor(t);
    const est = this.estimate;
    const i = Math.max(0, lastAtOrBefore(est.ts, t));
    const j = this.matchedTruth[i];
    this.p.read(
      `estimate at ${fmt(est.ts[i], 3)} s: (${fmt(est.x[i], 3)}, ${fmt(est.y[i], 3)}) m, yaw ${fmt(est.yaw[i] * DEG, 1)}°` +
        (j == null
          ? "; no ground truth near it"
          : `; truth (${fmt(this.truth.x[j], 3)}, ${fmt(this.truth.y[j], 3)}) m, yaw ${fmt(this.truth.yaw[j] * DEG, 1)}°; error ${fmt(this.xy[i], 3)} m, yaw ${fmt(this.yawDeg[i], 2)}°`),
    );
  }
}
