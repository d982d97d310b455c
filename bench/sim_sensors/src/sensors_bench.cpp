// felis_bench_sensors: render time of the simulated exteroceptive sensors on one core.
//
//   felis_bench_sensors [--frames N] [--seed S] [--threads T] [--cpu C|--no-pin] [--worlds a,b,...]
//
// Prints JSON lines: a run record (host, kernel, cpus, cpu model, build type, seed, pinning),
// then per world (flat, slope, rough, obstacle, planning, ladder) the fused ToF frame
// (4 x 224 x 171 rays, noise and dropouts on) and one LRF scan (683 rays): p50/p99/max/mean ms
// over N frames with the robot walking forward 1 cm per frame, wall clock and the thread's CPU
// time (the latter excludes waiting for the core on a shared machine); then the scene costs: the first
// build of each ground, and the update when a sudden obstacle appears. Acceptance (issue #3):
// fused ToF frame <= 10 ms on one core, goal <= 3 ms.
#include <sched.h>
#include <time.h>
#include <sys/utsname.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "felis/sim/lrf.h"
#include "felis/sim/ray_scene.h"
#include "felis/sim/tof.h"
#include "felis/sim/worlds.h"

#ifndef FELIS_BUILD_TYPE
#define FELIS_BUILD_TYPE "unknown"
#endif

namespace {

using namespace felis::sim;
using Clock = std::chrono::steady_clock;

constexpr double kPi = 3.14159265358979323846;
constexpr double kStandHeight = 0.41;  // m, torso centre above the ground (felis_cat.yaml "stand")

struct Options {
  int frames = 300;
  std::uint64_t seed = 1;
  int threads = 1;
  int cpu = -2;  // -2: the CPU we start on; -1: no pinning
  std::vector<std::string> worlds = {"flat", "slope", "rough", "obstacle", "planning", "ladder"};
};

struct Stats {
  double p50 = 0, p99 = 0, max = 0, mean = 0;
};

Stats summarize(std::vector<double> ms) {
  Stats s;
  if (ms.empty()) return s;
  std::sort(ms.begin(), ms.end());
  const auto at = [&](double q) { return ms[std::min(ms.size() - 1, static_cast<std::size_t>(q * (ms.size() - 1) + 0.5))]; };
  s.p50 = at(0.5);
  s.p99 = at(0.99);
  s.max = ms.back();
  double sum = 0;
  for (double v : ms) sum += v;
  s.mean = sum / static_cast<double>(ms.size());
  return s;
}

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// CPU time of the calling thread, ms: on a shared machine it excludes time the thread waited
// for the core (wall-clock figures include it).
double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto c = line.find(':');
      return c == std::string::npos ? "" : line.substr(c + 2);
    }
  }
  return "";
}

std::string quote(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

// The benchmark worlds. "obstacle": flat ground with the five cuboids of Th. 3.3.6 in view.
World make_world(const std::string& name, std::uint64_t seed) {
  if (name == "flat") return flat_world();
  if (name == "slope") return slope_world(20 * kPi / 180);
  if (name == "rough") {
    RoughTerrainParams p;
    p.seed = seed;
    p.amplitude = 0.05;
    return rough_world(p);
  }
  if (name == "obstacle") {
    World w = flat_world();
    const auto& cat = sudden_obstacle_catalogue();
    for (std::size_t i = 0; i < cat.size(); ++i) {
      w.boxes.push_back(sudden_obstacle(w.ground, cat[i].name, 1.0 + 0.45 * i, (i % 2 ? 0.3 : -0.3), kPi / 2));
    }
    return w;
  }
  if (name == "planning") return planning_world();
  if (name == "ladder") return ladder_world();
  throw std::invalid_argument("unknown world '" + name + "' (flat, slope, rough, obstacle, planning, ladder)");
}

// The robot standing at (x, y) on the world's surface, level with it (heading +x).
Eigen::Isometry3d base_pose(const World& w, double x, double y) {
  const Eigen::Vector3d n = w.ground.normal(x, y);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), n).toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, w.ground.height(x, y)) + kStandHeight * n;
  return t;
}

