// The attention benchmark: felis' micro-scope perception (DD-GNG, segmentation, affordance) with
// the attention loop closed, plain GNG-U (the same code, attention off) and the PCL pipeline
// (pcl_pipeline.h) on the same synthetic quad ToF frames. See attention_bench.h.
#include "felis/bench/attention_bench.h"

#include <sys/utsname.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "felis/attention/perception.h"
#include "felis/attention/rungs.h"
#include "pcl_pipeline.h"
#include "synthetic_scene.h"

#ifndef FELIS_BUILD_TYPE
#define FELIS_BUILD_TYPE "unknown"
#endif

namespace felis::bench {
namespace {

using namespace felis::attention;
using Clock = std::chrono::steady_clock;
using Frame = ipc::PointCloudFrame;

constexpr float kDeg = 3.14159265f / 180;
constexpr int kLabels = 6;
constexpr std::int64_t kPeriodNs = 22'222'222;  // 45 fps

std::string num(double x) {
  if (!std::isfinite(x)) return "null";
  std::ostringstream o;
  o << x;
  return o.str();
}

struct Stats {
  double min = 0, p50 = 0, p90 = 0, p99 = 0, max = 0, mean = 0;
};

Stats summarize(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) { return v[std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5))]; };
  s.min = v.front();
  s.p50 = at(0.5);
  s.p90 = at(0.9);
  s.p99 = at(0.99);
  s.max = v.back();
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  return s;
}

std::string json(const Stats& s) {
  return "{\"min\":" + num(s.min) + ",\"p50\":" + num(s.p50) + ",\"p90\":" + num(s.p90) + ",\"p99\":" + num(s.p99) + ",\"max\":" + num(s.max) +
         ",\"mean\":" + num(s.mean) + "}";
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "";
}

double ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

// CPU time of the calling thread, ms: on a shared machine it excludes time spent waiting for the
// core (wall-clock figures include it).
double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

// Per-stage samples, in the order the stages run.
struct StageTimes {
  std::vector<std::string> names;
  std::vector<std::vector<double>> cpu, wall;
  std::vector<double> total_cpu, total_wall;
  explicit StageTimes(std::vector<std::string> n) : names(std::move(n)), cpu(names.size()), wall(names.size()) {}
  void add(const std::vector<double>& c, const std::vector<double>& w) {
    double tc = 0, tw = 0;
    for (std::size_t i = 0; i < names.size(); ++i) {
      cpu[i].push_back(c[i]);
      wall[i].push_back(w[i]);
      tc += c[i];
      tw += w[i];
    }
    total_cpu.push_back(tc);
    total_wall.push_back(tw);
  }
  std::string json_of(const std::vector<std::vector<double>>& v) const {
    std::string s = "{";
    for (std::size_t i = 0; i < names.size(); ++i) s += (i ? ",\"" : "\"") + names[i] + "\":" + json(summarize(v[i]));
    return s + "}";
  }
};

// Confusion of ground truth (rows) and labels (columns) over the evaluation points.
struct Confusion {
  long long m[kLabels][kLabels] = {};
  void add(Label truth, Label label) { ++m[static_cast<int>(truth)][static_cast<int>(label)]; }
  long long total() const {
    long long t = 0;
    for (const auto& row : m)
      for (long long x : row) t += x;
    return t;
  }
  double accuracy() const {
    long long c = 0;
    for (int i = 0; i < kLabels; ++i) c += m[i][i];
    const long long t = total();
    return t ? static_cast<double>(c) / static_cast<double>(t) : 0.0;
  }
  std::string json_recall() const {
    std::string s = "{";
    bool first = true;
    for (int t = 0; t < kLabels; ++t) {
      long long row = 0;
      for (long long x : m[t]) row += x;
      if (row == 0) continue;
      s += (first ? "\"" : ",\"") + std::string(label_name(static_cast<Label>(t))) + "\":" +
           num(static_cast<double>(m[t][t]) / static_cast<double>(row));
      first = false;
    }
    return s + "}";
  }
  std::string json_table() const {
    std::string s = "{";
    bool first_row = true;
    for (int t = 0; t < kLabels; ++t) {
      long long row = 0;
      for (long long x : m[t]) row += x;
      if (row == 0) continue;
      s += (first_row ? "\"" : ",\"") + std::string(label_name(static_cast<Label>(t))) + "\":{";
      first_row = false;
      bool first = true;
      for (int l = 0; l < kLabels; ++l) {
        if (m[t][l] == 0) continue;
        s += (first ? "\"" : ",\"") + std::string(label_name(static_cast<Label>(l))) + "\":" + std::to_string(m[t][l]);
        first = false;
      }
      s += "}";
    }
    return s + "}";
  }
};

