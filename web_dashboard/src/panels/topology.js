// The DD-GNG topology of /micro/attention/topology in 3D (three.js) at the cursor: nodes coloured
// by surface label, edges, attention spheres (C_a, R_a) as wire spheres. base_link axes: x
// forward (red), y left (green), z up (blue). Drag to orbit, wheel to zoom.
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { byTime, indexAt, num } from "../analysis.js";
import { Panel, el, fmt } from "../ui.js";

const LABELS = {
  SURFACE_LABEL_UNSPECIFIED: ["unspecified", 0x999999],
  SURFACE_LABEL_UNKNOWN: ["unknown", 0x555555],
  SURFACE_LABEL_SAFE_GROUND: ["safe ground", 0x2ca02c],
  SURFACE_LABEL_WALL: ["wall", 0x1f77b4],
  SURFACE_LABEL_OBSTACLE: ["obstacle", 0xd62728],
  SURFACE_LABEL_OBJECT: ["object", 0x9467bd],
  SURFACE_LABEL_RUNG: ["rung", 0xff7f0e],
};

export class TopologyPanel {
  constructor(container, log) {
    this.p = new Panel(container, "topology", "GNG topology (3D)", ["/micro/attention/topology"]);
    this.log = log;
    // Frames are large (a main-job frame is ~130 kB): only their times are kept, the frame at the
    // cursor is read back from the log (src/log.js messageAt).
    this.frames = [];
    this.stampOnly = { "/micro/attention/topology": (e) => this.frames.push({ t: e.t, ref: e.ref }) };
    this.cache = new Map();
  }

  build() {
    byTime(this.frames);
    this.p.counts({ count: this.frames.length });
    if (!this.frames.length) {
      this.p.empty("No /micro/attention/topology in this log (attention not running or not recorded).");
      return;
    }
    this.p.filled();
    const canvas = el("canvas", { class: "three", width: "560", height: "320" });
    this.legend = el("div", { class: "legend" });
    this.p.body.replaceChildren(canvas, this.legend);
    try {
      this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    } catch (e) {
      this.p.body.append(el("p", { class: "nodata", text: `WebGL unavailable (${e.message}); counts only.` }));
      this.p.root.dataset.webgl = "false";
    }
    if (!this.renderer) return;
    this.p.root.dataset.webgl = "true";
    this.renderer.setSize(560, 320, false);
    this.renderer.setClearColor(0xffffff);
    this.scene = new THREE.Scene();
    // z up, like base_link.
    this.camera = new THREE.PerspectiveCamera(50, 560 / 320, 0.01, 100);
    this.camera.up.set(0, 0, 1);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.addEventListener("change", () => this.render());
    this.scene.add(new THREE.AxesHelper(0.2));
    this.group = new THREE.Group();
    this.scene.add(this.group);
  }

  // The view is fitted to the first frame with nodes that is shown, then kept (orbit freely).
  fit(nodes) {
    const c = new THREE.Vector3(avg(nodes, "x"), avg(nodes, "y"), avg(nodes, "z"));
    let radius = 0.3, zMin = Infinity;
    for (const n of nodes) {
      const q = n.position;
      radius = Math.max(radius, Math.hypot(num(q.x) - c.x, num(q.y) - c.y, num(q.z) - c.z));
      zMin = Math.min(zMin, num(q.z));
    }
    this.camera.position.set(c.x - 1.3 * radius, c.y - 1.5 * radius, c.z + 1.1 * radius);
    this.controls.target.copy(c);
    this.controls.update();
    // A 0.1 m grid under the graph, in the x-y plane of base_link.
    const grid = new THREE.GridHelper(Math.ceil(4 * radius * 10) / 10, Math.ceil(4 * radius * 10), 0xcccccc, 0xeeeeee);
    grid.rotation.x = Math.PI / 2;
    grid.position.set(c.x, c.y, zMin - 0.01);
    this.scene.add(grid);
    this.fitted = true;
  }