int run(const Options& o) {
  if (o.cpu != -1) {
    const int cpu = o.cpu == -2 ? sched_getcpu() : o.cpu;
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    if (sched_setaffinity(0, sizeof(set), &set) != 0) {
      std::cerr << "felis_bench_sensors: cannot pin to CPU " << cpu << "\n";
      return 1;
    }
  }
  utsname u{};
  uname(&u);
  std::cout << "{\"bench\":\"sim_sensors\",\"record\":\"run\",\"host\":" << quote(u.nodename)
            << ",\"kernel\":" << quote(u.release) << ",\"cpus\":" << std::thread::hardware_concurrency()
            << ",\"cpu_model\":" << quote(cpu_model()) << ",\"build_type\":" << quote(FELIS_BUILD_TYPE)
            << ",\"seed\":" << o.seed << ",\"frames\":" << o.frames << ",\"tof_threads\":" << o.threads
            << ",\"pinned_cpu\":" << (o.cpu == -1 ? -1 : (o.cpu == -2 ? sched_getcpu() : o.cpu))
            << ",\"embree\":\"3\"}" << std::endl;

  QuadTofParams tp;
  tp.seed = o.seed;
  tp.threads = o.threads;
  const QuadTofModel tof(tp);
  QuadTofWorkspace tws(tof);
  std::vector<float> cloud(3 * static_cast<std::size_t>(tof.point_count()));
  LrfParams lp;
  lp.seed = o.seed;
  const LrfModel lrf(lp, default_lrf_mounts()[0]);
  LrfWorkspace lws(lrf);
  std::vector<float> ranges(static_cast<std::size_t>(lrf.steps()));

  for (const std::string& name : o.worlds) {
    const World w = make_world(name, o.seed);
    RayScene scene;
    const auto tb = Clock::now();
    scene.update(w, 0.0);
    const double build_ms = ms_since(tb);
    std::vector<double> tof_ms, lrf_ms, tof_cpu_ms, lrf_cpu_ms;
    double valid = 0;
    for (int f = 0; f < o.frames; ++f) {
      TofInput in;
      in.base_in_world = base_pose(w, 0.01 * (f % 100), 0.0);
      in.frame = static_cast<std::uint64_t>(f);
      const auto t0 = Clock::now();
      const double c0 = thread_cpu_ms();
      tof.render(scene, in, tws, cloud.data());
      tof_cpu_ms.push_back(thread_cpu_ms() - c0);
      tof_ms.push_back(ms_since(t0));
      std::size_t v = 0;
      for (std::size_t i = 0; i < cloud.size(); i += 3) v += !std::isnan(cloud[i]);
      valid += static_cast<double>(v);
      LrfInput li;
      li.base_in_world = in.base_in_world;
      li.tilt = 0.3 * std::sin(0.1 * f);
      li.tilt_velocity = 1.0;
      li.scan = static_cast<std::uint64_t>(f);
      const auto t1 = Clock::now();
      const double c1 = thread_cpu_ms();
      lrf.scan(scene, li, lws, ranges.data());
      lrf_cpu_ms.push_back(thread_cpu_ms() - c1);
      lrf_ms.push_back(ms_since(t1));
    }
    const Stats ts = summarize(tof_ms), ls = summarize(lrf_ms);
    const Stats tc = summarize(tof_cpu_ms), lc = summarize(lrf_cpu_ms);
    std::ostringstream line;
    line.precision(4);
    line << std::fixed;
    line << "{\"bench\":\"sim_sensors\",\"sensor\":\"tof_fused\",\"world\":" << quote(name)
         << ",\"rays\":" << tof.point_count() << ",\"threads\":" << o.threads << ",\"frames\":" << o.frames
         << ",\"p50_ms\":" << ts.p50 << ",\"p99_ms\":" << ts.p99 << ",\"max_ms\":" << ts.max
         << ",\"mean_ms\":" << ts.mean << ",\"cpu_p50_ms\":" << tc.p50 << ",\"cpu_p99_ms\":" << tc.p99
         << ",\"cpu_max_ms\":" << tc.max << ",\"valid_points\":" << valid / o.frames
         << ",\"mrays_per_s\":" << tof.point_count() / (ts.mean * 1e3) << ",\"scene_triangles\":"
         << scene.stats().triangles << "}";
    std::cout << line.str() << std::endl;
    std::ostringstream l2;
    l2.precision(4);
    l2 << std::fixed;
    l2 << "{\"bench\":\"sim_sensors\",\"sensor\":\"lrf_scan\",\"world\":" << quote(name)
       << ",\"rays\":" << lrf.steps() << ",\"frames\":" << o.frames << ",\"p50_ms\":" << ls.p50
       << ",\"p99_ms\":" << ls.p99 << ",\"max_ms\":" << ls.max << ",\"mean_ms\":" << ls.mean
       << ",\"cpu_p50_ms\":" << lc.p50 << ",\"cpu_p99_ms\":" << lc.p99 << ",\"cpu_max_ms\":" << lc.max << "}";
    std::cout << l2.str() << std::endl;
    std::ostringstream l3;
    l3.precision(4);
    l3 << std::fixed;
    l3 << "{\"bench\":\"sim_sensors\",\"operation\":\"scene_build\",\"world\":" << quote(name)
       << ",\"ms\":" << build_ms << ",\"triangles\":" << scene.stats().triangles << "}";
    std::cout << l3.str() << std::endl;
  }

  // A sudden obstacle appearing on rough ground: the update toggles one box geometry and
  // recommits the top level; the ground's BVH is kept.
  {
    RoughTerrainParams p;
    p.seed = o.seed;
    p.amplitude = 0.05;
    World w = rough_world(p);
    w.boxes.push_back(sudden_obstacle(w.ground, "cuboid_300x200x40", 1.5, 0.0, kPi / 2, 1.0));
    RayScene scene;
    scene.update(w, 0.0);
    std::vector<double> ms;
    for (int k = 0; k < 20; ++k) {
      const auto t0 = Clock::now();
      scene.update(w, (k % 2) ? 0.0 : 2.0);  // appears, disappears, ...
      ms.push_back(ms_since(t0));
    }
    std::vector<double> unchanged;
    for (int k = 0; k < 20; ++k) {
      const auto t0 = Clock::now();
      scene.update(w, 2.0 + k);
      unchanged.push_back(ms_since(t0));
    }
    const Stats s = summarize(ms), su = summarize(unchanged);
    std::ostringstream l;
    l.precision(4);
    l << std::fixed;
    l << "{\"bench\":\"sim_sensors\",\"operation\":\"scene_update\",\"world\":\"rough\",\"event\":\"box_appears\""
      << ",\"p50_ms\":" << s.p50 << ",\"max_ms\":" << s.max << ",\"unchanged_p50_ms\":" << su.p50 << "}";
    std::cout << l.str() << std::endl;
  }
  return 0;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  const auto usage = [] {
    std::cerr << "usage: felis_bench_sensors [--frames N] [--seed S] [--threads 1-4] [--cpu C | --no-pin] "
                 "[--worlds flat,slope,rough,obstacle,planning,ladder]\n";
    return 2;
  };
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      const auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
        return argv[++i];
      };
      if (a == "--frames") o.frames = std::stoi(value());
      else if (a == "--seed") o.seed = std::stoull(value());
      else if (a == "--threads") o.threads = std::stoi(value());
      else if (a == "--cpu") o.cpu = std::stoi(value());
      else if (a == "--no-pin") o.cpu = -1;
      else if (a == "--worlds") o.worlds = split(value());
      else if (a == "--help" || a == "-h") {
        usage();
        return 0;
      } else {
        std::cerr << "felis_bench_sensors: unknown argument '" << a << "'\n";
        return usage();
      }
    }
    if (o.frames < 1) throw std::invalid_argument("--frames must be >= 1");
    if (o.threads < 1 || o.threads > 4) throw std::invalid_argument("--threads must be in [1, 4]");
    for (const auto& w : o.worlds) make_world(w, o.seed);
  } catch (const std::exception& e) {
    std::cerr << "felis_bench_sensors: " << e.what() << "\n";
    return usage();
  }
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::cerr << "felis_bench_sensors: " << e.what() << "\n";
    return 1;
  }
}
