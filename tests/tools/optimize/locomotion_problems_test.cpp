// tools/optimize locomotion problems: the readings of Eq. 3.21 / 3.22, the Table 3.2 genome and
// its parameter file, short real evaluations.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <unistd.h>

#include "felis/locomotion/config.h"
#include "felis/optimize/locomotion_problems.h"

namespace opt = felis::optimize;
namespace loco = felis::locomotion;
using felis::tools::EpisodeResult;

namespace {

std::vector<EpisodeResult> with_distances(const std::vector<double>& d, double accel = 5.0) {
  std::vector<EpisodeResult> out;
  for (double x : d) {
    EpisodeResult r;
    r.sagittal = x;
    r.mean_acceleration = accel;
    r.time = 5.0;
    out.push_back(r);
  }
  return out;
}

}  // namespace

TEST(GaitFitness, RewardsDistanceRisingWithTheSpeedStimulus) {
  const opt::GaitProblemOptions o;
  const double rising = opt::gait_fitness(with_distances({0.2, 0.4, 0.6, 0.8, 1.0, 1.2}), o);
  const double flat = opt::gait_fitness(with_distances({0.5, 0.5, 0.5, 0.5, 0.5, 0.5}), o);
  const double falling = opt::gait_fitness(with_distances({1.2, 1.0, 0.8, 0.6, 0.4, 0.2}), o);
  EXPECT_LT(rising, flat);
  EXPECT_LT(flat, falling);
  EXPECT_NEAR(flat, 5 * 0.5 + o.accel_weight * 5.0, 1e-12);
}

TEST(GaitFitness, PenalizesTorsoAccelerationAndFallsEarlierFallsMore) {
  const opt::GaitProblemOptions o;
  const auto calm = with_distances({0.2, 0.4, 0.6, 0.8, 1.0, 1.2}, 2.0);
  const auto shaky = with_distances({0.2, 0.4, 0.6, 0.8, 1.0, 1.2}, 8.0);
  EXPECT_LT(opt::gait_fitness(calm, o), opt::gait_fitness(shaky, o));
  auto late = calm, early = calm;
  late[2].fell = true;
  late[2].fell_at = 4.0;
  early[2].fell = true;
  early[2].fell_at = 0.5;
  EXPECT_GT(opt::gait_fitness(late, o), opt::gait_fitness(calm, o) + 0.5 * o.fall_penalty - 1e-9);
  EXPECT_GT(opt::gait_fitness(early, o), opt::gait_fitness(late, o));
}

TEST(InjuryFitness, RewardsWalkingStraightAheadAfterTheInjury) {
  const opt::InjuryProblemOptions o;
  const auto step = [](double sag, double fro) {
    EpisodeResult r;
    r.injured = true;
    r.sagittal_since_injury = sag;
    r.frontal_since_injury = fro;
    r.time = 6.0;
    return std::vector<EpisodeResult>(4, r);
  };
  EXPECT_LT(opt::injury_fitness(step(1.0, 0.0), o), opt::injury_fitness(step(0.2, 0.0), o));
  EXPECT_LT(opt::injury_fitness(step(1.0, 0.0), o), opt::injury_fitness(step(1.0, 0.3), o));
  EXPECT_NEAR(opt::injury_fitness(step(0.0, -0.25), o), 4 * (0.5 + 0.25), 1e-12);
}

TEST(GaitProblem, TableThreeTwoGenomeStartsFromTheDefaultCoupling) {
  const opt::Problem p = opt::gait_problem(opt::load_base_params(""), opt::GaitProblemOptions{});
  ASSERT_EQ(p.genome.size(), 23u);
  EXPECT_TRUE(p.genome.genes[0].integer);
  EXPECT_EQ(p.genome.genes[0].lower, 1);
  EXPECT_EQ(p.genome.genes[0].upper, 6);
  ASSERT_TRUE(p.initial.has_value());
  // Any r that rebuilds the default matrices (r_1 is not unique when weights coincide).
  std::array<double, 23> r{};
  std::copy(p.initial->begin(), p.initial->end(), r.begin());
  const loco::RhythmParams back = loco::rhythm_params_from_r(r, loco::default_rhythm_params());
  EXPECT_EQ(back.w_rg, loco::default_rhythm_params().w_rg);
  EXPECT_EQ(back.w_fr, loco::default_rhythm_params().w_fr);
  EXPECT_EQ(back.w_sr, loco::default_rhythm_params().w_sr);
}

