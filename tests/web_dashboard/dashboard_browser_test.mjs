// The built dashboard in headless Chromium (Debian's /usr/bin/chromium through playwright-core),
// served by `felis dashboard <log> --serve --port 0`, on the fixture log of dashboard_fixture:
// every panel renders with the counts of the fixture's sidecar (the pose error with the values
// the fixture made the estimates with, the plan in effect and the earlier ones at each cursor),
// the time cursor (slider and a click on a plot) moves every panel, and a log without most
// topics makes panels say so.
// With --main-job <dashboard_fixture exe>: the same checks on a generated log of the main job's
// shape (150 s simulated on wall-clock log times, its topics, rates and sizes: ~830 MB), read
// through HTTP ranges, on simulated time; the log is deleted afterwards.
//   node dashboard_browser_test.mjs <web_dashboard dir> <felis exe> <fixture base> <artifact dir> [--main-job <fixture exe>]
// Prints one line per check and the screenshot paths; exit status 0 when every check passed.
import { spawn } from "node:child_process";
import { copyFile, mkdir, mkdtemp, readFile, rm, writeFile } from "node:fs/promises";
import { createRequire } from "node:module";
import http from "node:http";
import os from "node:os";
import path from "node:path";

const [dashDir, felis, fixtureBase, artifacts, mode, fixtureExe] = process.argv.slice(2);
const mainJob = mode === "--main-job";
if (!artifacts) {
  console.error("usage: dashboard_browser_test.mjs <web_dashboard dir> <felis exe> <fixture base> <artifact dir>");
  process.exit(2);
}
const { chromium } = createRequire(path.resolve(dashDir, "package.json"))("playwright-core");

let failures = 0;
function check(name, ok, detail = "") {
  console.log(`${ok ? "PASS" : "FAIL"} ${name}${detail ? ` (${detail})` : ""}`);
  if (!ok) ++failures;
}
const eq = (name, got, want) => check(name, String(got) === String(want), `got ${got}, want ${want}`);
const near = (name, got, want, tol) => check(name, Math.abs(Number(got) - want) <= tol, `got ${got}, want ${want} +- ${tol}`);

// felis dashboard <log> --serve --port 0; resolves with the URL it prints.
function serve(log) {
  const child = spawn(felis, ["dashboard", log, "--serve", "--port", "0"], { stdio: ["ignore", "pipe", "pipe"] });
  let out = "";
  const url = new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`felis dashboard printed no URL within 20 s:\n${out}`)), 20000);
    const onData = (d) => {
      out += d;
      const m = out.match(/^open (http:\/\/127\.0\.0\.1:\d+\/\S+)$/m);
      if (m) {
        clearTimeout(timer);
        resolve(m[1]);
      }
    };
    child.stdout.on("data", onData);
    child.stderr.on("data", onData);
    child.on("exit", (code) => reject(new Error(`felis dashboard exited with ${code}:\n${out}`)));
  });
  return { child, url };
}

