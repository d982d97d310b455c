#include "felis/optimize/command.h"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include "felis/locomotion/controller.h"

namespace felis::optimize {

void add_optimize_options(CLI::App& app, OptimizeCommand& c) {
  app.add_option("problem", c.problem, "gait (Eq. 3.21), injury (Eq. 3.22), sweep (the gait order of Fig. 3.15 over one S_STIM ramp), stability (slow walking on rough ground, over the musculoskeletal layer), sphere or rastrigin (analytic tests)")
      ->required()
      ->check(CLI::IsMember({"gait", "injury", "sweep", "stability", "sphere", "rastrigin"}));
  auto& o = c.optimizer;
  app.add_option("--algorithm", c.algorithm, "ssga (steady-state GA) or soea ((mu+lambda) evolution strategy)")
      ->capture_default_str()
      ->check(CLI::IsMember({"ssga", "soea"}));
  app.add_option("--population", o.population, "Individuals (evaluations per generation)")
      ->capture_default_str()
      ->check(CLI::Range(2, 100000));
  app.add_option("--generations", o.generations, "Generations in total, the initial population included")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  app.add_option("--seed", o.seed, "Seed of every random decision")->capture_default_str();
  app.add_option("--threads", c.threads, "Evaluation threads (each its own plant and controller)")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  app.add_option("--batch", o.batch, "SSGA offspring per replacement round (0: population/4); fixes the result independently of threads")
      ->capture_default_str();
  app.add_option("--tournament", o.tournament, "SSGA tournament size")->capture_default_str()->check(CLI::Range(1, 1000));
  app.add_option("--crossover", c.crossover, "SSGA crossover: blx (BLX-alpha) or sbx")
      ->capture_default_str()
      ->check(CLI::IsMember({"blx", "sbx"}));
  app.add_option("--crossover-rate", o.crossover_rate, "SSGA crossover probability")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  app.add_option("--blx-alpha", o.blx_alpha, "BLX-alpha")->capture_default_str()->check(CLI::NonNegativeNumber);
  app.add_option("--sbx-eta", o.sbx_eta, "SBX distribution index")->capture_default_str()->check(CLI::NonNegativeNumber);
  app.add_option("--mutation-rate", o.mutation_rate, "SSGA mutation probability per gene (0: 1/genes)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--mutation-sigma", o.mutation_sigma, "SSGA mutation sigma, fraction of the gene's range")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--initial-step", o.initial_step, "SOEA initial step size, fraction of the gene's range")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--out", c.out, "Result file (default <problem>_params.yaml; gait/injury: a locomotion parameter file)");
  app.add_option("--checkpoint", c.checkpoint, "Checkpoint, rewritten after each generation (default <out>.checkpoint)");
  app.add_flag("--resume", c.resume, "Continue from the checkpoint (its options; --generations is the new total)");
  app.add_option("--base-params", c.base_params, "Locomotion parameter file the genome is put into (default: built-in)")
      ->check(CLI::ExistingFile);
  app.add_option("--world", c.world, "Episodes on flat or rough ground")->capture_default_str()->check(CLI::IsMember({"flat", "rough"}));
  app.add_option("--amplitude", c.amplitude, "Rough terrain max |height| (m)")->capture_default_str();
  app.add_option("--terrain-seed", c.terrain_seed, "Rough terrain seed")->capture_default_str();
  app.add_option("--episode-seconds", c.episode_seconds,
                 "Seconds per gait episode / after the injury (default 5 = 1000 ticks)")
      ->check(CLI::PositiveNumber);
  app.add_option("--speeds", c.gait.speeds, "gait: the S_STIM values, ascending")->capture_default_str();
  app.add_option("--distance-scale", c.gait.distance_scale, "gait: k (1/m) in the sigmoids of Eq. 3.21")->capture_default_str();
  app.add_option("--accel-weight", c.gait.accel_weight, "gait: weight (s^2/m) of the mean |torso acceleration|")
      ->capture_default_str();
  app.add_option("--fall-penalty", c.gait.fall_penalty, "Penalty per fallen episode (x (1 - 0.5 t_fall/T))")->capture_default_str();
  app.add_option("--injury-speed", c.injury.speed, "injury: S_STIM")->capture_default_str();
  app.add_option("--injury-time", c.injury.injury_time, "injury: seconds of healthy walking first")->capture_default_str();
  app.add_option("--injury-mode", c.injury_mode, "injury: weak (torque limit x factor) or limp (torque off)")
      ->capture_default_str()
      ->check(CLI::IsMember({"weak", "limp"}));
  app.add_option("--injury-factor", c.injury.factor, "injury: torque limit factor of a weak leg")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 0.99));
  app.add_option("--injury-distance-scale", c.injury.distance_scale, "injury: k (1/m) in the sigmoid of Eq. 3.22")
      ->capture_default_str();
  app.add_flag("--injury-turning", c.injury.with_turning,
               "injury: also the injured robot's heading hold (turn_gain_injured, turn_kp_injured, turn_ki_injured) as genes");
  app.add_flag("--injury-criteria", c.injury.criteria,
               "injury: score the acceptance criteria (a healthy run; each injured leg: >= 65 % of its distance, heading within 0.15 rad) instead of Eq. 3.22");
  app.add_flag("--injury-gstim", c.injury.with_g_stim,
               "injury: also the nociceptor term's G_STIM shape (rhythm.nociceptor_lambda_hl, _eta_hl, _lambda_fl, _eta_fl) as genes");
  app.add_option("--sweep-from", c.sweep.from, "sweep: S_STIM at the start of the ramp")->capture_default_str();
  app.add_option("--sweep-to", c.sweep.to, "sweep: S_STIM at the end of the ramp")->capture_default_str();
  app.add_option("--sweep-seconds", c.sweep.seconds, "sweep: seconds of the ramp")->capture_default_str();
  app.add_flag("--sweep-swing-only", c.sweep.swing_only, "sweep: vary only w_SR (r_16..r_23) and the G_STIM shape");
  app.add_option("--sweep-guard-seconds", c.sweep.guard_seconds,
                 "sweep: add a guard episode this long at --sweep-guard-speed on rough ground (0: none)")->capture_default_str();
  app.add_option("--sweep-guard-speed", c.sweep.guard_speed, "sweep: S_STIM of the guard episode")->capture_default_str();
  app.add_option("--sweep-repeats", c.sweep.repeats,
                 "sweep: ramp episodes, the first on --world, the others on rough ground of --sweep-repeat-amplitude (seeds 1..); mean order score")
      ->capture_default_str()->check(CLI::Range(1, 100));
  app.add_option("--sweep-repeat-amplitude", c.sweep.repeat_amplitude, "sweep: max |height| (m) of the repeats' ground")
      ->capture_default_str()->check(CLI::Range(0.0, 0.1));
  app.add_option("--sweep-scenario", c.sweep.scenario,
                 "sweep: score this scenario file through the sensor models (felis sim run) instead of the episode ramp; --sweep-repeats seeds")
      ->check(CLI::ExistingFile);
  app.add_flag("--sweep-require-four", c.sweep.require_four,
               "sweep: also score the longest run in order of walk, amble, pace, trot (the symmetrical walk optional) and how far the walk is from an amble (--sweep-amble-weight)");
  app.add_option("--sweep-amble-weight", c.sweep.amble_weight,
                 "sweep: with --sweep-require-four, weight of the amble gap (least duty factor above 0.5 of two walk strides before the pace)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  auto* sweep_swing_only = app.get_option("--sweep-swing-only");
  app.add_flag("--sweep-fast-end", c.sweep.fast_end,
               "sweep: the genes are the speed schedule's fast values (speed_schedule.fast.<key>), what S_STIM >= s_fast runs on; needs s_fast > 0 (the defaults: 2.5)")
      ->excludes(sweep_swing_only);
  app.add_flag("--sweep-guard-injuries", c.sweep.guard_injuries,
               "sweep: also a healthy 30 s walk at S_STIM 2 (>= 0.25 m/s) and each leg weakened to 40 % at 7 s (>= 60 % of its distance, heading within 0.2 rad)");
  app.add_option("--sweep-quiet-below", c.sweep.quiet_below,
                 "sweep: keep the swing afferents G_STIM w_SR below 0.02 up to this S_STIM (0: no such term)")
      ->capture_default_str()->check(CLI::Range(0.0, 10.0));
  app.add_option("--stability-speed", c.stability_speed, "stability: S_STIM of the rough-ground episodes")->capture_default_str();
  app.add_option("--stability-seconds", c.stability_seconds, "stability: seconds of each rough-ground episode")->capture_default_str();
  app.add_option("--stability-seeds", c.stability_seeds, "stability: terrain seeds, one rough-ground episode each")->capture_default_str();
  app.add_option("--stability-field-length", c.stability_field_length, "stability: rough field length ahead of the start (m)")
      ->capture_default_str()->check(CLI::Range(1.0, 198.0));
  app.add_option("--stability-flat-min-speed", c.stability_flat_min_speed,
                 "stability: forward speed (m/s) the flat episode should keep; each m/s below adds 10")->capture_default_str();
  app.add_flag("--stability-injuries", c.stability_injuries,
               "stability: also four injured episodes (40 % at 5 s, 10 s after, S 2) scored by Eq. 3.22");
  auto* slow_end = app.add_flag("--stability-slow-end", c.stability_slow_end,
                                "stability: the genes are the speed schedule's slow values (speed_schedule.slow.<key>), what S_STIM = s_slow runs on");
  app.add_flag("--stability-crawl-end", c.stability_crawl_end,
               "stability: the genes are the speed schedule's crawl values (speed_schedule.crawl.<key>), what S_STIM <= s_crawl runs on")
      ->excludes(slow_end);
  app.add_option("--stability-flat-seconds", c.stability_flat_seconds, "stability: seconds of the flat episode at S_STIM 2 (0: none)")->capture_default_str();
  app.add_option("--dim", c.dim, "sphere, rastrigin: dimension")->capture_default_str()->check(CLI::Range(1, 1000));
  app.add_flag("--quiet", c.quiet, "No progress lines");
}