TEST(GaitProblem, ResultFileLoadsBackAsTheEvaluatedParameters) {
  const opt::Problem p = opt::gait_problem(opt::load_base_params(""), opt::GaitProblemOptions{});
  opt::Genome g(23);
  for (std::size_t k = 0; k < 23; ++k) g[k] = k == 0 ? 5 : 0.1 * static_cast<double>(k) - 0.7;
  const loco::LocomotionParams loaded = loco::locomotion_params_from_string(p.result_yaml(g), "result");
  std::array<double, 23> r{};
  std::copy(g.begin(), g.end(), r.begin());
  const loco::RhythmParams expected = loco::rhythm_params_from_r(r, loco::default_rhythm_params());
  EXPECT_EQ(loaded.rhythm.w_rg, expected.w_rg);
  EXPECT_EQ(loaded.rhythm.w_fr, expected.w_fr);
  EXPECT_EQ(loaded.rhythm.w_sr, expected.w_sr);
  EXPECT_EQ(loaded.goal_stiffness, loco::LocomotionParams{}.goal_stiffness);
}

TEST(InjuryProblem, SixteenNociceptorWeightsIntoTheBaseFile) {
  const opt::Problem p = opt::injury_problem(opt::load_base_params(""), opt::InjuryProblemOptions{});
  ASSERT_EQ(p.genome.size(), 16u);
  EXPECT_EQ(p.genome.genes[1].name, "w_ns_lf_rf");
  ASSERT_TRUE(p.initial.has_value());
  opt::Genome defaults;  // the base file's w_NS, row by row
  for (const auto& row : loco::default_rhythm_params().w_ns) defaults.insert(defaults.end(), row.begin(), row.end());
  EXPECT_EQ(*p.initial, defaults);
  opt::Genome g(16);
  for (std::size_t k = 0; k < 16; ++k) g[k] = 0.25 * static_cast<double>(k) - 2;
  const loco::LocomotionParams loaded = loco::locomotion_params_from_string(p.result_yaml(g), "result");
  for (std::size_t k = 0; k < 16; ++k) EXPECT_EQ(loaded.rhythm.w_ns[k / 4][k % 4], g[k]);
  EXPECT_EQ(loaded.rhythm.w_rg, loco::default_rhythm_params().w_rg);
}

TEST(GaitProblem, ShortEvaluationIsFiniteAndDeterministic) {
  opt::GaitProblemOptions o;
  o.speeds = {0.8, 1.2};
  o.episode_seconds = 0.5;
  const opt::Problem p = opt::gait_problem(opt::load_base_params(""), o);
  auto a = p.make_evaluator(), b = p.make_evaluator();
  const double fa = a->evaluate(*p.initial);
  EXPECT_TRUE(std::isfinite(fa));
  EXPECT_EQ(fa, b->evaluate(*p.initial));
  EXPECT_EQ(fa, a->evaluate(*p.initial));  // the evaluator's cached plant leaves no trace
}

TEST(InjuryProblem, ShortEvaluationIsFinite) {
  opt::InjuryProblemOptions o;
  o.injury_time = 0.2;
  o.seconds_after = 0.3;
  const opt::Problem p = opt::injury_problem(opt::load_base_params(""), o);
  const double f = p.make_evaluator()->evaluate(*p.initial);
  EXPECT_TRUE(std::isfinite(f));
  EXPECT_GT(f, 0.0);
}

namespace {

felis::gait::GaitAnalysis segments(const std::vector<std::pair<felis::gait::GaitLabel, std::size_t>>& labels) {
  felis::gait::GaitAnalysis a;
  double t = 0;
  for (const auto& [label, strides] : labels) {
    a.segments.push_back({t, t + 1.0, label, strides});
    t += 1.0;
  }
  return a;
}

}  // namespace

