#include "felis/bench/sim_bench.h"

#include <sys/utsname.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <thread>

#include "felis/robot/robot_description.h"
#include "felis/sim/scripted_motion.h"
#include "felis/sim/worlds.h"

#ifndef FELIS_BUILD_TYPE
#define FELIS_BUILD_TYPE "unknown"
#endif

namespace felis::bench {

namespace {

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

sim::World make_world(const std::string& name, const SimBenchOptions& o) {
  if (name == "flat") return sim::flat_world();
  if (name == "slope") return sim::slope_world(sim::kMaxSlope);
  if (name == "rough") {
    sim::RoughTerrainParams p;
    p.seed = o.seed;
    p.amplitude = o.rough_amplitude;
    return sim::rough_world(p);
  }
  throw std::invalid_argument("bench sim: unknown world '" + name + "' (flat, rough, slope)");
}

// An episode's trajectory, sampled every control period.
struct Trajectory {
  std::vector<Eigen::Vector3d> base;
  std::vector<std::vector<double>> joints;
  double wall = 0, cpu = 0, sim_time = 0;
  std::uint64_t evaluations = 0;
  bool diverged = false;
};

Trajectory episode(const robot::RobotDescription& robot, const sim::World& world,
                   const std::string& motion, const SimBenchCase& c, const SimBenchOptions& o) {
  sim::PlantParams params;
  params.integrator = c.integrator;
  params.step = c.step;
  if (c.integrator == sim::Integrator::kDormandPrince45) params.tolerance = c.tolerance;
  sim::Plant plant = sim::Plant::create(robot, world, params);
  std::vector<sim::JointCommand> cmd = plant.commands();
  const sim::TrotParams trot;
  const bool trotting = motion == "trot";
  if (!trotting && motion != "stand") {
    throw std::invalid_argument("bench sim: unknown motion '" + motion + "' (stand, trot)");
  }
  Trajectory t;
  const int n = static_cast<int>(std::lround(o.seconds / o.control_period));
  t.base.reserve(n);
  t.joints.reserve(n);
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = thread_cpu_seconds();
  for (int i = 0; i < n; ++i) {
    if (trotting) {
      sim::trot_targets(robot, trot, plant.time(), cmd);
      plant.set_commands(cmd);
    }
    if (plant.advance(o.control_period) != sim::StepStatus::kOk) {
      t.diverged = true;
      break;
    }
    const sim::PlantState& s = plant.state();  // the signals a sim HAL would publish
    t.base.push_back(s.base.position);
    std::vector<double> q(s.joints.size());
    for (std::size_t j = 0; j < q.size(); ++j) q[j] = s.joints[j].position;
    t.joints.push_back(std::move(q));
  }
  t.cpu = thread_cpu_seconds() - cpu0;
  t.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  t.sim_time = plant.time();
  t.evaluations = plant.stats().evaluations;
  return t;
}

struct Errors {
  double base_max = 0, base_final = 0, joint_max = 0;
};

Errors compare(const Trajectory& a, const Trajectory& ref) {
  Errors e;
  const std::size_t n = std::min(a.base.size(), ref.base.size());
  for (std::size_t k = 0; k < n; ++k) {
    e.base_max = std::max(e.base_max, (a.base[k] - ref.base[k]).norm());
    for (std::size_t j = 0; j < a.joints[k].size(); ++j) {
      e.joint_max = std::max(e.joint_max, std::abs(a.joints[k][j] - ref.joints[k][j]));
    }
  }
  if (n > 0) e.base_final = (a.base[n - 1] - ref.base[n - 1]).norm();
  if (a.base.size() != ref.base.size()) e.base_max = e.base_final = e.joint_max = NAN;
  return e;
}

std::string fields(const std::string& world, const std::string& motion, const SimBenchCase& c,
                   const Trajectory& t) {
  std::ostringstream s;
  s << "\"world\":\"" << world << "\",\"motion\":\"" << motion << "\",\"integrator\":\""
    << sim::to_string(c.integrator) << "\",\"step_s\":" << num(c.step);
  if (c.integrator == sim::Integrator::kDormandPrince45) s << ",\"tolerance\":" << num(c.tolerance);
  s << ",\"real_time_factor\":" << num(t.sim_time / t.wall)
    << ",\"cpu_real_time_factor\":" << num(t.sim_time / t.cpu) << ",\"sim_seconds\":" << num(t.sim_time)
    << ",\"wall_seconds\":" << num(t.wall) << ",\"cpu_seconds\":" << num(t.cpu)
    << ",\"evaluations\":" << t.evaluations << ",\"diverged\":" << (t.diverged ? "true" : "false");
  if (!t.base.empty()) s << ",\"distance_m\":" << num((t.base.back() - t.base.front()).head<2>().norm());
  return s.str();
}

}  // namespace

int run_sim_bench(const SimBenchOptions& o, std::ostream& out, std::ostream& err) {
  const robot::RobotDescription robot = robot::load_default_robot_description();
  utsname u{};
  uname(&u);
  const std::string host = u.nodename;
  out << "{\"bench\":\"sim\",\"record\":\"run\",\"host\":\"" << host << "\",\"kernel\":\"" << u.release
      << "\",\"cpus\":" << std::thread::hardware_concurrency() << ",\"build_type\":\"" << FELIS_BUILD_TYPE
      << "\",\"compiler\":\"" << __VERSION__ << "\",\"robot\":\"" << robot.name()
      << "\",\"dof\":" << 6 + robot.joints().size() << ",\"seed\":" << o.seed
      << ",\"rough_amplitude_m\":" << num(o.rough_amplitude) << ",\"sim_seconds\":" << num(o.seconds)
      << ",\"control_period_s\":" << num(o.control_period)
      << ",\"sensors\":\"plant raw signals (IMU, joint encoders, foot forces) read every control period; no ToF/LRF ray casting\"}"
      << std::endl;
  const std::string tail = ",\"host\":\"" + host + "\",\"build_type\":\"" FELIS_BUILD_TYPE "\"}";
  for (const std::string& wname : o.worlds) {
    sim::World world;
    try {
      world = make_world(wname, o);
    } catch (const std::exception& e) {
      err << e.what() << "\n";
      return 64;
    }
    for (const std::string& motion : o.motions) {
      Trajectory ref;
      const SimBenchCase ref_case{sim::Integrator::kDormandPrince45, 1e-3, o.reference_tolerance};
      const bool have_ref = o.reference_tolerance > 0;
      if (have_ref) {
        ref = episode(robot, world, motion, ref_case, o);
        out << "{\"bench\":\"sim\",\"record\":\"reference\"," << fields(wname, motion, ref_case, ref)
            << tail << std::endl;
      }
      for (const SimBenchCase& c : o.cases) {
        const Trajectory t = episode(robot, world, motion, c, o);
        out << "{\"bench\":\"sim\",\"record\":\"sim\"," << fields(wname, motion, c, t);
        if (have_ref) {
          const Errors e = compare(t, ref);
          out << ",\"reference\":\"dopri45 tol " << num(o.reference_tolerance)
              << "\",\"error_base_max_m\":" << num(e.base_max) << ",\"error_base_final_m\":"
              << num(e.base_final) << ",\"error_joint_max_rad\":" << num(e.joint_max);
        }
        out << tail << std::endl;
      }
    }
  }
  if (o.parallel > 0) {
    // N independent episodes at once (the offline optimizers' use): episodes per second, with
    // the plant's default integrator.
    const SimBenchCase c{};
    const sim::World world = make_world(o.worlds.empty() ? "flat" : o.worlds.front(), o);
    std::vector<Trajectory> results(o.parallel);
    const auto wall0 = std::chrono::steady_clock::now();
    std::vector<std::thread> threads;
    for (int i = 0; i < o.parallel; ++i) {
      threads.emplace_back([&, i] { results[i] = episode(robot, world, "trot", c, o); });
    }
    for (std::thread& t : threads) t.join();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    double sim_total = 0;
    for (const Trajectory& t : results) sim_total += t.sim_time;
    out << "{\"bench\":\"sim\",\"record\":\"parallel\",\"world\":\""
        << (o.worlds.empty() ? "flat" : o.worlds.front()) << "\",\"motion\":\"trot\",\"integrator\":\""
        << sim::to_string(c.integrator) << "\",\"step_s\":" << num(c.step) << ",\"episodes\":" << o.parallel
        << ",\"episode_sim_seconds\":" << num(o.seconds) << ",\"wall_seconds\":" << num(wall)
        << ",\"episodes_per_second\":" << num(o.parallel / wall)
        << ",\"aggregate_real_time_factor\":" << num(sim_total / wall) << tail << std::endl;
  }
  return 0;
}

}  // namespace felis::bench
