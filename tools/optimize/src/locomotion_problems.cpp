#include "felis/optimize/locomotion_problems.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <limits>
#include <memory>
#include <stdexcept>
#include <utility>

#include "felis/locomotion/config.h"
#include "felis/locomotion/leg.h"
#include "felis/locomotion/rhythm_generator.h"
#include "felis/robot/robot_description.h"
#include "felis/sim/scenario.h"
#include "felis/tools/scenario_walk.h"

namespace felis::optimize {
namespace loco = felis::locomotion;
namespace {

class EpisodeEvaluator final : public Evaluator {
 public:
  explicit EpisodeEvaluator(std::shared_ptr<const EpisodeProblem> p) : p_(std::move(p)) {}
  double evaluate(const Genome& genome) override {
    loco::LocomotionParams params;
    try {
      params = p_->params(genome);
      loco::validate(params);
    } catch (const std::invalid_argument&) {
      return p_->invalid_fitness;
    }
    std::vector<tools::EpisodeResult> results;
    if (p_->scenarios) results = p_->scenarios(params);
    for (const tools::EpisodeSpec& spec : p_->episodes(params)) results.push_back(runner_.run(spec));
    double f = p_->fitness(results);
    if (p_->penalty) f += p_->penalty(params);
    return f;
  }

 private:
  std::shared_ptr<const EpisodeProblem> p_;
  tools::EpisodeRunner runner_;
};

std::string list_value(const std::vector<double>& v) { return node::format_value(node::ParamValue(v)); }

std::vector<double> flat(const loco::Matrix4& m) {
  std::vector<double> out;
  for (const auto& row : m) out.insert(out.end(), row.begin(), row.end());
  return out;
}

double sigmoid_of(double x) { return 1.0 / (1.0 + std::exp(x)); }  // 1 / (1 + exp(x))

// An episode at constant S_STIM that ends at the first fall and keeps no gait recording.
tools::EpisodeSpec constant_episode(const tools::WorldSpec& world, double seconds, double speed,
                                    const loco::LocomotionParams& p) {
  tools::EpisodeSpec spec;
  spec.world = world;
  spec.seconds = seconds;
  spec.stimulus = tools::StimulusSchedule::constant(speed);
  spec.params = p;
  spec.stop_on_fall = true;
  spec.record_gait = false;
  return spec;
}

// Appends one episode per leg (lf, rf, lh, rh): `healthy` with that leg injured at `time`.
void append_injured_episodes(std::vector<tools::EpisodeSpec>& specs, const tools::EpisodeSpec& healthy, double time,
                             sim::InjuryMode mode, double factor) {
  for (std::size_t leg = 0; leg < loco::kLegs; ++leg) {
    tools::EpisodeSpec spec = healthy;
    spec.injury = tools::LegInjury{leg, time, mode, factor};
    specs.push_back(spec);
  }
}

// The injured run's distance over the healthy run's (0 when the healthy run did not move).
double distance_share(const tools::EpisodeResult& healthy, const tools::EpisodeResult& injured) {
  return healthy.sagittal > 0 ? injured.sagittal / healthy.sagittal : 0.0;
}

}  // namespace

Problem make_episode_problem(EpisodeProblem problem) {
  problem.genome.validate();
  auto shared = std::make_shared<const EpisodeProblem>(std::move(problem));
  Problem p;
  p.name = shared->name;
  p.description = shared->description;
  p.genome = shared->genome;
  p.initial = shared->initial;
  p.make_evaluator = [shared] { return std::make_unique<EpisodeEvaluator>(shared); };
  p.result_yaml = [shared](const Genome& g) {
    const auto schema = loco::locomotion_param_schema();
    return node::to_yaml(node::with_overrides(schema, shared->base, shared->assignments(g)));
  };
  return p;
}

node::Params load_base_params(const std::string& path) {
  const auto schema = loco::locomotion_param_schema();
  node::Params p = path.empty() ? node::defaults(schema) : node::load_params(schema, path);
  loco::checked_locomotion_params(p, path.empty() ? "defaults" : path);  // cross-field checks
  return p;
}

double fall_term(const tools::EpisodeResult& r, double seconds, double fall_penalty) {
  if (!r.fell && !r.diverged) return 0;
  const double t = r.fell ? r.fell_at : r.time;
  return fall_penalty * (1.0 - 0.5 * std::clamp(t / seconds, 0.0, 1.0));
}

std::optional<std::array<double, 23>> r_from_rhythm_params(const loco::RhythmParams& params) {
  for (int r1 = 1; r1 <= 6; ++r1) {
    std::array<double, 23> r{};
    r[0] = r1;
    loco::RhythmParams zero = params;
    // Where each r_k lands for this r_1: probe with r_k = 1, the others 0.
    for (std::size_t k = 1; k < 23; ++k) {
      std::array<double, 23> probe{};
      probe[0] = r1;
      probe[k] = 1;
      const loco::RhythmParams q = loco::rhythm_params_from_r(probe, zero);
      bool found = false;
      for (std::size_t i = 0; i < 4 && !found; ++i) {
        for (std::size_t j = 0; j < 4 && !found; ++j) {
          if (q.w_rg[i][j] == 1) { r[k] = params.w_rg[i][j]; found = true; }
          else if (q.w_fr[i][j] == 1) { r[k] = params.w_fr[i][j]; found = true; }
          else if (q.w_sr[i][j] == 1) { r[k] = params.w_sr[i][j]; found = true; }
        }
      }
    }
    const loco::RhythmParams back = loco::rhythm_params_from_r(r, params);
    if (back.w_rg == params.w_rg && back.w_fr == params.w_fr && back.w_sr == params.w_sr) return r;
  }
  return std::nullopt;
}

// --- gait (Eq. 3.21) -------------------------------------------------------------------------

double gait_fitness(const std::vector<tools::EpisodeResult>& results, const GaitProblemOptions& o) {
  double f = 0, accel = 0;
  for (std::size_t i = 0; i + 1 < results.size(); ++i) {
    f += sigmoid_of(o.distance_scale * (results[i + 1].sagittal - results[i].sagittal));
  }
  for (const auto& r : results) {
    accel += r.mean_acceleration;
    f += fall_term(r, o.episode_seconds, o.fall_penalty);
  }
  if (!results.empty()) f += o.accel_weight * accel / static_cast<double>(results.size());
  return f;
}

Problem gait_problem(const node::Params& base, const GaitProblemOptions& options) {
  if (options.speeds.size() < 2) throw std::invalid_argument("gait: at least two speeds (S_STIM values)");
  const loco::LocomotionParams base_params = loco::checked_locomotion_params(base, "base");
  EpisodeProblem e;
  e.name = "gait";
  e.description = "Eq. 3.21 over r_1..r_23 of Th. Table 3.2 (w_RG, w_FR, w_SR)";
  e.genome.genes.push_back({"r1", 1, 6, true});
  for (int k = 2; k <= 7; ++k) e.genome.genes.push_back({"r" + std::to_string(k), 0, 3, false});   // w_RG
  for (int k = 8; k <= 23; ++k) e.genome.genes.push_back({"r" + std::to_string(k), -2, 2, false});  // w_FR, w_SR
  if (const auto& v = base.get_double_list("rhythm.r"); v.size() == 23) {
    e.initial = Genome(v.begin(), v.end());
  } else if (const auto r = r_from_rhythm_params(base_params.rhythm)) {
    e.initial = Genome(r->begin(), r->end());
  }
  e.base = base;
  e.params = [base_params](const Genome& g) {
    std::array<double, 23> r{};
    std::copy(g.begin(), g.end(), r.begin());
    loco::LocomotionParams p = base_params;
    p.rhythm = loco::rhythm_params_from_r(r, base_params.rhythm);
    return p;
  };
  e.episodes = [options](const loco::LocomotionParams& p) {
    std::vector<tools::EpisodeSpec> specs;
    for (double s : options.speeds) specs.push_back(constant_episode(options.world, options.episode_seconds, s, p));
    return specs;
  };
  e.fitness = [options](const std::vector<tools::EpisodeResult>& r) { return gait_fitness(r, options); };
  e.assignments = [base_params](const Genome& g) {
    std::array<double, 23> r{};
    std::copy(g.begin(), g.end(), r.begin());
    const loco::RhythmParams p = loco::rhythm_params_from_r(r, base_params.rhythm);
    return std::vector<std::string>{"rhythm.r=" + list_value(g), "rhythm.w_rg=" + list_value(flat(p.w_rg)),
                                    "rhythm.w_fr=" + list_value(flat(p.w_fr)),
                                    "rhythm.w_sr=" + list_value(flat(p.w_sr))};
  };
  return make_episode_problem(std::move(e));
}

// --- sweep (Th. 3.2.3.1, Fig. 3.15) -----------------------------------------------------------

namespace {

// Longest common subsequence of the segment labels with `order` (each target gait counted once).
template <std::size_t n>
std::size_t longest_in_order(const gait::GaitAnalysis& g, std::size_t min_strides,
                             const std::array<gait::GaitLabel, n>& order) {
  std::array<std::size_t, n + 1> best{};
  for (const auto& seg : g.segments) {
    if (seg.strides < min_strides) continue;
    for (std::size_t k = n; k >= 1; --k)
      if (order[k - 1] == seg.label) best[k] = std::max(best[k], best[k - 1] + 1);
    for (std::size_t k = 1; k <= n; ++k) best[k] = std::max(best[k], best[k - 1]);
  }
  return best[n];
}

}  // namespace

std::size_t gait_order_score(const gait::GaitAnalysis& g, std::size_t min_strides) {
  using gait::GaitLabel;
  return longest_in_order<5>(g, min_strides, {GaitLabel::kWalk, GaitLabel::kAmble, GaitLabel::kPace,
                                              GaitLabel::kSymmetricalWalk, GaitLabel::kTrot});
}

std::size_t required_gait_order_score(const gait::GaitAnalysis& g, std::size_t min_strides) {
  using gait::GaitLabel;
  return longest_in_order<4>(g, min_strides, {GaitLabel::kWalk, GaitLabel::kAmble, GaitLabel::kPace, GaitLabel::kTrot});
}

double amble_gap(const gait::GaitAnalysis& g, std::size_t min_strides, double walk_duty) {
  using gait::GaitLabel;
  const auto counted = [&](const gait::GaitSegment& s, GaitLabel l) { return s.label == l && s.strides >= min_strides; };
  const auto walk = std::find_if(g.segments.begin(), g.segments.end(), [&](const auto& s) { return counted(s, GaitLabel::kWalk); });
  if (walk == g.segments.end()) return 1.0 - walk_duty;
  const auto pace = std::find_if(walk, g.segments.end(), [&](const auto& s) { return counted(s, GaitLabel::kPace); });
  const double t_end = pace == g.segments.end() ? std::numeric_limits<double>::infinity() : pace->t0;
  const std::size_t n = std::max<std::size_t>(min_strides, 1);
  double best = 1.0;  // the lowest largest duty factor of n consecutive lateral-sequence strides
  std::size_t run = 0;
  for (std::size_t k = 0; k < g.strides.size(); ++k) {
    const gait::Stride& st = g.strides[k];
    if (st.t0 < walk->t0 || st.t1 > t_end) continue;
    const bool lateral = st.label == GaitLabel::kWalk || st.label == GaitLabel::kAmble;
    run = lateral ? run + 1 : 0;
    if (run < n) continue;
    double worst = 0;
    for (std::size_t j = k + 1 - n; j <= k; ++j) worst = std::max(worst, g.strides[j].duty_mean);
    best = std::min(best, worst);
  }
  return std::max(0.0, best - walk_duty);
}

double sweep_fitness(const std::vector<tools::EpisodeResult>& results, const SweepProblemOptions& o) {
  const std::size_t ramps = std::min(std::max<std::size_t>(o.repeats, 1), results.size());
  double f = 0;
  std::size_t i = 0;
  for (; i < ramps; ++i) {
    const auto& r = results[i];
    double score = static_cast<double>(5 - gait_order_score(r.gait, o.min_strides)) - o.distance_weight * r.sagittal;
    if (o.require_four) {
      score += static_cast<double>(4 - required_gait_order_score(r.gait, o.min_strides));
      score += o.amble_weight * amble_gap(r.gait, o.min_strides);
    }
    f += (score + fall_term(r, o.seconds, o.fall_penalty)) / static_cast<double>(ramps);
  }
  if (o.guard_seconds > 0 && i < results.size()) f += fall_term(results[i++], o.guard_seconds, o.fall_penalty);
  if (o.guard_injuries && i < results.size()) {
    const auto& healthy = results[i++];
    f += fall_term(healthy, o.injury_seconds, o.fall_penalty);
    if (healthy.time > 0) f += o.criterion_penalty * std::max(0.0, o.min_speed - healthy.sagittal / healthy.time);
    for (; i < results.size(); ++i) {
      f += fall_term(results[i], o.injury_seconds, o.fall_penalty);
      f += injury_criteria_term(healthy, results[i], o.min_share, o.max_heading, o.criterion_penalty);
    }
  }
  return f;
}

double swing_afferent_peak(const loco::RhythmParams& rhythm, double s_max) {
  constexpr int kSamples = 20;
  double peak = 0;
  for (int k = 0; k <= kSamples; ++k) {
    const double s = s_max * k / kSamples;
    for (std::size_t i = 0; i < loco::kLegs; ++i) {
      double input = 0;
      for (std::size_t j = 0; j < loco::kLegs; ++j) input += std::abs(loco::g_stim(rhythm, loco::is_fore(j), s) * rhythm.w_sr[i][j]);
      peak = std::max(peak, input);
    }
  }
  return peak;
}

namespace {

// Genome, initial genome (the base file's values), assignments and params of parameter-file key
// genes.
void set_key_genome(EpisodeProblem& e, const node::Params& base, std::vector<KeyGene> genes) {
  const auto schema = std::make_shared<node::ParamSchema>(loco::locomotion_param_schema());
  const auto shared_genes = std::make_shared<const std::vector<KeyGene>>(std::move(genes));
  Genome initial;
  for (const KeyGene& g : *shared_genes) {
    if (g.keys.empty()) throw std::invalid_argument(e.name + ": gene " + g.name + " has no key");
    e.genome.genes.push_back({g.name, g.lower, g.upper, false});
    initial.push_back(std::clamp(base.get_double(g.keys.front()), g.lower, g.upper));
  }
  e.initial = initial;
  e.base = base;
  e.assignments = [shared_genes](const Genome& g) {
    std::vector<std::string> out;
    for (std::size_t k = 0; k < shared_genes->size(); ++k) {
      for (const std::string& key : (*shared_genes)[k].keys) {
        out.push_back(key + "=" + node::format_value(node::ParamValue(g[k])));
      }
    }
    return out;
  };
  e.params = [schema, base, assign = e.assignments](const Genome& g) {
    return loco::checked_locomotion_params(node::with_overrides(*schema, base, assign(g)), "genome");
  };
}

// Genome r_1..r_23 of Th. Table 3.2 (all, or r_16..r_23 with swing_only) then the G_STIM shape.
void set_rhythm_genome(EpisodeProblem& e, const node::Params& base, const loco::LocomotionParams& base_params,
                       bool swing_only) {
  Problem gait = gait_problem(base, GaitProblemOptions{});
  const std::size_t first_r = swing_only ? 15 : 0;
  for (std::size_t k = first_r; k < 23; ++k) e.genome.genes.push_back(gait.genome.genes[k]);
  e.genome.genes.push_back({"lambda_hl", 0.5, 6, false});
  e.genome.genes.push_back({"eta_hl", -2, 8, false});
  e.genome.genes.push_back({"lambda_fl", 0.5, 6, false});
  e.genome.genes.push_back({"eta_fl", -2, 8, false});
  if (swing_only && !gait.initial) {
    throw std::invalid_argument("sweep: swing_only needs a base coupling in Table 3.2's form (rhythm.r)");
  }
  std::array<double, 23> base_r{};  // the base file's r_1..r_23 (kept outside the genome)
  if (gait.initial) {
    std::copy(gait.initial->begin(), gait.initial->end(), base_r.begin());
    Genome g(gait.initial->begin() + static_cast<std::ptrdiff_t>(first_r), gait.initial->end());
    for (double v : {base_params.rhythm.lambda_hl, base_params.rhythm.eta_hl, base_params.rhythm.lambda_fl,
                     base_params.rhythm.eta_fl})
      g.push_back(v);
    e.initial = g;
  }
  e.base = base;
  const std::size_t n_r = 23 - first_r;
  const auto full_r = [base_r, first_r, n_r](const Genome& g) {
    std::array<double, 23> r = base_r;
    std::copy(g.begin(), g.begin() + static_cast<std::ptrdiff_t>(n_r), r.begin() + static_cast<std::ptrdiff_t>(first_r));
    return r;
  };
  const auto split = [base_params, full_r, n_r](const Genome& g) {
    loco::RhythmParams p = loco::rhythm_params_from_r(full_r(g), base_params.rhythm);
    p.lambda_hl = g[n_r], p.eta_hl = g[n_r + 1], p.lambda_fl = g[n_r + 2], p.eta_fl = g[n_r + 3];
    return p;
  };
  e.params = [base_params, split](const Genome& g) {
    loco::LocomotionParams p = base_params;
    p.rhythm = split(g);
    loco::validate(p.rhythm);
    return p;
  };
  e.assignments = [split, full_r](const Genome& g) {
    const loco::RhythmParams p = split(g);
    const auto r_all = full_r(g);
    const Genome r(r_all.begin(), r_all.end());
    return std::vector<std::string>{"rhythm.r=" + list_value(r), "rhythm.w_rg=" + list_value(flat(p.w_rg)),
                                    "rhythm.w_fr=" + list_value(flat(p.w_fr)), "rhythm.w_sr=" + list_value(flat(p.w_sr)),
                                    "rhythm.lambda_hl=" + node::format_value(node::ParamValue(p.lambda_hl)),
                                    "rhythm.eta_hl=" + node::format_value(node::ParamValue(p.eta_hl)),
                                    "rhythm.lambda_fl=" + node::format_value(node::ParamValue(p.lambda_fl)),
                                    "rhythm.eta_fl=" + node::format_value(node::ParamValue(p.eta_fl))};
  };
}

}  // namespace

Problem sweep_problem(const node::Params& base, const SweepProblemOptions& options) {
  if (!(options.to > options.from) || options.from < 0 || !(options.seconds > 0))
    throw std::invalid_argument("sweep: need 0 <= from < to and seconds > 0");
  const loco::LocomotionParams base_params = loco::checked_locomotion_params(base, "base");
  EpisodeProblem e;
  e.name = "sweep";
  if (options.fast_end) {
    if (!(base_params.speed_schedule.s_fast > 0))
      throw std::invalid_argument("sweep: fast_end needs a fast knot (speed_schedule.s_fast > 0) in the base file");
    e.description = "the gait order of Th. Fig. 3.15 over one S_STIM ramp, over the speed schedule's fast values";
    set_key_genome(e, base, fast_end_genes(stability_genes()));
  } else {
    e.description = "the gait order of Th. Fig. 3.15 over one S_STIM ramp, over r_1..r_23 and the G_STIM shape";
    set_rhythm_genome(e, base, base_params, options.swing_only);
  }
  SweepProblemOptions scored = options;  // a scenario's ramp lasts its duration
  if (!options.scenario.empty()) {
    const auto scenario = std::make_shared<const sim::Scenario>(sim::load_scenario(options.scenario));
    scored.seconds = scenario->duration;
    const auto robot = std::make_shared<const robot::RobotDescription>(robot::load_default_robot_description());
    e.scenarios = [options, scenario, robot](const loco::LocomotionParams& p) {
      std::vector<tools::EpisodeResult> out;
      for (std::size_t k = 0; k < std::max<std::size_t>(options.repeats, 1); ++k) {
        sim::Scenario s = *scenario;
        s.seed += k;
        tools::ScenarioWalkResult w = tools::run_scenario_walk(*robot, s, p);
        tools::EpisodeResult& r = out.emplace_back();
        r.gait = std::move(w.gait);
        r.fell = w.fell;
        r.fell_at = w.fell_at;
        r.diverged = w.diverged;
        r.time = w.time;
        r.sagittal = w.sagittal;
      }
      return out;
    };
  }
  e.episodes = [options](const loco::LocomotionParams& p) {
    std::vector<tools::EpisodeSpec> specs;
    if (options.guard_seconds > 0) {
      const tools::WorldSpec rough{tools::WorldKind::kRough, options.world.amplitude, 1};
      specs.push_back(constant_episode(rough, options.guard_seconds, options.guard_speed, p));
    }
    if (options.guard_injuries) {
      const tools::EpisodeSpec healthy = constant_episode({}, options.injury_seconds, loco::kTunedWalkStimulus, p);
      specs.push_back(healthy);
      append_injured_episodes(specs, healthy, 7.0, sim::InjuryMode::kWeak, 0.4);
    }
    if (!options.scenario.empty()) return specs;
    tools::EpisodeSpec spec;
    spec.world = options.world;
    spec.seconds = options.seconds;
    spec.stimulus = {options.from, (options.to - options.from) / options.seconds};
    spec.params = p;
    spec.stop_on_fall = true;
    spec.record_gait = true;
    std::vector<tools::EpisodeSpec> ramps{spec};
    for (std::size_t k = 1; k < options.repeats; ++k) {
      ramps.push_back(spec);
      ramps.back().world = {tools::WorldKind::kRough, options.repeat_amplitude, k};
    }
    specs.insert(specs.begin(), ramps.begin(), ramps.end());
    return specs;
  };
  e.fitness = [scored](const std::vector<tools::EpisodeResult>& r) { return sweep_fitness(r, scored); };
  if (options.quiet_below > 0) {
    e.penalty = [options](const loco::LocomotionParams& p) {
      return options.quiet_penalty * std::max(0.0, swing_afferent_peak(p.rhythm, options.quiet_below) - options.quiet_level);
    };
  }
  return make_episode_problem(std::move(e));
}

// --- stability (slow walking on rough ground) ------------------------------------------------

double stability_fitness(const std::vector<tools::EpisodeResult>& results,
                         const StabilityProblemOptions& o) {
  double f = 0;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const auto& r = results[i];
    if (i < o.episodes.size()) {
      const StabilityEpisode& ep = o.episodes[i];
      f += sigmoid_of(o.distance_scale * r.sagittal) + o.heading_weight * std::abs(r.heading_drift);
      f += fall_term(r, ep.seconds, o.fall_penalty);
      if (ep.min_speed > 0 && r.time > 0) f += o.speed_penalty * std::max(0.0, ep.min_speed - r.sagittal / r.time);
    } else if (o.injuries) {
      f += sigmoid_of(o.distance_scale * r.sagittal_since_injury) + std::abs(r.frontal_since_injury);
      f += fall_term(r, o.injuries->injury_time + o.injuries->seconds_after, o.fall_penalty);
    }
  }
  return f;
}