TEST(SweepFitness, CountsTheLongestRunOfTheThesisGaitOrderAmongLongEnoughSegments) {
  using L = felis::gait::GaitLabel;
  EXPECT_EQ(opt::gait_order_score(segments({}), 2), 0u);
  EXPECT_EQ(opt::gait_order_score(segments({{L::kWalk, 5}, {L::kAmble, 3}, {L::kPace, 2}, {L::kSymmetricalWalk, 4},
                                            {L::kTrot, 6}}),
                                  2),
            5u);
  // Out of order and repeated labels count once each, in order only.
  EXPECT_EQ(opt::gait_order_score(segments({{L::kTrot, 5}, {L::kWalk, 5}, {L::kPace, 5}, {L::kWalk, 5}, {L::kTrot, 5}}), 2),
            3u);
  EXPECT_EQ(opt::gait_order_score(segments({{L::kPace, 5}, {L::kAmble, 5}, {L::kWalk, 5}}), 2), 1u);
  // A one-stride segment is noise.
  EXPECT_EQ(opt::gait_order_score(segments({{L::kWalk, 5}, {L::kAmble, 1}, {L::kTrot, 5}}), 2), 2u);
  // Fitness: lower for a longer ordered sequence; a fall costs more than any order.
  opt::SweepProblemOptions o;
  EpisodeResult good, bad;
  good.gait = segments({{L::kWalk, 5}, {L::kPace, 5}, {L::kTrot, 5}});
  bad.gait = segments({{L::kWalk, 5}});
  good.sagittal = bad.sagittal = 2.0;
  good.time = bad.time = o.seconds;
  EXPECT_LT(opt::sweep_fitness({good}, o), opt::sweep_fitness({bad}, o));
  EpisodeResult fallen = good;
  fallen.fell = true;
  fallen.fell_at = o.seconds - 1;
  EXPECT_GT(opt::sweep_fitness({fallen}, o), opt::sweep_fitness({bad}, o));
}

TEST(SweepFitness, RequiredOrderLeavesOutOnlyTheSymmetricalWalk) {
  using L = felis::gait::GaitLabel;
  const auto without_amble = segments({{L::kWalk, 5}, {L::kPace, 5}, {L::kSymmetricalWalk, 5}, {L::kTrot, 5}});
  const auto without_symmetrical = segments({{L::kWalk, 5}, {L::kAmble, 5}, {L::kPace, 5}, {L::kTrot, 5}});
  EXPECT_EQ(opt::gait_order_score(without_amble, 2), 4u);
  EXPECT_EQ(opt::required_gait_order_score(without_amble, 2), 3u);
  EXPECT_EQ(opt::gait_order_score(without_symmetrical, 2), 4u);
  EXPECT_EQ(opt::required_gait_order_score(without_symmetrical, 2), 4u);
  opt::SweepProblemOptions o;
  EpisodeResult a, b;
  a.gait = without_amble;
  b.gait = without_symmetrical;
  a.time = b.time = o.seconds;
  EXPECT_EQ(opt::sweep_fitness({a}, o), opt::sweep_fitness({b}, o));
  o.require_four = true;
  EXPECT_LT(opt::sweep_fitness({b}, o), opt::sweep_fitness({a}, o));
}