void finish_options(OptimizeCommand& c) {
  if (!parse_algorithm(c.algorithm, &c.optimizer.algorithm)) throw std::invalid_argument("--algorithm: " + c.algorithm);
  if (!parse_crossover(c.crossover, &c.optimizer.crossover)) throw std::invalid_argument("--crossover: " + c.crossover);
  if (c.out.empty()) c.out = c.problem + "_params.yaml";
  if (c.checkpoint.empty()) c.checkpoint = c.out.string() + ".checkpoint";
  tools::WorldSpec w;
  if (!tools::parse_world_kind(c.world, &w.kind)) throw std::invalid_argument("--world: " + c.world);
  w.amplitude = c.amplitude;
  w.seed = c.terrain_seed;
  c.gait.world = w;
  c.injury.world = w;
  c.sweep.world = w;
  c.sweep.fall_penalty = c.gait.fall_penalty;
  c.stability.fall_penalty = c.gait.fall_penalty;
  c.stability.episodes.clear();
  for (std::uint64_t seed : c.stability_seeds) {
    c.stability.episodes.push_back(
        {c.stability_speed, c.stability_seconds, {tools::WorldKind::kRough, c.amplitude, seed, c.stability_field_length}});
  }
  if (c.stability_flat_seconds > 0) {
    c.stability.episodes.push_back({locomotion::kTunedWalkStimulus, c.stability_flat_seconds, {}, c.stability_flat_min_speed});
  }
  if (c.stability_injuries) c.stability.injuries = StabilityInjuries{};
  c.injury.fall_penalty = c.gait.fall_penalty;
  c.injury.mode = c.injury_mode == "limp" ? sim::InjuryMode::kLimp : sim::InjuryMode::kWeak;
  if (c.episode_seconds > 0) {
    c.gait.episode_seconds = c.episode_seconds;
    c.injury.seconds_after = c.episode_seconds;
  }
  for (std::size_t i = 1; i < c.gait.speeds.size(); ++i) {
    if (!(c.gait.speeds[i] > c.gait.speeds[i - 1])) throw std::invalid_argument("--speeds must be ascending");
  }
  c.optimizer.validate();
}