  // The frame `index`, decoded; the last few are kept so that moving back and forth is quick.
  frame(index) {
    if (!this.cache.has(index)) {
      this.cache.set(index, this.log.messageAt("/micro/attention/topology", this.frames[index].ref));
      if (this.cache.size > 8) this.cache.delete(this.cache.keys().next().value);
    }
    return this.cache.get(index);
  }

  update(t) {
    if (!this.frames.length) return;
    const index = Math.max(0, indexAt(this.frames, t));
    if (index === this.wanted) return;
    this.wanted = index;
    // data-frame is the frame at the cursor; data-shown the one drawn (equal once it is read).
    this.p.counts({ frame: index });
    this.frame(index).then(
      (g) => this.wanted === index && this.show(index, g),
      (e) => this.wanted === index && this.p.read(`frame ${index + 1}: cannot read it (${e.message ?? e})`),
    );
  }

  show(index, g) {
    const f = this.frames[index];
    this.p.counts({ nodes: g.nodes.length, edges: g.edges.length, spheres: g.attention.length });
    const byLabel = {};
    for (const n of g.nodes) byLabel[n.label] = (byLabel[n.label] ?? 0) + 1;
    this.legend.replaceChildren(
      ...Object.entries(byLabel).map(([label, k]) => {
        const [name, color] = LABELS[label] ?? [label, 0x999999];
        return el("span", { class: "swatch", style: `--c:#${color.toString(16).padStart(6, "0")}`, text: `${name} ${k}` });
      }),
    );
    this.p.read(`frame ${index + 1}/${this.frames.length} at ${fmt(f.t, 3)} s: ${g.nodes.length} nodes, ${g.edges.length} edges, ${g.attention.length} attention spheres, ${g.iterations} learning steps`);
    if (this.renderer) this.draw(g);
    this.p.counts({ shown: index });
  }

  render() {
    this.renderer?.render(this.scene, this.camera);
  }

  draw(g) {
    if (!this.fitted && g.nodes.length) this.fit(g.nodes);
    for (const child of [...this.group.children]) {
      this.group.remove(child);
      child.geometry?.dispose();
      child.material?.dispose();
    }
    const positions = new Float32Array(g.nodes.length * 3);
    const colors = new Float32Array(g.nodes.length * 3);
    const color = new THREE.Color();
    g.nodes.forEach((n, i) => {
      positions.set([num(n.position.x), num(n.position.y), num(n.position.z)], 3 * i);
      color.setHex((LABELS[n.label] ?? [0, 0x999999])[1]);
      colors.set([color.r, color.g, color.b], 3 * i);
    });
    const nodes = new THREE.BufferGeometry();
    nodes.setAttribute("position", new THREE.BufferAttribute(positions, 3));
    nodes.setAttribute("color", new THREE.BufferAttribute(colors, 3));
    this.group.add(new THREE.Points(nodes, new THREE.PointsMaterial({ size: 6, sizeAttenuation: false, vertexColors: true })));
    const segments = new Float32Array(g.edges.length * 6);
    g.edges.forEach((e, i) => {
      const a = g.nodes[e.a]?.position, b = g.nodes[e.b]?.position;
      if (a && b) segments.set([num(a.x), num(a.y), num(a.z), num(b.x), num(b.y), num(b.z)], 6 * i);
    });
    const edges = new THREE.BufferGeometry();
    edges.setAttribute("position", new THREE.BufferAttribute(segments, 3));
    this.group.add(new THREE.LineSegments(edges, new THREE.LineBasicMaterial({ color: 0x888888 })));
    for (const s of g.attention) {
      const sphere = new THREE.Mesh(new THREE.SphereGeometry(Math.max(1e-3, num(s.radius)), 16, 12), new THREE.MeshBasicMaterial({ color: 0xff7f0e, wireframe: true, transparent: true, opacity: 0.6 }));
      sphere.position.set(num(s.center?.x), num(s.center?.y), num(s.center?.z));
      this.group.add(sphere);
    }
    this.render();
  }
}

function avg(points, k) {
  return points.length ? points.reduce((a, q) => a + num(q[k]), 0) / points.length : 0;
}