TEST(SweepFitness, AmbleGapIsTheLeastDutyAboveAHalfOfTwoWalkStridesBeforeThePace) {
  using L = felis::gait::GaitLabel;
  felis::gait::GaitAnalysis a = segments({{L::kWalk, 4}, {L::kPace, 2}, {L::kWalk, 2}});
  a.segments[0].t1 = 4, a.segments[1].t0 = 4, a.segments[1].t1 = 6, a.segments[2].t0 = 6, a.segments[2].t1 = 8;
  const std::vector<std::pair<L, double>> strides = {{L::kWalk, 0.6}, {L::kWalk, 0.55}, {L::kWalk, 0.53}, {L::kWalk, 0.58},
                                                     {L::kPace, 0.4}, {L::kPace, 0.4}, {L::kAmble, 0.4}, {L::kAmble, 0.4}};
  for (std::size_t k = 0; k < strides.size(); ++k) {
    felis::gait::Stride& st = a.strides.emplace_back();
    st.t0 = static_cast<double>(k), st.t1 = static_cast<double>(k + 1);
    st.label = strides[k].first;
    st.duty_mean = strides[k].second;
  }
  // The two strides 0.55, 0.53; the amble after the pace does not count.
  EXPECT_NEAR(opt::amble_gap(a, 2), 0.05, 1e-12);
  felis::gait::GaitAnalysis closer = a;
  closer.strides[1].duty_mean = 0.52;  // now 0.52, 0.53
  EXPECT_NEAR(opt::amble_gap(closer, 2), 0.03, 1e-12);
  felis::gait::GaitAnalysis ambling = a;
  ambling.strides[1].duty_mean = 0.48;
  ambling.strides[1].label = L::kAmble;
  ambling.strides[2].duty_mean = 0.45;
  EXPECT_EQ(opt::amble_gap(ambling, 2), 0.0);
  EXPECT_EQ(opt::amble_gap(segments({{L::kPace, 4}}), 2), 0.5);  // no walk

  opt::SweepProblemOptions o;
  o.require_four = true;
  EpisodeResult far, near;
  far.gait = a;
  near.gait = closer;
  far.time = near.time = o.seconds;
  EXPECT_NEAR(opt::sweep_fitness({far}, o) - opt::sweep_fitness({near}, o), o.amble_weight * 0.02, 1e-12);
  o.require_four = false;
  EXPECT_EQ(opt::sweep_fitness({far}, o), opt::sweep_fitness({near}, o));
}

TEST(SweepProblem, GenomeIsTableThreeTwoPlusTheGStimShapeAndItsFileLoadsBack) {
  const opt::Problem p = opt::sweep_problem(opt::load_base_params(""), opt::SweepProblemOptions{});
  ASSERT_EQ(p.genome.size(), 27u);
  EXPECT_EQ(p.genome.genes[23].name, "lambda_hl");
  ASSERT_TRUE(p.initial.has_value());
  opt::Genome g = *p.initial;
  g[23] = 3.0123456789012345, g[26] = 0.5;
  const loco::LocomotionParams loaded = loco::locomotion_params_from_string(p.result_yaml(g), "result");
  EXPECT_EQ(loaded.rhythm.lambda_hl, g[23]);  // every digit
  EXPECT_DOUBLE_EQ(loaded.rhythm.eta_fl, 0.5);
  EXPECT_EQ(loaded.rhythm.w_rg, loco::default_rhythm_params().w_rg);
  opt::SweepProblemOptions shorter;
  shorter.seconds = 0.5;
  const opt::Problem q = opt::sweep_problem(opt::load_base_params(""), shorter);
  EXPECT_TRUE(std::isfinite(q.make_evaluator()->evaluate(*q.initial)));
}

TEST(StabilityFitness, RewardsDistanceAndAStraightHeadingAndPenalizesFalls) {
  opt::StabilityProblemOptions o;
  o.episodes = {{0.5, 10.0, {}}, {1.0, 10.0, {}}};
  std::vector<EpisodeResult> r = with_distances({2.0, 3.0});
  const double f = opt::stability_fitness(r, o);
  EXPECT_NEAR(f, 1 / (1 + std::exp(2.0)) + 1 / (1 + std::exp(3.0)), 1e-12);
  r[0].heading_drift = -0.5;
  EXPECT_NEAR(opt::stability_fitness(r, o) - f, 0.2 * 0.5, 1e-12);
  r[1].fell = true;
  r[1].fell_at = 5.0;
  EXPECT_NEAR(opt::stability_fitness(r, o) - f, 0.1 + 10.0 * 0.75, 1e-12);
}

