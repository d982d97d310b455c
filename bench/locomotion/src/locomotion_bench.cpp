#include "felis/bench/locomotion_bench.h"

#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "felis/locomotion/controller.h"
#include "felis/optimize/locomotion_problems.h"
#include "felis/optimize/optimizer.h"
#include "felis/tools/locomotion_episode.h"

namespace felis::bench {
namespace {

namespace loco = felis::locomotion;
using Clock = std::chrono::steady_clock;

std::string host_name() {
  char host[256] = "unknown";
  gethostname(host, sizeof host - 1);
  return host;
}

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string line(const char* fmt, auto... args) {
  char buf[1024];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

void controller_ticks(const LocomotionBenchOptions& o, std::ostream& out, const std::string& host) {
  const auto robot = robot::load_default_robot_description();
  const loco::LocomotionModel model = loco::make_locomotion_model(robot, loco::LocomotionParams{});
  for (double speed : o.speeds) {
    loco::LocomotionState state = loco::make_locomotion_state(model);
    loco::LocomotionInputs in = loco::make_locomotion_inputs(model);
    in.speed_stimulus = speed;
    const auto t0 = Clock::now();
    double checksum = 0;
    for (int k = 0; k < o.ticks; ++k) {
      for (std::size_t i = 0; i < loco::kLegs; ++i) {
        in.foot_force[i] = state.legs[i].swing ? 0.0 : model.body_weight / 4;
        in.foot_contact[i] = !state.legs[i].swing;
      }
      checksum += loco::step_locomotion(model, state, in).joint_target[0];
    }
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / o.ticks;
    out << line("{\"bench\":\"locomotion_tick\",\"S_STIM\":%.2f,\"ticks\":%d,\"us_per_tick\":%.3f,"
                "\"budget_fraction\":%.5f,\"checksum\":%.6f,\"host\":\"%s\",\"build\":\"%s\"}",
                speed, o.ticks, us, us / 5000.0, checksum, host.c_str(), FELIS_BUILD_TYPE)
        << std::endl;
  }
}

int closed_loop(const LocomotionBenchOptions& o, std::ostream& out, std::ostream& err, const std::string& host) {
  for (const std::string& w : o.worlds) {
    tools::EpisodeSpec spec;
    if (!tools::parse_world_kind(w, &spec.world.kind)) {
      err << "bench locomotion: unknown world '" << w << "' (flat, rough)\n";
      return 2;
    }
    spec.world.amplitude = o.amplitude;
    spec.seconds = o.seconds;
    spec.record_gait = false;
    tools::EpisodeRunner runner;
    runner.run([&] { auto s = spec; s.seconds = 0.005; return s; }());  // build and settle the plant
    const double c0 = thread_cpu_seconds();
    const auto t0 = Clock::now();
    const tools::EpisodeResult r = runner.run(spec);
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    const double cpu = thread_cpu_seconds() - c0;
    out << line("{\"bench\":\"locomotion_closed_loop\",\"world\":\"%s\",\"sim_seconds\":%.3f,"
                "\"wall_seconds\":%.3f,\"cpu_seconds\":%.3f,\"real_time_factor\":%.2f,"
                "\"cpu_real_time_factor\":%.2f,\"ticks\":%llu,\"fell\":%s,\"sagittal_m\":%.3f,"
                "\"host\":\"%s\",\"build\":\"%s\"}",
                w.c_str(), r.time, wall, cpu, r.time / wall, r.time / cpu,
                static_cast<unsigned long long>(r.ticks), r.fell ? "true" : "false", r.sagittal,
                host.c_str(), FELIS_BUILD_TYPE)
        << std::endl;
  }
  return 0;
}

void optimizer(const LocomotionBenchOptions& o, std::ostream& out, const std::string& host) {
  optimize::GaitProblemOptions g;
  g.episode_seconds = o.episode_seconds;
  const optimize::Problem p = optimize::gait_problem(optimize::load_base_params(""), g);
  std::vector<std::size_t> counts = {1};
  if (o.threads > 1) counts.push_back(o.threads);
  for (std::size_t n : counts) {
    optimize::ThreadPoolEvaluator pool(p, n);
    std::vector<double> f;
    pool.evaluate(std::vector<optimize::Genome>(n, *p.initial), f);  // warm up: plants built and settled
    const std::size_t k = o.evaluations ? o.evaluations : 2 * n;
    const std::vector<optimize::Genome> batch(k, *p.initial);  // the default coupling: a walking individual
    const auto t0 = Clock::now();
    pool.evaluate(batch, f);
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    out << line("{\"bench\":\"optimize_gait\",\"threads\":%zu,\"evaluations\":%zu,\"episodes_per_evaluation\":%zu,"
                "\"episode_seconds\":%.3f,\"wall_seconds\":%.3f,\"evals_per_s\":%.4f,"
                "\"seconds_per_evaluation\":%.3f,\"fitness\":%.6f,\"host\":\"%s\",\"build\":\"%s\"}",
                n, k, g.speeds.size(), g.episode_seconds, wall, static_cast<double>(k) / wall,
                wall * static_cast<double>(n) / static_cast<double>(k), f.empty() ? 0.0 : f[0],
                host.c_str(), FELIS_BUILD_TYPE)
        << std::endl;
  }
}

}  // namespace

int run_locomotion_bench(const LocomotionBenchOptions& o, std::ostream& out, std::ostream& err) {
  const std::string host = host_name();
  if (o.controller) controller_ticks(o, out, host);
  if (o.closed_loop) {
    if (const int rc = closed_loop(o, out, err, host); rc != 0) return rc;
  }
  if (o.optimizer) optimizer(o, out, host);
  return 0;
}

}  // namespace felis::bench