// The scene and its frames, shared by every pipeline.
struct Bench {
  synthetic::Scene scene;
  Eigen::Vector3f box_center{1.1f, 0.0f, 0.075f}, box_size{0.30f, 0.20f, 0.15f};
  Eigen::Vector3f head{0.41f, 0.0f, 0.48f};
  float pitch = 20 * kDeg;
  Pathway pathway{0.4f, 2.4f, 0.35f};
  std::vector<std::unique_ptr<Frame>> frames;      // noise draws
  std::vector<std::vector<Label>> truth;           // per draw and point, kUnspecified: none
  std::vector<std::vector<std::uint32_t>> eval;    // per draw: the evaluation points
  Eigen::Vector3f sphere_c = Eigen::Vector3f::Zero();
  float sphere_r = 0.30f;  // the box's half-diagonal plus a margin
  double a_in = 0, a_out = 0, p_in = 0, p_out = 0;
  std::size_t finite_points = 0;

  const Frame& frame(int f) const { return *frames[static_cast<std::size_t>(f) % frames.size()]; }
  int variant(int f) const { return static_cast<int>(static_cast<std::size_t>(f) % frames.size()); }

  PerceptionParams perception_params(const AttentionBenchOptions& o, bool attention) const {
    PerceptionParams prm;
    prm.gng.max_nodes = o.max_nodes;
    prm.gng.seed = o.seed;
    prm.attention = attention;
    prm.segmentation.viewpoint = head;
    prm.affordance.viewpoint = head;
    prm.segmentation.pathway = pathway;
    prm.affordance.pathway = pathway;
    prm.affordance.neck.pivot = Eigen::Vector3f(0.30f, 0.0f, 0.49f);
    return prm;
  }
};

void build(const AttentionBenchOptions& o, Bench& b) {
  // A ground-aligned frame (z up, floor at 0); the head at 0.48 m, pitched down 20 deg.
  b.scene.floor(0.0f, 4.5f, -2.5f, 2.5f);
  b.scene.box(Eigen::Vector3f(b.box_center.x(), b.box_center.y(), 0.0f), b.box_size);
  b.scene.wall_y(0.9f, 0.3f, 4.0f, 1.0f);
  b.sphere_c = b.box_center;
  std::vector<int> quad_of_point;
  for (int f = 0; f < o.variants; ++f) {
    b.frames.push_back(std::make_unique<Frame>());
    synthetic::Noise noise;
    noise.sigma = 0.005f;
    noise.dropout = 0.02f;
    noise.seed = o.seed * 1000 + static_cast<std::uint64_t>(f);
    synthetic::render_tof(b.scene, b.head, b.pitch, noise, *b.frames.back(), &quad_of_point);
    std::vector<Label> truth(b.frames.back()->point_count(), Label::kUnspecified);
    std::vector<std::uint32_t> eval;
    int with_truth = 0;
    for (std::size_t i = 0; i < truth.size(); ++i) {
      if (quad_of_point[i] < 0) continue;
      truth[i] = b.scene.quads[static_cast<std::size_t>(quad_of_point[i])].label;
      if (with_truth++ % o.eval_stride == 0) eval.push_back(static_cast<std::uint32_t>(i));
    }
    b.truth.push_back(std::move(truth));
    b.eval.push_back(std::move(eval));
  }
  // Seen surface area inside and outside the sphere, from the rays' footprints (dropouts
  // included: they hide no surface), and the cloud's points there.
  std::vector<float> point_area;
  auto clean = std::make_unique<Frame>();
  synthetic::render_tof(b.scene, b.head, b.pitch, synthetic::Noise{0.0f, 0.0f, 1}, *clean, nullptr, &point_area);
  for (std::size_t i = 0; i < clean->point_count(); ++i) {
    const auto& p = clean->points[i];
    if (!std::isfinite(p.x)) continue;
    ((Eigen::Vector3f(p.x, p.y, p.z) - b.sphere_c).norm() <= b.sphere_r ? b.a_in : b.a_out) += point_area[i];
  }
  const Frame& f0 = *b.frames[0];
  for (std::size_t i = 0; i < f0.point_count(); ++i) {
    const auto& p = f0.points[i];
    if (!std::isfinite(p.x)) continue;
    ++b.finite_points;
    ((Eigen::Vector3f(p.x, p.y, p.z) - b.sphere_c).norm() <= b.sphere_r ? b.p_in : b.p_out) += 1;
  }
}