TEST(StabilityFitness, SpeedShortfallAndInjuredEpisodesCount) {
  opt::StabilityProblemOptions o;
  o.episodes = {{1.0, 10.0, {}, 0.2}};
  std::vector<EpisodeResult> r = with_distances({1.0});  // 1 m in 5 s: 0.2 m/s
  const double at_speed = opt::stability_fitness(r, o);
  r[0].sagittal = 0.5;                                   // 0.1 m/s
  EXPECT_NEAR(opt::stability_fitness(r, o) - at_speed,
              1 / (1 + std::exp(0.5)) - 1 / (1 + std::exp(1.0)) + 10.0 * 0.1, 1e-12);
  o.injuries = opt::StabilityInjuries{};
  EpisodeResult injured;
  injured.sagittal_since_injury = 2.0;
  injured.frontal_since_injury = -0.3;
  r.push_back(injured);
  const double base = opt::stability_fitness({r[0]}, o);
  EXPECT_NEAR(opt::stability_fitness(r, o) - base, 1 / (1 + std::exp(2.0)) + 0.3, 1e-12);  // Eq. 3.22
  const opt::Problem p = opt::stability_problem(opt::load_base_params(""), o);
  EXPECT_EQ(p.name, "stability");
}

TEST(StabilityProblem, KeyGenesStartFromTheBaseAndFillEveryKeyOfTheResultFile) {
  const opt::Problem p = opt::stability_problem(opt::load_base_params(""), opt::StabilityProblemOptions{});
  const auto genes = opt::stability_genes();
  ASSERT_EQ(p.genome.size(), genes.size());
  ASSERT_TRUE(p.initial.has_value());
  const loco::LocomotionParams d;
  std::size_t hind_l_opt = genes.size(), va_fplus = genes.size();
  for (std::size_t k = 0; k < genes.size(); ++k) {
    if (genes[k].name == "hind_l_opt") hind_l_opt = k;
    if (genes[k].name == "g_va_fplus") va_fplus = k;
  }
  ASSERT_LT(hind_l_opt, genes.size());
  ASSERT_LT(va_fplus, genes.size());
  EXPECT_EQ((*p.initial)[va_fplus], d.reflex.hind.g_va_fplus);
  opt::Genome g = *p.initial;
  g[hind_l_opt] = 0.0456;
  const loco::LocomotionParams loaded = loco::locomotion_params_from_string(p.result_yaml(g), "result");
  for (const auto& m : loaded.limb.hind) EXPECT_EQ(m.muscle.l_opt, 0.0456);
  EXPECT_EQ(loaded.limb.fore[loco::kSf].muscle.l_opt, d.limb.fore[loco::kSf].muscle.l_opt);
  opt::StabilityProblemOptions shorter;
  shorter.episodes = {{0.5, 0.3, {felis::tools::WorldKind::kRough, 0.02, 1, 10.0}}};
  const opt::Problem q = opt::stability_problem(opt::load_base_params(""), shorter);
  EXPECT_TRUE(std::isfinite(q.make_evaluator()->evaluate(*q.initial)));
}

namespace {

void expect_scheduled_end_genes(const std::vector<opt::KeyGene>& genes, const std::string& key,
                                loco::LocomotionParams (*end)(const loco::LocomotionParams&)) {
  const opt::Problem p = opt::stability_problem(opt::load_base_params(""), opt::StabilityProblemOptions{}, genes);
  const loco::LocomotionParams d;
  std::size_t damping = genes.size();
  for (std::size_t k = 0; k < genes.size(); ++k)
    if (genes[k].name == "goal_damping") damping = k;
  ASSERT_LT(damping, genes.size());
  EXPECT_EQ(genes[damping].keys.front(), key);
  EXPECT_EQ((*p.initial)[damping], end(d).goal_damping);
  opt::Genome g = *p.initial;
  g[damping] = 0.123;
  const loco::LocomotionParams loaded = loco::locomotion_params_from_string(p.result_yaml(g), "result");
  EXPECT_EQ(end(loaded).goal_damping, 0.123);
  EXPECT_EQ(loaded.goal_damping, d.goal_damping);  // the base value stays
}

}  // namespace

TEST(StabilityProblem, SlowEndGenesStartFromAndFillTheSpeedSchedulesSlowValues) {
  expect_scheduled_end_genes(opt::slow_end_genes(opt::stability_genes()), "speed_schedule.slow.goal_damping",
                             &loco::slow_end);
}

