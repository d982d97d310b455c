// The locomotion problems of Th. 3.2.2 (SPEC §6.5), each a genome over locomotion parameters,
// a set of closed-loop episodes (tools/locomotion_episode) and a fitness over their results;
// tools/optimize/README.md gives the readings of Eq. 3.21 and 3.22.
//
//   gait    Eq. 3.21 over r_1..r_23 of Th. Table 3.2 (w_RG, w_FR, w_SR): six S_STIM values,
//           1000 ticks (5 s) each
//   injury  Eq. 3.22 over the 16 w_NS,ij (Sec. 3.2.2.2): four episodes, one leg injured in each
//
// A new problem: fill an EpisodeProblem (genome, genome -> params, params -> episodes, results ->
// fitness, genome -> parameter-file assignments) and call make_episode_problem().
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "felis/locomotion/controller.h"
#include "felis/node/params.h"
#include "felis/optimize/problem.h"
#include "felis/tools/locomotion_episode.h"

namespace felis::optimize {

struct EpisodeProblem {
  std::string name, description;
  GenomeSpec genome;
  std::optional<Genome> initial;
  // May throw std::invalid_argument (invalid parameters): the genome gets invalid_fitness.
  std::function<locomotion::LocomotionParams(const Genome&)> params;
  std::function<std::vector<tools::EpisodeSpec>(const locomotion::LocomotionParams&)> episodes;
  std::function<double(const std::vector<tools::EpisodeResult>&)> fitness;
  // Optional: runs of scenario files (tools/scenario_walk.h, through the sensor models); their
  // results come first, before those of `episodes`.
  std::function<std::vector<tools::EpisodeResult>(const locomotion::LocomotionParams&)> scenarios;
  // Optional: a term of the parameters alone, added to the fitness (a soft constraint).
  std::function<double(const locomotion::LocomotionParams&)> penalty;
  // "key=value" assignments (node::with_overrides) that put a genome into the base file.
  std::function<std::vector<std::string>(const Genome&)> assignments;
  node::Params base;  // the base parameter file (node::Params of locomotion_param_schema())
  double invalid_fitness = 1e9;
};
// Evaluators run the episodes on their own tools::EpisodeRunner (plant, controller).
Problem make_episode_problem(EpisodeProblem problem);

// The base parameter file: empty path = the built-in defaults. Throws node::ConfigError.
node::Params load_base_params(const std::string& path);

// Fall penalty of both problems: an episode that falls at t_fall of T seconds adds
// fall_penalty (1 - 0.5 t_fall / T) (later falls are better; the episode stops at the fall).
double fall_term(const tools::EpisodeResult& r, double seconds, double fall_penalty);

struct GaitProblemOptions {
  std::vector<double> speeds = {1.0, 1.5, 2.0, 2.5, 3.0, 3.5};  // S_STIM per episode
  double episode_seconds = 5.0;  // 1000 ticks of 5 ms (Th. 3.2.2.1)
  tools::WorldSpec world;
  double distance_scale = 10.0;  // 1/m: d_i in the sigmoids of Eq. 3.21 (README)
  double accel_weight = 0.1;     // s^2/m: weight of the mean |torso acceleration| term
  double fall_penalty = 10.0;
};
// Eq. 3.21 as read in the README: Σ_{i=1..5} 1 / (1 + exp(k (d_{i+1} - d_i))) + w mean|α| +
// falls; d_i the sagittal distance of episode i (S_STIM ascending), mean|α| over all episodes.
double gait_fitness(const std::vector<tools::EpisodeResult>& results, const GaitProblemOptions& o);
Problem gait_problem(const node::Params& base, const GaitProblemOptions& options);

struct InjuryProblemOptions {
  double speed = 2.0;            // S_STIM (the tuned walk)
  double injury_time = 1.0;      // s of healthy walking before the injury
  double seconds_after = 5.0;    // s after it (1000 ticks)
  sim::InjuryMode mode = sim::InjuryMode::kWeak;
  double factor = 0.3;           // torque limit of the weak leg
  tools::WorldSpec world;
  double distance_scale = 1.0;   // 1/m: d^SAG in the sigmoid of Eq. 3.22 (README)
  double fall_penalty = 10.0;
  // Also the heading hold of the injured robot (turn_gain_injured, turn_kp_injured,
  // turn_ki_injured; not in the thesis) as genes.
  bool with_turning = false;
  // Also the nociceptor term's G_STIM shape (rhythm.nociceptor_lambda_hl, _eta_hl, _lambda_fl,
  // _eta_fl; reading 17 of the locomotion README) as genes.
  bool with_g_stim = false;
  // Score the acceptance criteria instead of Eq. 3.22: a healthy run first, then each injured
  // leg adds criterion_penalty per unit of distance share below min_share and per rad of
  // heading drift beyond max_heading, plus (1 - share) / 10 (more distance is better) and falls.
  bool criteria = false;
  double min_share = 0.65;
  double max_heading = 0.15;
  double criterion_penalty = 10.0;
};
// The injury criteria term of one injured run against the healthy one (see criteria above).
double injury_criteria_term(const tools::EpisodeResult& healthy, const tools::EpisodeResult& injured,
                            double min_share, double max_heading, double criterion_penalty);
// Σ over the four injured legs of Eq. 3.22 as read in the README:
// 1 / (1 + exp(k d^SAG)) + |d^FRO| + falls, distances from the injury on.
double injury_fitness(const std::vector<tools::EpisodeResult>& results, const InjuryProblemOptions& o);
Problem injury_problem(const node::Params& base, const InjuryProblemOptions& options);

struct SweepProblemOptions {
  double from = 1.0, to = 5.0;     // S_STIM ramped linearly over the episode
  double seconds = 24.0;           // episode length (Th. 3.2.3.1 ramps 0..5 over 30 s)
  tools::WorldSpec world;
  std::size_t min_strides = 2;     // segments with fewer strides do not count
  double distance_weight = 0.05;   // 1/m: reward for forward distance (ties between orders)
  double fall_penalty = 10.0;
  // Only the swing-afferent weights r_16..r_23 (w_SR) and the G_STIM shape vary; r_1..r_15 (the
  // RG coupling and the force feedback) stay those of the base file.
  bool swing_only = false;
  // The genes are instead the speed schedule's fast values (fast_end_genes(stability_genes()));
  // the base file must have a fast knot (speed_schedule.s_fast > 0). The rhythm stays the base's.
  bool fast_end = false;
  // > 0: also a guard episode of this many seconds at S_STIM guard_speed on rough ground
  // (terrain seed 1), whose fall adds fall_penalty, so the sweep does not cost slow walking.
  double guard_seconds = 0;
  double guard_speed = 1.0;
  // Ramp episodes: the first on `world`, the others on rough ground of repeat_amplitude (terrain
  // seeds 1, 2, ...); the order score is their mean, so the sequence must survive small
  // disturbances (the sensor models of `felis sim run` are one).
  std::size_t repeats = 1;
  bool require_four = false;  // also score walk, amble, pace, trot in order (sweep_fitness)
  double amble_weight = 10.0;  // with require_four: weight of amble_gap
  double repeat_amplitude = 0.005;
  // Non-empty: the ramps are this scenario file (e.g. simulation/scenarios/gait_sweep.yaml, its
  // walking provision the ramp; from, to and seconds unused) run as `felis sim run --motion
  // locomotion` runs it, through the sensor models, `repeats` times with seeds seed, seed + 1, ...
  std::string scenario;
  // > 0: the swing afferents stay quiet up to this S_STIM, where the tuned walk, slow walking and
  // the injury compensation live: each unit of swing_afferent_peak above quiet_level adds
  // quiet_penalty.
  double quiet_below = 0;
  double quiet_level = 0.02;
  double quiet_penalty = 10.0;
  // Also the walk and injury criteria (issue #5's protocol): a healthy run at S_STIM 2 for
  // injury_seconds, then each leg weakened to 40 % at 7 s. Each adds fall_penalty for a fall,
  // criterion_penalty per m/s the healthy run is below min_speed, per unit of distance share an
  // injured run keeps below min_share of the healthy distance and per rad its heading drift
  // exceeds max_heading.
  bool guard_injuries = false;
  double injury_seconds = 30.0;
  double min_speed = 0.25;
  double min_share = 0.6;
  double max_heading = 0.2;
  double criterion_penalty = 10.0;
};
// The largest swing-afferent input of Eq. 3.17 any RG neuron receives at S_STIM in [0, s_max]
// with every leg in swing: max_i Σ_j |G_STIM,j(S) w_SR,ij|.
double swing_afferent_peak(const locomotion::RhythmParams& rhythm, double s_max);
// The gait sequence of Th. Fig. 3.15 over one S_STIM ramp: walk, amble, pace, symmetrical walk,
// trot. The longest subsequence of that order among the segment labels (gait tool, segments of
// at least min_strides strides), 0..5.
std::size_t gait_order_score(const gait::GaitAnalysis& gait, std::size_t min_strides);
// The same over walk, amble, pace, trot (the symmetrical walk optional, as issue #5 words it),
// 0..4.
std::size_t required_gait_order_score(const gait::GaitAnalysis& gait, std::size_t min_strides);
// How far the ramp is from an amble, continuously: among the strides from the first walk segment
// (of min_strides) to the first pace segment after it, the least over min_strides consecutive
// walk or amble strides of their largest mean duty factor, minus walk_duty (Hildebrand's 0.5);
// 0 once such strides amble (an amble segment), 1 - walk_duty without a walk segment or such
// strides.
double amble_gap(const gait::GaitAnalysis& gait, std::size_t min_strides, double walk_duty = 0.5);
// (5 - gait_order_score) - distance_weight d + falls, with require_four also + (4 -
// required_gait_order_score) + amble_weight amble_gap: lower is a longer sequence in order.
double sweep_fitness(const std::vector<tools::EpisodeResult>& results, const SweepProblemOptions& o);
// Genome: r_1..r_23 (as gait) and the G_STIM shape (λ_HL, η_HL, λ_FL, η_FL of Eq. 3.17), which
// makes the swing feedback change with S_STIM; or (fast_end) the speed schedule's fast values.
Problem sweep_problem(const node::Params& base, const SweepProblemOptions& options);

struct StabilityEpisode {
  double speed = 1.0;       // S_STIM
  double seconds = 20.0;
  tools::WorldSpec world;
  double min_speed = 0;     // m/s: each m/s of forward speed below it adds speed_penalty
};
// Four more episodes, one leg weakened in each (as the injury problem), scored by Eq. 3.22.
struct StabilityInjuries {
  double speed = 2.0;
  double injury_time = 5.0;
  double seconds_after = 10.0;
  double factor = 0.4;
};
struct StabilityProblemOptions {
  // Slow walking on rough ground (the hardest case of SPEC §6.4) and the tuned walk on flat.
  std::vector<StabilityEpisode> episodes = {
      {0.5, 20.0, {tools::WorldKind::kRough, 0.02, 1}},
      {0.5, 20.0, {tools::WorldKind::kRough, 0.02, 2}},
      {1.0, 10.0, {tools::WorldKind::kFlat, 0.02, 1}}};
  double distance_scale = 1.0;   // 1/m: 1 / (1 + exp(k d^SAG)) per episode
  double heading_weight = 0.2;   // 1/rad: weight of |heading drift|
  double fall_penalty = 10.0;
  double speed_penalty = 10.0;   // per m/s below an episode's min_speed
  std::optional<StabilityInjuries> injuries;
};
// Σ over the episodes of 1 / (1 + exp(k d^SAG)) + w |heading drift| + falls + speed shortfall,
// then (with injuries) Eq. 3.22's terms of the four injured episodes.
double stability_fitness(const std::vector<tools::EpisodeResult>& results,
                         const StabilityProblemOptions& o);
// A gene of the stability problem: one value put into every key listed (parameter-file keys).
struct KeyGene {
  std::string name;
  double lower = 0, upper = 1;
  std::vector<std::string> keys;
};
// The musculoskeletal layer the thesis optimizes with Table B.1 (stance and swing gains, App. B)
// plus the model constants it does not give (muscle l_opt, virtual joint stiffness, PF spike
// scale, swing time limits): stability_genes() lists them with their bounds.
std::vector<KeyGene> stability_genes();
// The same genes on the speed schedule's slow end (speed_schedule.slow.<key>, README reading 16
// of services/micro/locomotion): what slow walking runs on; or on its crawl end
// (speed_schedule.crawl.<key>, reading 18); or on its fast end (speed_schedule.fast.<key>,
// reading 19).
std::vector<KeyGene> slow_end_genes(std::vector<KeyGene> genes);
std::vector<KeyGene> crawl_end_genes(std::vector<KeyGene> genes);
std::vector<KeyGene> fast_end_genes(std::vector<KeyGene> genes);
Problem stability_problem(const node::Params& base, const StabilityProblemOptions& options,
                          std::vector<KeyGene> genes = stability_genes());

// Inverse of locomotion::rhythm_params_from_r: the r_1..r_23 that give these w_RG, w_FR, w_SR
// exactly, if any (nullopt when the matrices do not follow Table 3.2's structure).
std::optional<std::array<double, 23>> r_from_rhythm_params(const locomotion::RhythmParams& params);

}  // namespace felis::optimize