struct PipelineResult {
  Stats total_cpu;
  double accuracy = 0;
};

PipelineResult run_gng(const AttentionBenchOptions& o, const Bench& b, bool attention, std::ostream& out) {
  const PerceptionParams prm = b.perception_params(o, attention);
  PerceptionState st(prm);
  StageTimes times({"gng", "segmentation", "affordance"});
  Confusion confusion;
  double churn = 0;
  for (int f = 0; f < o.warmup + o.frames; ++f) {
    const Frame& frame = b.frame(f);
    const std::span<const ipc::PointXyz> cloud(frame.points, frame.point_count());
    AffordanceInput in;
    in.stamp_ns = f * kPeriodNs;
    in.dt = 1.0f / 45;
    in.neck_angle = st.affordance.neck_target;
    const int n = attention ? st.n_spheres : 0;
    const double u0 = thread_cpu_ms();
    const auto t0 = Clock::now();
    const auto gs = gng_step(prm.gng, st.gng, cloud, std::span<const AttentionSphere>(st.spheres.data(), n));
    const auto t1 = Clock::now();
    const double u1 = thread_cpu_ms();
    segment(prm.segmentation, st.gng, st.segmentation);
    const auto t2 = Clock::now();
    const double u2 = thread_cpu_ms();
    affordance_step(prm.affordance, st.gng, st.segmentation, st.affordance, in);
    st.n_spheres = attention_spheres(st.affordance, st.spheres);
    const auto t3 = Clock::now();
    const double u3 = thread_cpu_ms();
    if (f < o.warmup) continue;
    times.add({u1 - u0, u2 - u1, u3 - u2}, {ms(t0, t1), ms(t1, t2), ms(t2, t3)});
    churn += gs.inserted + gs.removed_utility + gs.removed_isolated;
    // A point takes the label of its nearest node.
    if (st.gng.node_count < 2) continue;
    const int v = b.variant(f);
    for (const std::uint32_t i : b.eval[static_cast<std::size_t>(v)]) {
      const auto& p = frame.points[i];
      const int s1 = nearest_nodes(st.gng, Eigen::Vector3f(p.x, p.y, p.z)).first;
      confusion.add(b.truth[static_cast<std::size_t>(v)][i], s1 >= 0 ? st.segmentation.node_label[s1] : Label::kUnknown);
    }
  }
  // Node density inside vs outside the box's sphere, per seen area and per cloud point; node
  // labels against the nearest surface's ground truth.
  int n_in = 0, n_out = 0, correct = 0, nodes = 0;
  Confusion node_confusion;
  const auto& seg = st.segmentation;
  for (int s = 0; s < static_cast<int>(st.gng.nodes.size()); ++s) {
    const auto& node = st.gng.nodes[s];
    if (!node.alive) continue;
    ++nodes;
    ((node.h - b.sphere_c).norm() <= b.sphere_r ? n_in : n_out)++;
    const Label truth = b.scene.quads[static_cast<std::size_t>(b.scene.nearest_quad(node.h))].label;
    correct += seg.node_label[s] == truth;
    node_confusion.add(truth, seg.node_label[s]);
  }
  const double ratio_area = (n_out > 0 && b.a_in > 0) ? (n_in / b.a_in) / (n_out / b.a_out) : 0;
  const double ratio_point = (n_out > 0 && b.p_in > 0) ? (n_in / b.p_in) / (n_out / b.p_out) : 0;
  const DetectedObject* box = nullptr;
  for (const auto& ob : seg.objects) {
    if ((ob.position - b.box_center).norm() < 0.2f && (!box || ob.nodes > box->nodes)) box = &ob;
  }
  out << "{\"record\":\"pipeline\",\"pipeline\":\"" << (attention ? "dd_gng" : "gng_u") << "\",\"frames\":" << o.frames
      << ",\"cpu_ms\":" << times.json_of(times.cpu) << ",\"total_cpu_ms\":" << json(summarize(times.total_cpu))
      << ",\"wall_ms\":" << times.json_of(times.wall) << ",\"total_wall_ms\":" << json(summarize(times.total_wall))
      << ",\"nodes\":" << nodes << ",\"edges\":" << st.gng.edge_count << ",\"facets\":" << seg.facets.size()
      << ",\"regions\":" << seg.regions.size() << ",\"churn_per_frame\":" << num(churn / o.frames)
      << ",\"label_accuracy\":" << num(confusion.accuracy()) << ",\"recall\":" << confusion.json_recall()
      << ",\"evaluated_points\":" << confusion.total() << ",\"confusion\":" << confusion.json_table()
      << ",\"node_label_accuracy\":" << num(nodes ? static_cast<double>(correct) / nodes : 0)
      << ",\"node_confusion\":" << node_confusion.json_table() << ",\"nodes_in_sphere\":" << n_in
      << ",\"density_ratio\":" << num(ratio_area) << ",\"density_ratio_per_point\":" << num(ratio_point)
      << ",\"attention_spheres\":" << st.affordance.attention.size() << ",\"obstacles\":" << st.affordance.obstacles.size();
  if (box) {
    out << ",\"box_position_error_m\":" << num((box->position - b.box_center).norm()) << ",\"box_size\":["
        << num(box->size.x()) << "," << num(box->size.y()) << "," << num(box->size.z()) << "],\"box_label\":\""
        << label_name(box->label) << "\"";
  } else {
    out << ",\"box_position_error_m\":null";
  }
  out << "}\n";
  return {summarize(times.total_cpu), confusion.accuracy()};
}