std::vector<KeyGene> stability_genes() {
  const auto all = [](const char* limb, std::initializer_list<const char*> muscles, const char* field) {
    std::vector<std::string> keys;
    for (const char* m : muscles) keys.push_back(std::string("muscles.") + limb + "." + m + "." + field);
    return keys;
  };
  return {
      {"g_va_fplus", 0, 2, {"reflex.hind.g_va_fplus"}},
      {"c_bfp_st", 0, 1, {"reflex.hind.c_bfp_st"}},
      {"g_bfp_f_st", 0, 6, {"reflex.hind.g_bfp_f_st"}},
      {"g_va_f", 0, 6, {"reflex.hind.g_va_f"}},
      {"g_bfa_f", 0, 6, {"reflex.hind.g_bfa_f"}},
      {"g_bfp_y", 0, 1.5, {"reflex.hind.g_bfp_y"}},
      {"g_ip_y", 0, 2, {"reflex.hind.g_ip_y"}},
      {"c_va", 0, 0.6, {"reflex.hind.c_va"}},
      {"g_va_y", 0, 1.5, {"reflex.hind.g_va_y"}},
      {"c_ee", 0, 1, {"reflex.fore.c_ee"}},
      {"g_sf_f", 0, 10, {"reflex.fore.g_sf_f"}},
      {"g_sf_fa", 0, 4, {"reflex.fore.g_sf_fa"}},
      {"g_ef_y", 0, 0.5, {"reflex.fore.g_ef_y"}},
      {"g_ee_y", 0, 0.5, {"reflex.fore.g_ee_y"}},
      {"hind_l_opt", 0.03, 0.1, all("hind", {"ip", "bfa", "bfp", "va"}, "l_opt")},
      {"fore_l_opt", 0.03, 0.1, all("fore", {"sf", "se", "ee", "ef"}, "l_opt")},
      {"bfp_r_knee", 0, 0.03, {"muscles.hind.bfp.r_knee"}},
      {"goal_stiffness", 3, 20, {"goal_stiffness"}},
      {"goal_damping", 0, 0.3, {"goal_damping"}},
      {"load_filter_time", 0, 0.05, {"load_filter_time"}},
      {"spikes_per_unit", 10, 35, {"pattern.spikes_per_unit"}},
      {"max_swing_time", 0.2, 0.6, {"max_swing_time"}},
      {"load_share", 0.15, 0.5, {"load_share"}},
  };
}