std::string command_line_of(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) {
    if (i) s += ' ';
    s += argv[i];
  }
  return s;
}

Problem make_problem(const OptimizeCommand& c) {
  if (c.problem == "sphere") return sphere_problem(c.dim);
  if (c.problem == "rastrigin") return rastrigin_problem(c.dim);
  const node::Params base = load_base_params(c.base_params);
  if (c.problem == "gait") return gait_problem(base, c.gait);
  if (c.problem == "injury") return injury_problem(base, c.injury);
  if (c.problem == "sweep") return sweep_problem(base, c.sweep);
  if (c.problem == "stability")
    return stability_problem(base, c.stability,
                             c.stability_slow_end    ? slow_end_genes(stability_genes())
                             : c.stability_crawl_end ? crawl_end_genes(stability_genes())
                                                     : stability_genes());
  throw std::invalid_argument("unknown problem '" + c.problem + "' (gait, injury, sweep, stability, sphere, rastrigin)");
}

std::string provenance(const OptimizeCommand& c, const Problem& problem, const OptimizerState& s,
                       std::size_t workers) {
  const auto& o = s.options;
  char host[256] = "unknown";
  gethostname(host, sizeof host - 1);
  const std::time_t now = std::time(nullptr);
  char date[64];
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  char best[64];
  std::snprintf(best, sizeof best, "%.17g", s.best.fitness);
  std::ostringstream out;
  out << "# Produced by felis optimize (tools/optimize, SPEC 6.5): " << problem.description << "\n"
      << "# command: " << c.command_line << "\n"
      << "# problem: " << problem.name << "\n"
      << "# algorithm: " << to_string(o.algorithm) << " (population " << o.population;
  if (o.algorithm == Algorithm::kSsga) {
    out << ", batch " << o.ssga_batch() << ", tournament " << o.tournament << ", crossover "
        << to_string(o.crossover) << " rate " << o.crossover_rate << ", mutation rate "
        << (o.mutation_rate > 0 ? o.mutation_rate : 1.0 / static_cast<double>(problem.genome.size()))
        << " sigma " << o.mutation_sigma;
  } else {
    out << ", initial step " << o.initial_step;
  }
  out << ")\n"
      << "# seed: " << o.seed << "\n"
      << "# generations: " << s.generation << "\n"
      << "# evaluations: " << s.evaluations << "\n"
      << "# best_fitness: " << best << "\n"
      << "# base_params: " << (c.base_params.empty() ? "(built-in defaults)" : c.base_params) << "\n"
      << "# workers: " << workers << ", wall seconds " << s.wall_seconds << ", host " << host << "\n"
      << "# finished: " << date << "\n";
  return out.str();
}

int run_optimize(const OptimizeCommand& c, const Problem& problem, BatchEvaluator& evaluator,
                 std::ostream& out, std::ostream& err) {
  RunOptions run;
  run.checkpoint = c.checkpoint;
  run.resume = c.resume;
  if (!c.quiet) run.progress = [&out](const GenerationReport& g) { out << to_json(g) << std::endl; };
  const OptimizerState s = optimize(problem, c.optimizer, evaluator, run);
  const std::string text = provenance(c, problem, s, evaluator.workers()) + problem.result_yaml(s.best.genes);
  const std::filesystem::path tmp = c.out.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    f << text;
    f.flush();
    if (!f) {
      err << "cannot write " << tmp.string() << "\n";
      return 1;
    }
  }
  std::filesystem::rename(tmp, c.out);
  char best[64];
  std::snprintf(best, sizeof best, "%.17g", s.best.fitness);
  out << "{\"result\":\"" << c.out.string() << "\",\"problem\":\"" << problem.name
      << "\",\"generations\":" << s.generation << ",\"evaluations\":" << s.evaluations
      << ",\"best\":" << best << ",\"wall_s\":" << s.wall_seconds << "}" << std::endl;
  return 0;
}

}  // namespace felis::optimize