PipelineResult run_pcl(const AttentionBenchOptions& o, const Bench& b, PclNormals normals, std::ostream& out) {
  PclPipelineParams pp;
  pp.normals = normals;
  pp.rules = b.perception_params(o, true).segmentation;
  pp.head = b.head;
  pp.pitch = b.pitch;
  pp.threads = o.pcl_threads;
  pp.smoothness = o.pcl_smoothness_deg * kDeg;
  pp.curvature = o.pcl_curvature;
  pp.neighbours = o.pcl_neighbours;
  PclPipeline pipeline(pp);
  StageTimes times({"normals", "regions", "labels"});
  Confusion confusion;
  std::vector<Label> labels;
  PclFrameStats last;
  double regions = 0, unassigned = 0;
  // One untimed frame first (allocations, caches), then the GNG pipelines' timed frames.
  for (int f = o.warmup - 1; f < o.warmup + o.frames; ++f) {
    const int fi = std::max(f, 0);
    PclStageTimes t;
    last = pipeline.run(b.frame(fi), labels, t);
    if (f < o.warmup) continue;
    times.add({t.normals, t.regions, t.labels}, {t.normals_wall, t.regions_wall, t.labels_wall});
    regions += last.regions;
    unassigned += last.unassigned;
    const int v = b.variant(fi);
    for (const std::uint32_t i : b.eval[static_cast<std::size_t>(v)]) confusion.add(b.truth[static_cast<std::size_t>(v)][i], labels[i]);
  }
  const char* name = normals == PclNormals::kOmp ? "pcl_omp" : "pcl_integral";
  out << "{\"record\":\"pipeline\",\"pipeline\":\"" << name << "\",\"frames\":" << o.frames
      << ",\"normals\":\"" << (normals == PclNormals::kOmp ? "NormalEstimationOMP k-NN kd-tree" : "IntegralImageNormalEstimation covariance per sensor")
      << "\",\"threads\":" << (normals == PclNormals::kOmp ? o.pcl_threads : 1)
      << ",\"cpu_ms\":" << times.json_of(times.cpu) << ",\"total_cpu_ms\":" << json(summarize(times.total_cpu))
      << ",\"wall_ms\":" << times.json_of(times.wall) << ",\"total_wall_ms\":" << json(summarize(times.total_wall))
      << ",\"points\":" << last.points << ",\"regions_per_frame\":" << num(regions / o.frames)
      << ",\"unassigned_points_per_frame\":" << num(unassigned / o.frames) << ",\"objects\":" << last.objects
      << ",\"obstacles\":" << last.obstacles << ",\"label_accuracy\":" << num(confusion.accuracy())
      << ",\"recall\":" << confusion.json_recall() << ",\"evaluated_points\":" << confusion.total()
      << ",\"confusion\":" << confusion.json_table() << ",\"smoothness_rad\":" << num(pp.smoothness)
      << ",\"smooth_mode\":" << (pp.smooth_mode ? "true" : "false") << ",\"curvature\":" << num(pp.curvature) << ",\"neighbours\":" << pp.neighbours << "}\n";
  return {summarize(times.total_cpu), confusion.accuracy()};
}