std::vector<KeyGene> scheduled_end_genes(std::vector<KeyGene> genes, const std::string& prefix) {
  for (KeyGene& g : genes)
    for (std::string& key : g.keys) key = prefix + key;
  return genes;
}

std::vector<KeyGene> slow_end_genes(std::vector<KeyGene> genes) {
  return scheduled_end_genes(std::move(genes), "speed_schedule.slow.");
}

std::vector<KeyGene> crawl_end_genes(std::vector<KeyGene> genes) {
  return scheduled_end_genes(std::move(genes), "speed_schedule.crawl.");
}

std::vector<KeyGene> fast_end_genes(std::vector<KeyGene> genes) {
  return scheduled_end_genes(std::move(genes), "speed_schedule.fast.");
}

Problem stability_problem(const node::Params& base, const StabilityProblemOptions& options,
                          std::vector<KeyGene> genes) {
  if (options.episodes.empty()) throw std::invalid_argument("stability: no episodes");
  EpisodeProblem e;
  e.name = "stability";
  e.description = "slow walking on rough ground and the flat walk, over the musculoskeletal layer (App. B)";
  set_key_genome(e, base, std::move(genes));
  e.episodes = [options](const loco::LocomotionParams& p) {
    std::vector<tools::EpisodeSpec> specs;
    for (const StabilityEpisode& ep : options.episodes) {
      specs.push_back(constant_episode(ep.world, ep.seconds, ep.speed, p));
    }
    if (const auto& inj = options.injuries) {
      append_injured_episodes(specs, constant_episode({}, inj->injury_time + inj->seconds_after, inj->speed, p),
                              inj->injury_time, sim::InjuryMode::kWeak, inj->factor);
    }
    return specs;
  };
  e.fitness = [options](const std::vector<tools::EpisodeResult>& r) { return stability_fitness(r, options); };
  return make_episode_problem(std::move(e));
}