TEST(StabilityProblem, CrawlEndGenesStartFromAndFillTheSpeedSchedulesCrawlValues) {
  expect_scheduled_end_genes(opt::crawl_end_genes(opt::stability_genes()), "speed_schedule.crawl.goal_damping",
                             &loco::crawl_end);
  const loco::LocomotionParams d;
  EXPECT_NE(loco::crawl_end(d).goal_damping, loco::slow_end(d).goal_damping);
}

TEST(StabilityProblem, FastEndGenesStartFromAndFillTheSpeedSchedulesFastValues) {
  expect_scheduled_end_genes(opt::fast_end_genes(opt::stability_genes()), "speed_schedule.fast.goal_damping",
                             &loco::fast_end);
}

TEST(SweepProblem, FastEndVariesTheFastValuesOfABaseWithAFastKnot) {
  opt::SweepProblemOptions o;
  o.fast_end = true;
  const auto schema = loco::locomotion_param_schema();
  try {
    opt::sweep_problem(felis::node::with_overrides(schema, opt::load_base_params(""), {"speed_schedule.s_fast=0"}), o);
    ADD_FAILURE() << "accepted a base without a fast knot";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("speed_schedule.s_fast"), std::string::npos) << e.what();
  }
  const felis::node::Params base = felis::node::with_overrides(schema, opt::load_base_params(""), {"speed_schedule.s_fast=3.5"});
  const opt::Problem p = opt::sweep_problem(base, o);
  ASSERT_EQ(p.genome.size(), opt::stability_genes().size());
  opt::Genome g = *p.initial;
  g[0] = 0.25;
  const loco::LocomotionParams loaded = loco::locomotion_params_from_string(p.result_yaml(g), "result");
  EXPECT_EQ(loaded.speed_schedule.s_fast, 3.5);
  EXPECT_EQ(loco::fast_end(loaded).reflex.hind.g_va_fplus, 0.25);  // gene 0
  EXPECT_EQ(loaded.reflex.hind.g_va_fplus, loco::LocomotionParams{}.reflex.hind.g_va_fplus);
  EXPECT_EQ((*p.initial)[0], loco::fast_end(loco::LocomotionParams{}).reflex.hind.g_va_fplus);
  EXPECT_EQ(loaded.rhythm.w_sr, loco::default_rhythm_params().w_sr);
}

TEST(SweepProblem, SwingOnlyKeepsTheRhythmCouplingAndAGuardEpisodeCountsItsFall) {
  opt::SweepProblemOptions o;
  o.swing_only = true;
  const opt::Problem p = opt::sweep_problem(opt::load_base_params(""), o);
  ASSERT_EQ(p.genome.size(), 12u);  // r_16..r_23 and the G_STIM shape
  EXPECT_EQ(p.genome.genes[0].name, "r16");
  opt::Genome g = *p.initial;
  g[0] = 0.75;
  const loco::LocomotionParams loaded = loco::locomotion_params_from_string(p.result_yaml(g), "result");
  EXPECT_EQ(loaded.rhythm.w_rg, loco::default_rhythm_params().w_rg);
  EXPECT_EQ(loaded.rhythm.w_sr[0][0], 0.75);  // r_16: w_SR of legs 1 and 4 to RG 1
  EpisodeResult sweep, guard;
  guard.fell = true;
  guard.fell_at = 0.0;
  o.guard_seconds = 30;
  EXPECT_NEAR(opt::sweep_fitness({sweep, guard}, o) - opt::sweep_fitness({sweep}, o), o.fall_penalty, 1e-12);
}