// Sudden obstacle (Th. 3.3.6): the scene without the box until the graph has settled, then the
// box appears; frames until it is reported as an obstacle within 5 cm of its centre.
void run_sudden_obstacle(const AttentionBenchOptions& o, const Bench& b, std::ostream& out) {
  synthetic::Scene bare;
  bare.floor(0.0f, 4.5f, -2.5f, 2.5f);
  bare.wall_y(0.9f, 0.3f, 4.0f, 1.0f);
  auto before = std::make_unique<Frame>();
  synthetic::render_tof(bare, b.head, b.pitch, synthetic::Noise{0.005f, 0.02f, o.seed * 3000}, *before);
  PerceptionParams prm = b.perception_params(o, true);
  prm.affordance.neck = NeckParams{};
  PerceptionState st(prm);
  int f = 0;
  for (; f < o.warmup; ++f) {
    perception_step(prm, st, {before->points, before->point_count()}, AffordanceInput{f * kPeriodNs, 0.0f, 1.0f / 45});
  }
  const int appear = f;
  int latency = -1, first_report = -1;
  for (; f < appear + 90 && latency < 0; ++f) {
    const Frame& frame = b.frame(f);
    perception_step(prm, st, {frame.points, frame.point_count()}, AffordanceInput{f * kPeriodNs, 0.0f, 1.0f / 45});
    for (const auto& t : st.affordance.obstacles) {
      if (t.seen && first_report < 0) first_report = f - appear + 1;
      if (t.seen && (t.position - b.box_center).norm() < 0.05f) latency = f - appear + 1;
    }
  }
  out << "{\"record\":\"sudden_obstacle\",\"frames_to_first_report\":" << first_report
      << ",\"frames_to_report_within_5cm\":" << latency << ",\"seconds_at_45fps\":" << num(latency > 0 ? latency / 45.0 : -1.0)
      << "}\n";
}