const work = await mkdtemp(path.join(os.tmpdir(), "felis_dashboard_test_"));
// The main-job log is made here (it is too large to keep in the build tree).
const fixture = mainJob ? path.join(work, "main", "run") : fixtureBase;
if (mainJob) {
  const t0 = Date.now();
  const gen = spawn(fixtureExe, ["--main-job", fixture], { stdio: ["ignore", "inherit", "inherit"] });
  const code = await new Promise((resolve) => gen.on("exit", resolve));
  if (code !== 0) throw new Error(`dashboard_fixture --main-job exited with ${code}`);
  console.log(`main-job log written in ${((Date.now() - t0) / 1000).toFixed(1)} s`);
}
const expected = JSON.parse(await readFile(`${fixture}.json`, "utf8"));
await mkdir(artifacts, { recursive: true });
const profile = path.join(work, "chromium-profile");
const context = await chromium.launchPersistentContext(profile, {
  executablePath: process.env.FELIS_CHROMIUM ?? "/usr/bin/chromium",
  headless: true,
  viewport: { width: 1400, height: 3000 },  // the whole page: no scrolling under the sticky header
  args: [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--enable-unsafe-swiftshader",
  ],
});
const servers = [];
async function run() {
  // Nothing but the loopback server may be asked for.
  const foreign = [];
  await context.route("**/*", (route) => {
    const u = new URL(route.request().url());
    if (u.hostname === "127.0.0.1" || u.protocol === "file:" || u.protocol === "data:") return route.continue();
    foreign.push(route.request().url());
    return route.abort();
  });

  const runDir = path.join(work, "run");
  await mkdir(runDir);
  // A space in the fixture's name: the log reference is URL-encoded.
  const log = mainJob ? `${fixture}.mcap` : path.join(runDir, "fixture run.mcap");
  if (!mainJob) await copyFile(`${fixture}.mcap`, log);
  const server = serve(log);
  servers.push(server.child);
  const url = await server.url;
  console.log(`dashboard at ${url}`);

  // The server is read-only and stays inside the log's directory.
  const raw = (method, rawPath) =>
    new Promise((resolve, reject) => {
      const u = new URL(url);
      const req = http.request({ host: "127.0.0.1", port: u.port, method, path: rawPath }, (res) => {
        res.resume();
        resolve(res.statusCode);
      });
      req.on("error", reject);
      req.end();
    });
  eq("server: the log is served", await raw("HEAD", `/${encodeURIComponent(path.basename(log))}`), 200);
  eq("server: nothing above the log's directory", await raw("GET", "/../../../../etc/passwd"), 404);
  eq("server: no encoded way up either", await raw("GET", "/%2e%2e/%2e%2e/%2e%2e/etc/passwd"), 404);
  eq("server: no writes", await raw("PUT", "/dashboard/index.html"), 405);

  const page = await context.newPage();
  const errors = [];
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("console", (m) => m.type() === "error" && errors.push(m.text()));
  const t0 = Date.now();
  await page.goto(url);
  await page.waitForFunction(() => ["ready", "error"].includes(document.body.dataset.state), null, { timeout: mainJob ? 400000 : 60000 });
  eq("page loads the log it was made for", await page.evaluate(() => document.body.dataset.state), "ready");
  console.log(`read in ${((Date.now() - t0) / 1000).toFixed(1)} s: ${await page.$eval("#log-name", (e) => e.textContent)}`);
  if (mainJob) {
    eq("main job: on simulated time", await page.evaluate(() => document.body.dataset.timebase), "sim");
    eq("main job: the time line is the simulated length", Number(await page.$eval("#cursor", (e) => e.max)).toFixed(2), expected.seconds.toFixed(2));
    check("main job: read by HTTP ranges", /range\)/.test(await page.$eval("#log-name", (e) => e.textContent)));
    const heap = await page.evaluate(() => performance.memory?.usedJSHeapSize ?? 0);
    check("main job: the JS heap stays small (the log is not held decoded)", heap < 400e6, `${(heap / 1e6).toFixed(0)} MB`);
  }

  const data = (sel) => page.$eval(sel, (e) => ({ ...e.dataset }));
  const panels = ["summary", "map", "pose", "provision", "gait", "cpg", "joints", "imu", "topology", "health"];
  for (const p of panels) eq(`panel ${p} has data`, (await data(`#panel-${p}`)).empty, "false");

  const topics = expected.topics;
  const summary = await data("#panel-summary");
  eq("summary: one scenario result", summary.count, 1);
  eq("summary: criteria", summary.criteria, expected.scenario.criteria);
  eq("summary: result", summary.result, expected.scenario.success ? "success" : "failure");
  const summaryText = await page.$eval("#panel-summary .body", (e) => e.textContent);
  check("summary: distance shown", summaryText.includes(`${expected.scenario.distance_m.toFixed(2)} m`), summaryText.slice(0, 120));

  const map = await data("#panel-map");
  eq("map: ground-truth poses", map.count, topics["/sim/ground_truth"]);
  eq("map: localized poses", map.poses, topics["/meso/localization/pose"]);
  eq("map: goals", map.goals, topics["/macro/planner/goal"]);
  eq("map: planned paths", map.paths, topics["/macro/planner/path"]);
  const noPaths = expected.paths.filter((p) => p.poses === 0).length;
  check("map: the fixture has a plan without a path", noPaths > 0 && expected.paths.some((p) => p.status === "PLANNER_STATUS_NO_SOLUTION" && p.poses === 0));
  eq("map: plans without a path", map.noPaths, noPaths);
  const legend = await page.$eval("#panel-map .legend", (e) => e.textContent);
  for (const item of ["ground truth", "localized pose", "path in effect", `earlier paths (${expected.paths.length - 1} replans)`, "goal", `no path (${noPaths} of ${expected.paths.length} plans)`]) {
    check(`map: legend says "${item}"`, legend.includes(item), legend);
  }
  // The estimate's trajectory in its legend colour (#ff7f0e), beside the ground truth's (#1f77b4).
  const inkOf = (sel, [r, g, b]) =>
    page.$eval(sel, (c, [r, g, b]) => {
      const px = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
      let n = 0;
      for (let i = 0; i < px.length; i += 4) if (Math.abs(px[i] - r) < 30 && Math.abs(px[i + 1] - g) < 30 && Math.abs(px[i + 2] - b) < 30) ++n;
      return n;
    }, [r, g, b]);
  const orange = await inkOf("#panel-map canvas", [0xff, 0x7f, 0x0e]);
  const blue = await inkOf("#panel-map canvas", [0x1f, 0x77, 0xb4]);
  check("map: the localized pose trajectory is drawn", orange > 40, `${orange} orange pixels`);
  check("map: the ground-truth trajectory is drawn", blue > 40, `${blue} blue pixels`);

  // The pose error against the ground truth is what the fixture made the estimates with (each
  // against the ground-truth sample nearest in stamp).
  const pose = await data("#panel-pose");
  eq("pose: estimates", pose.count, topics["/meso/localization/pose"]);
  eq("pose: every estimate matched to a ground-truth sample", pose.matched, expected.pose.estimates);
  near("pose: mean x-y error", pose.xyMean, expected.pose.xy_mean, 1e-9);
  near("pose: max x-y error", pose.xyMax, expected.pose.xy_max, 1e-9);
  near("pose: last x-y error", pose.xyLast, expected.pose.xy_last, 1e-9);
  near("pose: max |yaw error| (deg)", pose.yawAbsMax, expected.pose.yaw_abs_max, 1e-6);
  near("pose: mean |yaw error| (deg)", pose.yawAbsMean, expected.pose.yaw_abs_mean, 1e-6);
  eq("pose: one chart", await page.$$eval("#panel-pose .uplot", (c) => c.length), 1);
  eq("pose: x-y and yaw error series", await page.$$eval("#panel-pose .u-legend .u-series", (s) => s.slice(1).map((e) => e.querySelector(".u-label").textContent).join("|")), "x-y error (m)|yaw error (°)");

  const provision = await data("#panel-provision");
  eq("provision: provisions", provision.count, topics["/meso/behavior/walking_provision"]);
  eq("provision: provisions with S_STIM > 0", provision.walking, expected.provision.walking);
  near("provision: max sagittal speed", provision.sagittalMax, expected.provision.sagittal_max, 1e-12);
  near("provision: max |turning rate|", provision.turningAbsMax, expected.provision.turning_abs_max, 1e-12);
  eq("provision: gait hints", provision.hints, expected.provision.hints);
  eq(
    "provision: speed and S_STIM charts with their series",
    await page.$$eval("#panel-provision .uplot", (charts) => charts.map((c) => [...c.querySelectorAll(".u-legend .u-series")].slice(1).map((e) => e.querySelector(".u-label").textContent).join("|")).join(" / ")),
    "sagittal (m/s)|coronal (m/s)|turning rate (rad/s) / S_STIM|gait hint",
  );

  const gait = await data("#panel-gait");
  eq("gait: contact source", gait.source, expected.gait_source);
  eq("gait: stance bars", await page.$$eval("#panel-gait rect.stance", (r) => r.length), expected.stances);
  eq("gait: footfall bars", await page.$$eval('#panel-gait rect.stance[data-footfall="true"]', (r) => r.length), expected.footfalls);
  for (const [leg, c] of Object.entries(expected.legs)) {
    eq(`gait: footfalls of ${leg}`, await page.$$eval(`#panel-gait rect.stance[data-leg="${leg}"][data-footfall="true"]`, (r) => r.length), c.footfalls);
  }
  eq("gait: gait labels", await page.$$eval("#panel-gait rect.gait-label", (r) => r.length), expected.gait_labels);

  const cpg = await data("#panel-cpg");
  eq("cpg: locomotion states", cpg.count, topics["/micro/locomotion/state"]);
  eq("cpg: legs", cpg.legs, 4);
  eq("cpg: PF neurons of the picked leg", cpg.pf, 4);
  check("cpg: muscles of the picked leg", Number(cpg.muscles) >= 4, `got ${cpg.muscles}`);
  eq("cpg: three charts", await page.$$eval("#panel-cpg .uplot", (c) => c.length), 3);

  const joints = await data("#panel-joints");
  eq("joints: joint states", joints.count, topics["/sensors/joint_states"]);
  eq("joints: commands", joints.commands, topics["/actuators/joint_commands"]);
  eq("joints: joints listed", joints.joints, expected.joints);
  eq("joints: picked joint tracked against its command at every sample", joints.commandedSamples, topics["/sensors/joint_states"]);
  await page.selectOption("#panel-joints select", "neck_pitch").catch(() => page.selectOption("#panel-joints select", { index: expected.joints - 1 }));
  const neck = await data("#panel-joints");
  eq("joints: a joint nobody commands has no command samples", neck.commandedSamples, 0);
  await page.selectOption("#panel-joints select", "lf_knee");
  eq("joints: lf_knee picked", (await data("#panel-joints")).joint, "lf_knee");

  eq("imu: samples", (await data("#panel-imu")).count, topics["/sensors/imu"]);

  const topo = await data("#panel-topology");
  eq("topology: frames", topo.count, topics["/micro/attention/topology"]);
  eq("topology: WebGL canvas", topo.webgl, "true");
  const inked = await page.$eval("#panel-topology canvas", (c) => {
    const probe = document.createElement("canvas");
    probe.width = c.width;
    probe.height = c.height;
    const ctx = probe.getContext("2d");
    ctx.drawImage(c, 0, 0);
    const px = ctx.getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < px.length; i += 4) if (px[i] < 200 || px[i + 1] < 200 || px[i + 2] < 200) ++n;
    return n;
  });
  check("topology: the 3D view draws the graph", inked > 200, `${inked} non-white pixels`);

  const health = await data("#panel-health");
  eq("health: services", health.nodes, Object.keys(expected.services).length);
  eq("health: heartbeats", health.count, topics["/system/heartbeat"]);
  eq("health: events", health.events, topics["/system/events"]);
  for (const [node, s] of Object.entries(expected.services)) {
    const row = await data(`#panel-health tr[data-node="${node}"]`);
    eq(`health: ${node} heartbeats`, row.beats, s.beats);
    eq(`health: ${node} restarts`, row.restarts, s.restarts);
  }

  // The time cursor: every panel's readout changes, the topology frame follows it.
  const readouts = () => page.$$eval(".panel .readout", (r) => Object.fromEntries(r.map((e) => [e.closest(".panel").id, e.textContent])));
  const setCursor = (t) => page.$eval("#cursor", (e, v) => {
    e.value = String(v);
    e.dispatchEvent(new Event("input"));
  }, t);
  // The frame at the cursor is read back from the log: wait until it is drawn.
  const topologyAt = async (t) => {
    await setCursor(t);
    await page.waitForFunction(() => {
      const d = document.getElementById("panel-topology").dataset;
      return d.frame !== undefined && d.frame === d.shown;
    }, null, { timeout: 30000 });
    return data("#panel-topology");
  };
  const frameAt = (t) => {
    let i = 0;
    expected.topology.stamps_ns.forEach((ns, k) => (ns <= t * 1e9 ? (i = k) : 0));
    return i;
  };
  // The plan in effect at t (the last at or before it, else the first), the earlier ones with a
  // path drawn behind it, and the pose error at the last estimate at or before t.
  const mapAt = async (t) => {
    let k = 0;
    expected.paths.forEach((p, i) => (p.t <= t ? (k = i) : 0));
    const want = { plan: k, planPosesAt: expected.paths[k].poses, earlier: expected.paths.slice(0, k).filter((p) => p.poses >= 2).length, noPath: expected.paths[k].poses === 0 };
    const got = await data("#panel-map");
    for (const [key, v] of Object.entries(want)) eq(`cursor ${t} s: map ${key}`, got[key], v);
    const text = await page.$eval("#panel-map .readout", (e) => e.textContent);
    check(`cursor ${t} s: map readout ${want.noPath ? "says there is no path" : "gives the plan's poses"}`, want.noPath ? /no path \(NO_SOLUTION\)/.test(text) : text.includes(`${want.planPosesAt} poses`), text);
    let i = -1;
    expected.pose.t.forEach((te, n) => (te <= t ? (i = n) : 0));
    const poseText = await page.$eval("#panel-pose .readout", (e) => e.textContent);
    if (i >= 0) check(`cursor ${t} s: pose error at the cursor`, poseText.includes(`error ${expected.pose.xy[i].toFixed(3)} m, yaw ${expected.pose.yaw_deg[i].toFixed(2)}°`), poseText);
  };
  const topo1 = await topologyAt(1.03);
  const before = await readouts();
  eq("cursor: body[data-cursor] follows the slider", Number((await page.evaluate(() => document.body.dataset.cursor))).toFixed(2), "1.03");
  eq("cursor: topology frame at 1.03 s", topo1.frame, frameAt(1.03));
  eq("cursor: topology nodes at 1.03 s", topo1.nodes, expected.topology.nodes[frameAt(1.03)]);
  eq("cursor: topology edges at 1.03 s", topo1.edges, expected.topology.edges[frameAt(1.03)]);
  await mapAt(1.03);
  await page.screenshot({ path: path.join(artifacts, "dashboard_cursor_1s.png"), fullPage: false });
  const topo3 = await topologyAt(3.21);
  await mapAt(3.21);
  const after = await readouts();
  for (const p of panels) check(`cursor: ${p} readout changes`, before[`panel-${p}`] && before[`panel-${p}`] !== after[`panel-${p}`], `${before[`panel-${p}`]?.slice(0, 60)} -> ${after[`panel-${p}`]?.slice(0, 60)}`);
  eq("cursor: topology nodes at 3.21 s", topo3.nodes, expected.topology.nodes[frameAt(3.21)]);
  eq("cursor: attention spheres at 3.21 s", topo3.spheres, expected.topology.spheres[frameAt(3.21)]);
  if (mainJob) {
    const late = expected.seconds * 0.7 + 0.013;
    const topoLate = await topologyAt(late);
    eq(`cursor: topology frame at ${late.toFixed(3)} s`, topoLate.frame, frameAt(late));
    eq(`cursor: topology nodes at ${late.toFixed(3)} s`, topoLate.nodes, expected.topology.nodes[frameAt(late)]);
    await mapAt(late);
    await page.screenshot({ path: path.join(artifacts, "dashboard_main_job_late.png"), fullPage: false });
  }

  // A click on a plot moves the cursor there.
  const box = await page.$eval("#panel-imu .u-over", (e) => {
    const r = e.getBoundingClientRect();
    return { w: r.width, h: r.height };
  });
  await page.click("#panel-imu .u-over", { position: { x: box.w * 0.25, y: box.h / 2 } });
  const clicked = Number(await page.evaluate(() => document.body.dataset.cursor));
  check("cursor: clicking the IMU plot a quarter in puts the cursor near a quarter of the log", Math.abs(clicked - expected.seconds * 0.25) < Math.max(0.2, expected.seconds / 200), `cursor ${clicked} s`);
  check("cursor: the click moved the other panels", (await readouts())["panel-joints"] !== after["panel-joints"]);

  const shot = path.join(artifacts, mainJob ? "dashboard_main_job.png" : "dashboard.png");
  if (!mainJob) {
    await topologyAt(3.6);
    await mapAt(3.6);
    await page.screenshot({ path: path.join(artifacts, "dashboard_cursor_3.6s.png"), fullPage: false });
  }
  await topologyAt(mainJob ? 40.5 : 2.5);
  await mapAt(mainJob ? 40.5 : 2.5);
  await page.screenshot({ path: shot, fullPage: false });
  console.log(`screenshot: ${shot}`);
  check("no page errors", errors.length === 0, errors.slice(0, 3).join(" | "));
  check("no request left the loopback interface", foreign.length === 0, foreign.slice(0, 3).join(" "));
  if (mainJob) return;

  // A log with most topics missing: those panels say so instead of drawing nothing.
  if (expected.sparse) {
    const sparseLog = path.join(runDir, "sparse.mcap");
    await copyFile(`${expected.sparse}.mcap`, sparseLog);
    const sparse = await context.newPage();
    await sparse.goto(`${url.replace(/\?.*$/, "")}?log=../sparse.mcap`);
    await sparse.waitForFunction(() => ["ready", "error"].includes(document.body.dataset.state), null, { timeout: 60000 });
    eq("sparse log: loads", await sparse.evaluate(() => document.body.dataset.state), "ready");
    for (const p of panels) {
      const present = expected.sparse_panels.includes(p);
      const d = await sparse.$eval(`#panel-${p}`, (e) => ({ empty: e.dataset.empty, text: e.querySelector(".nodata")?.textContent ?? "" }));
      if (present) eq(`sparse log: ${p} has data`, d.empty, "false");
      else check(`sparse log: ${p} says it has no data`, d.empty === "true" && /^No /.test(d.text), d.text);
    }
    check("sparse log: the pose panel says there is no ground truth to compare with", /^No \/sim\/ground_truth to compare/.test(await sparse.$eval("#panel-pose .nodata", (e) => e.textContent)));
    const sparseMap = await sparse.$eval("#panel-map", (e) => ({ ...e.dataset, legend: e.querySelector(".legend")?.textContent }));
    check("sparse log: the map draws the localized pose alone", sparseMap.count === "0" && Number(sparseMap.poses) > 0 && sparseMap.legend === "localized pose", JSON.stringify(sparseMap));
    await sparse.screenshot({ path: path.join(artifacts, "dashboard_sparse.png"), fullPage: false });
  }
  // A log cut short (a crashed recorder): streamed up to the cut, with a note.
  const whole = await readFile(`${fixture}.mcap`);
  await writeFile(path.join(runDir, "cut.mcap"), whole.subarray(0, Math.floor(whole.length * 0.6)));
  const cut = await context.newPage();
  await cut.goto(`${url.replace(/\?.*$/, "")}?log=../cut.mcap`);
  await cut.waitForFunction(() => ["ready", "error"].includes(document.body.dataset.state), null, { timeout: 60000 });
  eq("cut log: loads", await cut.evaluate(() => document.body.dataset.state), "ready");
  check("cut log: says it was not indexed", /not indexed/.test(await cut.$eval("#status", (e) => e.textContent)));
  const cutPoses = Number(await cut.$eval("#panel-map", (e) => e.dataset.count));
  check("cut log: part of the poses", cutPoses > 0.3 * topics["/sim/ground_truth"] && cutPoses < topics["/sim/ground_truth"], `${cutPoses} poses`);
  await cut.close();

  // The site from a file:// URL: no server, the file picker opens the log.
  const local = await context.newPage();
  await local.goto(`file://${path.join(runDir, "dashboard", "index.html")}`);
  await local.setInputFiles("#file", `${fixture}.mcap`);
  await local.waitForFunction(() => ["ready", "error"].includes(document.body.dataset.state), null, { timeout: 60000 });
  eq("file:// page: the file picker opens the log", await local.evaluate(() => document.body.dataset.state), "ready");
  eq("file:// page: gait bars", await local.$$eval("#panel-gait rect.stance", (r) => r.length), expected.stances);

  // A server without byte ranges (python3 -m http.server): the page downloads the log whole.
  const plain = http.createServer(async (req, res) => {
    const file = path.join(runDir, decodeURIComponent(new URL(req.url, "http://127.0.0.1").pathname));
    const body = await readFile(file.endsWith("/") ? path.join(file, "index.html") : file).catch(() => null);
    if (!body) return res.writeHead(404).end();
    res.writeHead(200, { "Content-Type": file.endsWith(".js") ? "text/javascript" : file.endsWith(".css") ? "text/css" : "text/html" }).end(body);
  });
  await new Promise((resolve) => plain.listen(0, "127.0.0.1", resolve));
  const downloaded = await context.newPage();
  await downloaded.goto(`http://127.0.0.1:${plain.address().port}/dashboard/index.html`);
  await downloaded.waitForFunction(() => ["ready", "error"].includes(document.body.dataset.state), null, { timeout: 60000 });
  eq("no-range server: loads", await downloaded.evaluate(() => document.body.dataset.state), "ready");
  check("no-range server: the log was downloaded whole", /download\)/.test(await downloaded.$eval("#log-name", (e) => e.textContent)));
  eq("no-range server: gait bars", await downloaded.$$eval("#panel-gait rect.stance", (r) => r.length), expected.stances);
  plain.close();
  check("no request left the loopback interface", foreign.length === 0, foreign.slice(0, 3).join(" "));
}
try {
  await run();
} catch (e) {
  check("test ran to the end", false, e.stack ?? String(e));
} finally {
  await context.close().catch(() => {});
  for (const s of servers) s.kill("SIGTERM");
  await rm(work, { recursive: true, force: true });
}
console.log(failures ? `${failures} checks failed` : "all checks passed");
process.exit(failures ? 1 : 0);