TEST(SweepProblem, RepeatsAverageTheOrderScoreAndQuietSwingAfferentsBelowASpeedAreScored) {
  using L = felis::gait::GaitLabel;
  opt::SweepProblemOptions o;
  o.repeats = 2;
  EpisodeResult four, two, guard;
  four.gait = segments({{L::kWalk, 5}, {L::kAmble, 5}, {L::kPace, 5}, {L::kTrot, 5}});
  two.gait = segments({{L::kWalk, 5}, {L::kPace, 5}});
  // (5 - 4 + 5 - 2) / 2 = 2; a third result is the guard episode.
  EXPECT_NEAR(opt::sweep_fitness({four, two}, o), 2.0, 1e-12);
  guard.fell = true;
  o.guard_seconds = 30;
  EXPECT_NEAR(opt::sweep_fitness({four, two, guard}, o), 2.0 + o.fall_penalty, 1e-12);

  // Σ_j |G_STIM,j(S) w_SR,ij| peaks where G_STIM does: the hind sigmoid rises with S.
  loco::RhythmParams r = loco::default_rhythm_params();
  r.w_sr = {};
  EXPECT_EQ(opt::swing_afferent_peak(r, 1.0), 0.0);
  r.w_sr[0][2] = 0.5;                                 // lh (hind) swing to RG lf
  EXPECT_NEAR(opt::swing_afferent_peak(r, 1.0), 0.5 * loco::g_stim(r, false, 1.0), 1e-12);
  EXPECT_LT(opt::swing_afferent_peak(r, 0.5), opt::swing_afferent_peak(r, 1.0));

  o.swing_only = true;
  o.quiet_below = 1.0;
  o.seconds = 0.3;
  o.guard_seconds = 0;
  o.repeats = 1;
  const opt::Problem p = opt::sweep_problem(opt::load_base_params(""), o);
  opt::Genome loud = *p.initial;
  loud[0] = 2.0;  // r_16
  loud[9] = -2.0;  // eta_hl: the hind G_STIM already high at S 1
  EXPECT_GT(p.make_evaluator()->evaluate(loud), p.make_evaluator()->evaluate(*p.initial) + 1.0);
}

TEST(SweepProblem, ScenarioRampsRunThroughTheSensorModelsOncePerSeed) {
  // The gait_sweep scenario cut to 1 s, in a file of its own.
  std::ifstream in(FELIS_GAIT_SWEEP_SCENARIO);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find("\nduration: ");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, text.find('\n', at + 1) - at, "\nduration: 1.0");
  const auto file = std::filesystem::temp_directory_path() / ("sweep_scenario_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(file) << text;
  opt::SweepProblemOptions o;
  o.swing_only = true;
  o.scenario = file.string();
  o.repeats = 2;
  const opt::Problem p = opt::sweep_problem(opt::load_base_params(""), o);
  const double f = p.make_evaluator()->evaluate(*p.initial);
  EXPECT_TRUE(std::isfinite(f));
  EXPECT_EQ(f, p.make_evaluator()->evaluate(*p.initial));
  // One second: no stride, so no gait in order; no fall: 5 - 0 - 0.05 d on average.
  EXPECT_GT(f, 4.5);
  EXPECT_LT(f, 5.0);
  std::filesystem::remove(file);
}

TEST(SweepFitness, InjuryGuardScoresTheWalkAndInjuryCriteria) {
  using L = felis::gait::GaitLabel;
  opt::SweepProblemOptions o;
  o.guard_injuries = true;
  EpisodeResult ramp, healthy, injured;
  ramp.gait = segments({{L::kWalk, 5}, {L::kAmble, 5}, {L::kPace, 5}, {L::kTrot, 5}});
  healthy.sagittal = 9.0;
  healthy.time = 30.0;  // 0.3 m/s
  injured.sagittal = 6.0;
  injured.time = 30.0;
  injured.heading_drift = 0.1;
  const std::vector<EpisodeResult> good{ramp, healthy, injured, injured, injured, injured};
  EXPECT_NEAR(opt::sweep_fitness(good, o), 1.0, 1e-12);  // 5 - 4, every criterion met
  std::vector<EpisodeResult> bad = good;
  bad[1].sagittal = 6.0;                                  // 0.2 m/s: 0.05 below 0.25
  bad[3].sagittal = 3.0;                                  // a share of 0.5: 0.1 below 0.6
  bad[4].heading_drift = -0.5;                            // 0.3 rad beyond 0.2
  EXPECT_NEAR(opt::sweep_fitness(bad, o), 1.0 + o.criterion_penalty * (0.05 + 0.1 + 0.3), 1e-9);
  // With a guard episode, it comes before the healthy run.
  o.guard_seconds = 30;
  EpisodeResult guard;
  guard.fell = true;
  guard.fell_at = 0;
  std::vector<EpisodeResult> guarded{ramp, guard};
  guarded.insert(guarded.end(), good.begin() + 1, good.end());
  EXPECT_NEAR(opt::sweep_fitness(guarded, o), 1.0 + o.fall_penalty, 1e-12);
}