// Rungs (Th. 5.4.3): the ladder of Th. 5.4.5 in front of the head, neck level, attention on it.
void run_rungs(const AttentionBenchOptions& o, const Bench& b, std::ostream& out) {
  synthetic::Scene lad;
  lad.floor(0.0f, 4.5f, -2.5f, 2.5f);
  const float heights[4] = {0.17f, 0.35f, 0.53f, 0.71f};
  for (float z : heights) lad.box(Eigen::Vector3f(1.1f, 0.0f, z - 0.0125f), Eigen::Vector3f(0.025f, 0.455f, 0.025f));
  std::vector<std::unique_ptr<Frame>> lf;
  for (int f = 0; f < o.variants; ++f) {
    lf.push_back(std::make_unique<Frame>());
    synthetic::render_tof(lad, b.head, 0.0f, synthetic::Noise{0.005f, 0.02f, o.seed * 2000 + static_cast<std::uint64_t>(f)},
                          *lf.back());
  }
  PerceptionParams prm;
  prm.gng.max_nodes = o.max_nodes;
  prm.gng.seed = o.seed;
  prm.segmentation.viewpoint = prm.affordance.viewpoint = b.head;
  const RungParams rp;
  PerceptionState st(prm);
  RungState rs(prm.gng, rp);
  const AttentionSphere sphere{Eigen::Vector3f(1.1f, 0.0f, 0.44f), 0.45f};
  std::vector<double> t_rung, c_rung;
  for (int f = 0; f < o.warmup + o.frames; ++f) {
    const Frame& frame = *lf[static_cast<std::size_t>(f) % lf.size()];
    gng_step(prm.gng, st.gng, std::span<const ipc::PointXyz>(frame.points, frame.point_count()), {&sphere, 1});
    segment(prm.segmentation, st.gng, st.segmentation);
    affordance_step(prm.affordance, st.gng, st.segmentation, st.affordance, AffordanceInput{f * kPeriodNs, 0.0f, 0.0f});
    const double u0 = thread_cpu_ms();
    const auto t0 = Clock::now();
    rung_step(rp, st.gng, st.affordance, rs);
    const auto t1 = Clock::now();
    const double u1 = thread_cpu_ms();
    if (f >= o.warmup) {
      t_rung.push_back(ms(t0, t1));
      c_rung.push_back(u1 - u0);
    }
  }
  out << "{\"record\":\"rungs\",\"scene\":\"ladder 4 rungs 455 mm, 180 mm apart, at 0.69 m\",\"rung_ms\":"
      << json(summarize(t_rung)) << ",\"rung_cpu_ms\":" << json(summarize(c_rung)) << ",\"detected\":[";
  bool first = true;
  for (const Rung& g : rs.rungs) {
    if (!g.detected) continue;
    const Eigen::Vector3f mid = 0.5f * (g.start + g.end);
    float err = 1e9f;
    for (float z : heights) err = std::min(err, (mid - Eigen::Vector3f(1.1f, 0.0f, z)).norm());
    out << (first ? "" : ",") << "{\"centre\":[" << num(mid.x()) << "," << num(mid.y()) << "," << num(mid.z()) << "]"
        << ",\"centre_error_m\":" << num(err) << ",\"length\":" << num(g.length()) << ",\"theta\":" << num(g.evaluation)
        << ",\"safe\":" << (g.safe ? "true" : "false") << "}";
    first = false;
  }
  out << "]}\n";
}

}  // namespace

std::string normalize_pipelines(std::vector<std::string>& pipelines) {
  const std::vector<std::string> known = {"dd_gng", "gng_u", "pcl_integral", "pcl_omp"};
  std::vector<std::string> out;
  for (const std::string& p : pipelines) {
    std::vector<std::string> names = p == "pcl" ? std::vector<std::string>{"pcl_integral", "pcl_omp"} : std::vector<std::string>{p};
    for (const std::string& n : names) {
      if (std::find(known.begin(), known.end(), n) == known.end()) {
        return "unknown pipeline '" + n + "' (dd_gng, gng_u, pcl_integral, pcl_omp, pcl)";
      }
      if (std::find(out.begin(), out.end(), n) == out.end()) out.push_back(n);
    }
  }
  if (out.empty()) return "no pipeline given";
  pipelines = out;
  return "";
}

