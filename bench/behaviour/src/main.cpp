// felis_bench_behaviour: commanded vs achieved walking on the plant (JSON lines, one per run and a
// summary per S_STIM). Per S_STIM of the grid and commanded turning rate, the locomotion core
// (the steering parameters, config/steering.yaml) walks flat ground (or, with --world rough, the
// main job's 3 cm rough ground, seeded by the run's seed) for --seconds through the
// sensor models, turning rate tracked as the locomotion service tracks a walking provision's;
// achieved: the mean forward speed along the heading and the mean turning rate after --settle s.
// With --switch-period P, runs that jump every P s to another grid point (a seeded random order,
// as a path follower's provision jumps at a replan) count the falls between grid points.
// Then the peer of the behaviour network, the interpolation of the reference table
// (walking_reference.h): each commanded sagittal speed in --speeds through stimulus_for_speed,
// walked straight, achieved vs commanded.
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "felis/behavior/walking_reference.h"
#include "felis/locomotion/config.h"
#include "felis/sim/runner.h"
#include "felis/sim/scenario.h"
#include "felis/tools/scenario_walk.h"

#ifndef FELIS_STEERING_PARAMS
#define FELIS_STEERING_PARAMS ""
#endif

namespace {

struct Walk {
  double speed = 0, coronal = 0, turning = 0;
  bool fell = false;
};

double yaw_of(const felis::sim::PlantState& s) {
  const Eigen::Matrix3d r = s.base.orientation.toRotationMatrix();
  return std::atan2(r(1, 0), r(0, 0));
}

// The main job's rough ground (simulation/scenarios/default.yaml) without its flat start: a slow
// turn stays within 1 m of the start.
constexpr const char* kRoughWorld = "{kind: rough, amplitude: 0.03, size: 16, wavelength: 1.2, flat_radius: 0}";

struct Command {
  double speed_stimulus = 0, turning_rate = 0, lateral = 0;
};

Walk walk(const felis::robot::RobotDescription& robot, const felis::locomotion::LocomotionParams& params,
          const std::string& world, const std::function<Command(double)>& command_at, std::uint64_t seed,
          double seconds, double settle) {
  felis::sim::Scenario s = felis::sim::parse_scenario(
      "name: behaviour_bench\nseed: 1\nduration: 1\nworld: " + std::string(world == "rough" ? kRoughWorld : "{kind: flat}") +
          "\nstart: {x: 0, y: 0, yaw_deg: 0}\n",
      "bench");
  s.seed = seed;
  s.duration = seconds;
  felis::sim::RunnerParams rp;
  rp.tof_rate = 0;
  rp.lrf = false;
  felis::sim::Runner run(robot, s, rp);
  felis::tools::ScenarioDriver driver(robot, params);
  auto commands = run.commands();
  double yaw_prev = yaw_of(run.truth()), turned = 0, forward = 0, sideways = 0, t_judged = 0;
  Eigen::Vector2d prev = run.truth().base.position.head<2>();
  while (!run.finished() && !run.fallen()) {
    const Command c = command_at(run.time());
    driver.command(run.measurements(), c.speed_stimulus, std::clamp(c.turning_rate / 0.5, -1.0, 1.0), commands,
                   c.turning_rate, c.lateral);
    run.set_commands(commands);
    run.step();
    const double yaw = yaw_of(run.truth());
    const Eigen::Vector2d p = run.truth().base.position.head<2>();
    if (run.time() > settle) {
      turned += std::remainder(yaw - yaw_prev, 2 * std::numbers::pi);
      forward += (p - prev).dot(Eigen::Vector2d(std::cos(yaw), std::sin(yaw)));
      sideways += (p - prev).dot(Eigen::Vector2d(-std::sin(yaw), std::cos(yaw)));
      t_judged += run.control_period();
    }
    yaw_prev = yaw;
    prev = p;
  }
  Walk w;
  w.fell = run.fallen();
  if (t_judged > 0) {
    w.speed = forward / t_judged;
    w.coronal = sideways / t_judged;
    w.turning = turned / t_judged;
  }
  return w;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<double> stimuli = {0.5, 1.0, 1.5, 2.0}, rates = {-0.3, -0.1, 0.0, 0.1, 0.3}, speeds = {0.06, 0.08, 0.12, 0.2};
  std::vector<double> laterals = {0.0};
  std::vector<std::uint64_t> seeds = {201, 202}, peer_seeds = {301, 302};
  double seconds = 20, settle = 5, switch_period = 0;
  bool switching_only = false;
  std::string params_file = FELIS_STEERING_PARAMS, world = "flat";
  CLI::App app{"felis_bench_behaviour: commanded vs achieved sagittal speed and turning rate of the locomotion core "
               "on the plant, over a grid of S_STIM and turning rates, and the reference-table interpolation peer "
               "(JSON lines)"};
  app.add_option("--stimuli", stimuli, "S_STIM of the grid")->delimiter(',')->capture_default_str();
  app.add_option("--turning-rates", rates, "Commanded turning rates, rad/s")->delimiter(',')->capture_default_str();
  app.add_option("--laterals", laterals, "Coronal commands of the grid in [-1, 1] (+: left; locomotion's lateral)")
      ->delimiter(',')
      ->capture_default_str()
      ->check(CLI::Range(-1.0, 1.0));
  app.add_option("--speeds", speeds, "Commanded sagittal speeds of the interpolation peer, m/s")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--seeds", seeds, "Sensor-noise seeds of the grid, one run each (the references are measured on them)")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--peer-seeds", peer_seeds, "Seeds of the interpolation peer's runs (disjoint from --seeds)")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--seconds", seconds, "Simulated seconds per run")->capture_default_str()->check(CLI::Range(2.0, 600.0));
  app.add_option("--settle", settle, "Seconds before the judged part")->capture_default_str()->check(CLI::Range(0.0, 60.0));
  app.add_option("--switch-period", switch_period,
                 "With P > 0: also one run per seed that jumps to another grid point every P s (0: none)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 600.0));
  app.add_flag("--switching-only", switching_only, "Only the switching runs (needs --switch-period)");
  app.add_option("--world", world, "Ground of every run: flat, or the main job's 3 cm rough ground (seeded by --seeds)")
      ->capture_default_str()
      ->check(CLI::IsMember({"flat", "rough"}));
  app.add_option("--params", params_file, "Locomotion parameter file")->capture_default_str()->check(CLI::ExistingFile);
  CLI11_PARSE(app, argc, argv);
  if (switching_only && switch_period <= 0) {
    std::cerr << "felis_bench_behaviour: --switching-only needs --switch-period > 0\n";
    return 2;
  }
  if (settle >= seconds) {
    std::cerr << "felis_bench_behaviour: --settle " << settle << " must be below --seconds " << seconds << "\n";
    return 2;
  }
  try {
    const auto robot = felis::robot::load_default_robot_description();
    const auto params = params_file.empty() ? felis::locomotion::LocomotionParams{}
                                            : felis::locomotion::load_locomotion_params(params_file);
    char line[512];
    for (const double s : switching_only ? std::vector<double>{} : stimuli)
      for (const double rate : rates)
        for (const double lateral : laterals)
          for (const auto seed : seeds) {
            const Walk w =
                walk(robot, params, world, [&](double) { return Command{s, rate, lateral}; }, seed, seconds, settle);
            std::snprintf(line, sizeof line,
                          "{\"kind\":\"grid\",\"world\":\"%s\",\"speed_stimulus\":%.3f,\"commanded_turning_rate\":%.4f,"
                          "\"lateral\":%.3f,\"seed\":%llu,\"sagittal_speed\":%.4f,\"coronal_speed\":%.4f,"
                          "\"turning_rate\":%.4f,\"turning_ratio\":%.3f,\"fell\":%s}",
                          world.c_str(), s, rate, lateral, static_cast<unsigned long long>(seed), w.speed, w.coronal,
                          w.turning, rate != 0 ? w.turning / rate : 0.0, w.fell ? "true" : "false");
            std::cout << line << std::endl;
          }
    if (switch_period > 0) {
      std::vector<Command> grid;
      for (const double s : stimuli)
        for (const double rate : rates)
          for (const double lateral : laterals) grid.push_back({s, rate, lateral});
      for (const auto seed : seeds) {
        std::mt19937_64 rng(seed);
        std::vector<Command> order;
        const auto segments = static_cast<std::size_t>(std::ceil(seconds / switch_period));
        std::uniform_int_distribution<std::size_t> pick(0, grid.size() - 1);
        for (std::size_t i = 0; i < segments; ++i) order.push_back(grid[pick(rng)]);
        const Walk w = walk(
            robot, params, world,
            [&](double t) { return order[std::min(order.size() - 1, static_cast<std::size_t>(t / switch_period))]; },
            seed, seconds, 0.0);
        std::snprintf(line, sizeof line,
                      "{\"kind\":\"switching\",\"world\":\"%s\",\"switch_period\":%.2f,\"seed\":%llu,"
                      "\"segments\":%zu,\"fell\":%s}",
                      world.c_str(), switch_period, static_cast<unsigned long long>(seed), order.size(),
                      w.fell ? "true" : "false");
        std::cout << line << std::endl;
      }
    }
    const auto refs = felis::behavior::default_walking_references();
    for (const double v : switching_only ? std::vector<double>{} : speeds)
      for (const auto seed : peer_seeds) {
        const double s = felis::behavior::stimulus_for_speed(refs, v);
        const Walk w = walk(robot, params, world, [&](double) { return Command{s, 0.0}; }, seed, seconds, settle);
        std::snprintf(line, sizeof line,
                      "{\"kind\":\"interpolation\",\"world\":\"%s\",\"commanded_sagittal_speed\":%.4f,\"speed_stimulus\":%.3f,"
                      "\"seed\":%llu,\"sagittal_speed\":%.4f,\"error\":%.4f,\"relative_error\":%.3f,\"fell\":%s}",
                      world.c_str(), v, s, static_cast<unsigned long long>(seed), w.speed, w.speed - v, (w.speed - v) / v,
                      w.fell ? "true" : "false");
        std::cout << line << std::endl;
      }
  } catch (const std::exception& e) {
    std::cerr << "felis_bench_behaviour: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