TEST(InjuryFitness, CriteriaScoreDistanceShareAndHeadingAgainstTheHealthyRun) {
  opt::InjuryProblemOptions o;
  o.criteria = true;
  EpisodeResult healthy, injured;
  healthy.sagittal = 10.0;
  injured.sagittal = 8.0;          // a share of 0.8
  injured.heading_drift = -0.1;    // within 0.15 rad
  const std::vector<EpisodeResult> good{healthy, injured, injured, injured, injured};
  EXPECT_NEAR(opt::injury_fitness(good, o), 4 * 0.1 * 0.2, 1e-12);
  std::vector<EpisodeResult> bad = good;
  bad[2].sagittal = 5.0;           // 0.15 below 0.65
  bad[4].heading_drift = 0.35;     // 0.2 rad beyond
  EXPECT_NEAR(opt::injury_fitness(bad, o), 3 * 0.02 + 0.05 + o.criterion_penalty * (0.15 + 0.2), 1e-12);
  EXPECT_NEAR(opt::injury_criteria_term(healthy, injured, 0.9, 0.05, 2.0), 2.0 * (0.1 + 0.05), 1e-12);
  // The problem runs the healthy episode first.
  o.injury_time = 0.1;
  o.seconds_after = 0.2;
  const opt::Problem p = opt::injury_problem(opt::load_base_params(""), o);
  EXPECT_TRUE(std::isfinite(p.make_evaluator()->evaluate(*p.initial)));
}

TEST(InjuryProblem, WithTurningAndGStimAddTheInjuredHeadingHoldAndTheNociceptorShape) {
  opt::InjuryProblemOptions o;
  o.with_turning = true;
  o.with_g_stim = true;
  const opt::Problem p = opt::injury_problem(opt::load_base_params(""), o);
  ASSERT_EQ(p.genome.size(), 23u);
  EXPECT_EQ(p.genome.genes[16].name, "turn_gain_injured");
  EXPECT_EQ(p.genome.genes[19].name, "nociceptor_lambda_hl");
  const loco::LocomotionParams d;
  EXPECT_EQ((*p.initial)[18], d.turn_ki_injured);
  EXPECT_EQ((*p.initial)[22], d.rhythm.nociceptor_eta_fl);
  opt::Genome g = *p.initial;
  g[18] = 1.25;
  g[20] = 4.5;
  const loco::LocomotionParams loaded = loco::locomotion_params_from_string(p.result_yaml(g), "result");
  EXPECT_EQ(loaded.turn_ki_injured, 1.25);
  EXPECT_EQ(loaded.turn_ki, d.turn_ki);  // the healthy heading hold stays
  EXPECT_EQ(loaded.rhythm.nociceptor_eta_hl, 4.5);
  EXPECT_EQ(loaded.rhythm.eta_hl, d.rhythm.eta_hl);  // and the swing afferent's G_STIM
}

// The optimizer's shipped outputs (services/micro/locomotion/config/optimized) load, validate
// and record how they were made.
TEST(ShippedParameterFiles, LoadAndRecordTheirProvenance) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(FELIS_OPTIMIZED_DIR)) {
    if (entry.path().extension() != ".yaml") continue;
    ++files;
    SCOPED_TRACE(entry.path().string());
    const loco::LocomotionParams p = loco::load_locomotion_params(entry.path());
    EXPECT_NO_THROW(loco::validate(p));
    std::ifstream in(entry.path());
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (const char* key : {"# command: ", "# seed: ", "# best_fitness: ", "# evaluations: "})
      EXPECT_NE(text.find(key), std::string::npos) << key;
  }
  EXPECT_GE(files, 2);
}