// --- injury (Eq. 3.22) -----------------------------------------------------------------------

double injury_criteria_term(const tools::EpisodeResult& healthy, const tools::EpisodeResult& injured,
                            double min_share, double max_heading, double criterion_penalty) {
  return criterion_penalty *
         (std::max(0.0, min_share - distance_share(healthy, injured)) + std::max(0.0, std::abs(injured.heading_drift) - max_heading));
}

double injury_fitness(const std::vector<tools::EpisodeResult>& results, const InjuryProblemOptions& o) {
  double f = 0;
  if (o.criteria && !results.empty()) {
    const auto& healthy = results.front();
    f += fall_term(healthy, o.injury_time + o.seconds_after, o.fall_penalty);
    for (std::size_t i = 1; i < results.size(); ++i) {
      const auto& r = results[i];
      f += injury_criteria_term(healthy, r, o.min_share, o.max_heading, o.criterion_penalty) +
           0.1 * (1.0 - distance_share(healthy, r));
      f += fall_term(r, o.injury_time + o.seconds_after, o.fall_penalty);
    }
    return f;
  }
  for (const auto& r : results) {
    f += sigmoid_of(o.distance_scale * r.sagittal_since_injury) + std::abs(r.frontal_since_injury);
    f += fall_term(r, o.injury_time + o.seconds_after, o.fall_penalty);
  }
  return f;
}