int run_attention_bench(const AttentionBenchOptions& options, std::ostream& out, std::ostream& err) {
  AttentionBenchOptions o = options;
  if (const std::string problem = normalize_pipelines(o.pipelines); !problem.empty()) {
    err << "bench attention: " << problem << "\n";
    return 2;
  }
  if (o.frames < 1 || o.warmup < 0 || o.variants < 1 || o.max_nodes < 3 || o.eval_stride < 1 || o.pcl_threads < 1 ||
      !(o.pcl_smoothness_deg > 0 && o.pcl_smoothness_deg < 90) || !(o.pcl_curvature > 0) || o.pcl_neighbours < 3) {
    err << "bench attention: needs frames >= 1, warmup >= 0, variants >= 1, max_nodes >= 3, eval_stride >= 1, "
           "pcl_threads >= 1, pcl smoothness in (0, 90) deg, pcl curvature > 0, pcl neighbours >= 3\n";
    return 2;
  }
  Bench b;
  build(o, b);
  utsname u{};
  uname(&u);
  out << "{\"record\":\"run\",\"bench\":\"attention\",\"host\":\"" << u.nodename << "\",\"kernel\":\"" << u.release
      << "\",\"cpu\":\"" << cpu_model() << "\",\"build_type\":\"" << FELIS_BUILD_TYPE << "\",\"seed\":" << o.seed
      << ",\"frames\":" << o.frames << ",\"warmup\":" << o.warmup << ",\"variants\":" << o.variants << ",\"pipelines\":[";
  for (std::size_t i = 0; i < o.pipelines.size(); ++i) out << (i ? ",\"" : "\"") << o.pipelines[i] << "\"";
  out << "],\"scene\":\"floor, box 0.30 x 0.20 x 0.15 m at x 1.1 m in the pathway, wall at y 0.9 m\""
      << ",\"points_per_frame\":" << b.frames[0]->point_count() << ",\"finite_points\":" << b.finite_points
      << ",\"evaluation_points_per_frame\":" << b.eval[0].size() << ",\"seen_area_m2\":{\"in_sphere\":" << num(b.a_in)
      << ",\"outside\":" << num(b.a_out) << "},\"max_nodes\":" << o.max_nodes << "}\n";
  out.flush();

  std::map<std::string, PipelineResult> results;
  for (const std::string& p : o.pipelines) {
    if (p == "dd_gng" || p == "gng_u") {
      results[p] = run_gng(o, b, p == "dd_gng", out);
    } else {
      results[p] = run_pcl(o, b, p == "pcl_omp" ? PclNormals::kOmp : PclNormals::kIntegralImage, out);
    }
    out.flush();
  }
  if (results.count("dd_gng")) {
    const PipelineResult& dd = results["dd_gng"];
    out << "{\"record\":\"summary\",\"dd_gng_total_cpu_ms_p50\":" << num(dd.total_cpu.p50)
        << ",\"goal_total_ms\":1,\"meets_total_goal\":" << (dd.total_cpu.p50 <= 1.0 ? "true" : "false");
    for (const char* peer : {"pcl_integral", "pcl_omp", "gng_u"}) {
      if (!results.count(peer)) continue;
      const PipelineResult& r = results[peer];
      out << ",\"" << peer << "\":{\"total_cpu_ms_p50\":" << num(r.total_cpu.p50)
          << ",\"speedup_p50\":" << num(r.total_cpu.p50 / dd.total_cpu.p50)
          << ",\"speedup_mean\":" << num(r.total_cpu.mean / dd.total_cpu.mean)
          << ",\"accuracy_difference\":" << num(dd.accuracy - r.accuracy);
      if (std::string(peer) != "gng_u") out << ",\"meets_speedup_goal\":" << (r.total_cpu.p50 >= 10 * dd.total_cpu.p50 ? "true" : "false");
      out << "}";
    }
    out << "}\n";
  }
  if (o.sudden_obstacle) run_sudden_obstacle(o, b, out);
  if (o.rungs) run_rungs(o, b, out);
  return 0;
}

}  // namespace felis::bench
