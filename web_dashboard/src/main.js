// felis dashboard: loads a recorded MCAP (?log=<url> or the file picker) and shows its panels
// with one time cursor (slider, or a click on any plot). State for tests and scripts:
// body[data-state] idle|loading|ready|error, body[data-cursor] (s on the time line),
// body[data-timebase] sim|log, and each panel's data-* counts (README.md).
//
// Each panel says which topics it reads (`handlers`: decoded; `stampOnly`: only the stamps, the
// message is read back at the cursor); the log is read once for all of them (src/log.js), then
// each panel builds its view from what it kept.
import { blobSource, openLog, urlSource } from "./log.js";
import { CpgPanel } from "./panels/cpg.js";
import { GaitPanel } from "./panels/gait.js";
import { HealthPanel } from "./panels/health.js";
import { ImuPanel } from "./panels/imu.js";
import { JointsPanel } from "./panels/joints.js";
import { MapPanel } from "./panels/map.js";
import { PosePanel } from "./panels/pose.js";
import { ProvisionPanel } from "./panels/provision.js";
import { SummaryPanel } from "./panels/summary.js";
import { TopologyPanel } from "./panels/topology.js";
import { fmt, timeAxis } from "./ui.js";
import "./style.css";

const PANELS = [SummaryPanel, MapPanel, PosePanel, ProvisionPanel, GaitPanel, CpgPanel, JointsPanel, ImuPanel, TopologyPanel, HealthPanel];
const slider = document.getElementById("cursor");
const cursorLabel = document.getElementById("cursor-label");
const status = document.getElementById("status");
let current = null;

function setState(state, text = "") {
  document.body.dataset.state = state;
  status.textContent = text;
  status.className = state;
}

// Several panels may read one topic: one handler per topic calls them all.
function merged(panels, key) {
  const out = {};
  for (const p of panels) {
    for (const [topic, fn] of Object.entries(p[key] ?? {})) {
      const prev = out[topic];
      out[topic] = prev ? (e) => (prev(e), fn(e)) : fn;
    }
  }
  return out;
}

async function show(log, name) {
  const container = document.getElementById("panels");
  container.replaceChildren();
  current = null;
  slider.disabled = true;
  const setCursor = (t) => moveCursor(t);
  const panels = PANELS.map((P) => new P(container, log, setCursor));
  const t0 = performance.now();
  await log.scan(merged(panels, "handlers"), {
    stampOnly: merged(panels, "stampOnly"),
    onProgress: (pc) => (status.textContent = `reading ${name}: ${pc} % of ${(log.recordedS).toFixed(0)} s recorded …`),
  });
  console.debug(`scan of ${name}: ${(performance.now() - t0).toFixed(0)} ms`);
  timeAxis.label = log.simTime ? "simulated time (s)" : "log time (s)";
  timeAxis.range = [0, Math.max(log.durationS, 1e-3)];
  for (const p of panels) {
    const t1 = performance.now();
    p.build(log);
    console.debug(`${p.p.root.id}: ${(performance.now() - t1).toFixed(0)} ms`);
  }
  const base = log.simTime ? "simulated" : "recorded";
  document.body.dataset.timebase = log.simTime ? "sim" : "log";
  document.getElementById("log-name").textContent =
    `${decodeURIComponent(name)}: ${log.durationS.toFixed(2)} s ${base}` + (log.simTime ? ` (${log.recordedS.toFixed(1)} s wall)` : "") +
    `, ${log.messageCount} messages on ${log.topics.size} topics (${log.reader} read, ${log.source.kind})`;
  current = { log, panels };
  slider.max = String(log.durationS);
  slider.step = String(Math.max(log.durationS / 1e6, 1e-3));  // ms steps: a click lands where it is
  slider.disabled = false;
  moveCursor(0);
}

function moveCursor(t) {
  if (!current) return;
  const clamped = Math.min(Math.max(Number.isFinite(t) ? t : 0, 0), current.log.durationS);
  slider.value = String(clamped);
  cursorLabel.textContent = `t = ${fmt(clamped, 3)} s${current.log.simTime ? " sim" : ""}`;
  document.body.dataset.cursor = String(clamped);
  for (const p of current.panels) p.update(clamped, current.log);
}

async function open(sourcePromise, name) {
  setState("loading", `loading ${name} …`);
  try {
    const source = await sourcePromise;
    const log = await openLog(source);
    await show(log, name);
    setState("ready", log.problem ? `read with problems: ${log.problem}` : "");
  } catch (e) {
    console.error(e);
    setState("error", `cannot read ${name}: ${e.message ?? e}`);
  }
}

slider.addEventListener("input", () => moveCursor(Number(slider.value)));
document.getElementById("file").addEventListener("change", (ev) => {
  const file = ev.target.files?.[0];
  if (file) open(Promise.resolve(blobSource(file)), file.name);
});

// ?log= wins; `felis dashboard` writes the log it was made for into body[data-log].
// A file:// page cannot fetch (browsers refuse it): there the picker opens the log.
const logParam = new URLSearchParams(location.search).get("log") ?? document.body.dataset.log;
if (logParam && location.protocol === "file:") {
  setState("idle", `Open ${decodeURIComponent(logParam.split("/").pop())} with the picker above (a file:// page cannot load it by itself).`);
} else if (logParam) {
  open(urlSource(logParam), logParam);
} else {
  setState("idle", "Open a .mcap log with the picker above, or load index.html?log=<file.mcap>.");
}