Problem injury_problem(const node::Params& base, const InjuryProblemOptions& options) {
  const loco::LocomotionParams base_params = loco::checked_locomotion_params(base, "base");
  EpisodeProblem e;
  e.name = "injury";
  e.description = "Eq. 3.22 over the 16 w_NS,ij (Sec. 3.2.2.2), four single-leg injuries";
  Genome initial;
  for (std::size_t i = 0; i < loco::kLegs; ++i) {
    for (std::size_t j = 0; j < loco::kLegs; ++j) {
      e.genome.genes.push_back({std::string("w_ns_") + loco::kLegNames[i] + "_" + loco::kLegNames[j], -3, 3, false});
      initial.push_back(base_params.rhythm.w_ns[i][j]);
    }
  }
  // Scalar genes after the 16 w_NS, by parameter-file key; all act only while a nociceptor is
  // active.
  struct ScalarGene {
    const char* key;
    double lower, upper;
  };
  std::vector<ScalarGene> scalars;
  if (options.with_turning) {
    scalars.push_back({"turn_gain_injured", 0, 0.5});
    scalars.push_back({"turn_kp_injured", 0, 1.5});
    scalars.push_back({"turn_ki_injured", 0, 3});
  }
  if (options.with_g_stim) {
    scalars.push_back({"rhythm.nociceptor_lambda_hl", 0.5, 6});
    scalars.push_back({"rhythm.nociceptor_eta_hl", -2, 8});
    scalars.push_back({"rhythm.nociceptor_lambda_fl", 0.5, 6});
    scalars.push_back({"rhythm.nociceptor_eta_fl", -2, 8});
  }
  loco::LocomotionParams start = base_params;
  for (const ScalarGene& g : scalars) {
    const std::string key = g.key;
    e.genome.genes.push_back({key.starts_with("rhythm.") ? key.substr(7) : key, g.lower, g.upper, false});
    initial.push_back(*loco::scalar_field(start, key));
  }
  e.initial = initial;
  e.base = base;
  e.params = [base_params, scalars](const Genome& g) {
    loco::LocomotionParams p = base_params;
    for (std::size_t k = 0; k < 16; ++k) p.rhythm.w_ns[k / 4][k % 4] = g[k];
    for (std::size_t k = 0; k < scalars.size(); ++k) *loco::scalar_field(p, scalars[k].key) = g[16 + k];
    return p;
  };
  e.episodes = [options](const loco::LocomotionParams& p) {
    std::vector<tools::EpisodeSpec> specs;
    const tools::EpisodeSpec healthy =
        constant_episode(options.world, options.injury_time + options.seconds_after, options.speed, p);
    if (options.criteria) specs.push_back(healthy);
    append_injured_episodes(specs, healthy, options.injury_time, options.mode, options.factor);
    return specs;
  };
  e.fitness = [options](const std::vector<tools::EpisodeResult>& r) { return injury_fitness(r, options); };
  e.assignments = [scalars](const Genome& g) {
    std::vector<std::string> out{"rhythm.w_ns=" + list_value(Genome(g.begin(), g.begin() + 16))};
    for (std::size_t k = 0; k < scalars.size(); ++k)
      out.push_back(std::string(scalars[k].key) + "=" + node::format_value(node::ParamValue(g[16 + k])));
    return out;
  };
  return make_episode_problem(std::move(e));
}

}  // namespace felis::optimize
