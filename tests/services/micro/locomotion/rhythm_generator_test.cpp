#include "felis/locomotion/rhythm_generator.h"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

namespace felis::locomotion {
namespace {

// Frequency (Hz of control time) of an isolated mutually inhibiting pair (neurons 0, 1) with
// weight a; neurons 2, 3 uncoupled. Counted from upward zero crossings of x_0 - x_1 after a
// transient.
double pair_frequency(RhythmParams p, double a, double speed = 1.0) {
  p.w_rg = {};
  p.w_rg[0][1] = a;
  p.w_rg[1][0] = a;
  RhythmState s = initial_rhythm_state(p);
  RhythmInputs in;
  in.speed_stimulus = speed;
  double prev = s.x[0] - s.x[1];
  double first = -1, last = -1;
  int crossings = 0;
  // The same span of neuron time at every speed (1440 at τ_f 6 /s): the pair settles slowly, so
  // a shorter window would read another frequency.
  const int ticks = static_cast<int>(48000 / speed);
  for (int k = 0; k < ticks; ++k) {
    step_rhythm(p, s, in);
    const double d = s.x[0] - s.x[1];
    if (k > ticks / 4 && prev < 0 && d >= 0) {
      if (first < 0) first = s.time;
      last = s.time;
      ++crossings;
    }
    prev = d;
  }
  return crossings > 2 ? (crossings - 1) / (last - first) : 0.0;
}

// Matsuoka (2011, Biol. Cybern. 104:297, "Analysis of a neural oscillator") approximation of the
// pair's angular frequency in neuron time: ω = (1/T) sqrt((τ + T) b / (τ a) - 1).
double matsuoka_frequency(const RhythmParams& p, double a, double speed = 1.0) {
  const double omega = std::sqrt((p.tau + p.T) * p.b / (p.tau * a) - 1.0) / p.T;
  return omega / (2 * std::numbers::pi) * p.tau_f * speed;
}

TEST(RhythmGenerator, IsolatedPairOscillatesNearMatsuokaFrequency) {
  RhythmParams p;
  const double f = pair_frequency(p, 2.0);
  ASSERT_GT(f, 0.0);
  EXPECT_NEAR(f, matsuoka_frequency(p, 2.0), 0.15 * f);
}

TEST(RhythmGenerator, PairFrequencyFallsAsTauRises) {
  double previous = 1e9;
  for (double tau : {0.6, 0.8, 1.0, 1.2}) {
    RhythmParams p;
    p.tau = tau;
    const double f = pair_frequency(p, 2.0);
    ASSERT_GT(f, 0.0) << "tau " << tau;
    EXPECT_LT(f, previous) << "tau " << tau;
    EXPECT_NEAR(f, matsuoka_frequency(p, 2.0), 0.15 * f) << "tau " << tau;
    previous = f;
  }
}

TEST(RhythmGenerator, PairFrequencyFallsAsTRises) {
  double previous = 1e9;
  for (double T : {1.2, 1.5, 2.0, 2.5}) {
    RhythmParams p;
    p.T = T;
    const double f = pair_frequency(p, 2.0);
    ASSERT_GT(f, 0.0) << "T " << T;
    EXPECT_LT(f, previous) << "T " << T;
    EXPECT_NEAR(f, matsuoka_frequency(p, 2.0), 0.15 * f) << "T " << T;
    previous = f;
  }
}

TEST(RhythmGenerator, PairFrequencyRisesWithAdaptationB) {
  double previous = 0;
  for (double b : {1.5, 2.0, 2.5, 3.0}) {
    RhythmParams p;
    p.b = b;
    const double f = pair_frequency(p, 2.0);
    EXPECT_GT(f, previous) << "b " << b;
    previous = f;
  }
}

TEST(RhythmGenerator, LiteralVTermOfEq315StopsThePairAtTable33Values) {
  RhythmParams p;
  p.literal_v_term = true;
  EXPECT_EQ(pair_frequency(p, 2.0), 0.0);
}

TEST(RhythmGenerator, SpeedStimulusScalesFrequencyMonotonically) {
  const RhythmParams p;
  double previous = 0;
  const double f1 = pair_frequency(p, 2.0, 1.0);
  for (double s : {0.25, 0.5, 1.0, 2.0, 3.0}) {
    const double f = pair_frequency(p, 2.0, s);
    EXPECT_GT(f, previous) << "S_STIM " << s;
    EXPECT_NEAR(f, f1 * s, 0.03 * f1 * s) << "S_STIM " << s;  // Eq. 3.15-3.16: pure time scaling
    previous = f;
  }
}

TEST(RhythmGenerator, ZeroSpeedStimulusFreezesTheNeurons) {
  const RhythmParams p = default_rhythm_params();
  RhythmState s = initial_rhythm_state(p);
  const RhythmState s0 = s;
  RhythmInputs in;
  for (int k = 0; k < 100; ++k) step_rhythm(p, s, in);
  EXPECT_EQ(s.x, s0.x);
  EXPECT_EQ(s.v, s0.v);
}

// With the inner state frozen (S_STIM = 0) at y = 1, Eq. 3.18-3.19 alone decide the spikes.
double firing_rate(double R, double gamma) {
  RhythmParams p;
  p.R = R;
  p.gamma_ref = gamma;
  p.theta = 0.1;
  RhythmState s;
  s.x.fill(1.0);
  s.y.fill(1.0);
  RhythmInputs in;
  int spikes = 0;
  bool previous = false;
  bool consecutive = false;
  for (int k = 0; k < 1000; ++k) {
    step_rhythm(p, s, in);
    if (s.p[0]) ++spikes;
    consecutive = consecutive || (previous && s.p[0]);
    previous = s.p[0];
  }
  if (R > 1.0) {
    EXPECT_FALSE(consecutive) << "R " << R;  // y + γh - R < Θ right after a spike
  }
  return spikes / 1000.0;
}

TEST(RhythmGenerator, RefractorinessLimitsFiring) {
  EXPECT_DOUBLE_EQ(firing_rate(0.01, 0.2), 1.0);  // almost no refractoriness: every tick
  const double table = firing_rate(12.5, 0.2);    // R of Table 3.3
  EXPECT_LE(table, 0.5);
  EXPECT_GT(table, 0.0);
  EXPECT_LT(firing_rate(12.5, 0.6), table);  // slower recovery, fewer spikes
  EXPECT_LE(firing_rate(50, 0.2), table);
}

TEST(RhythmGenerator, SilentNeuronNeverFires) {
  RhythmParams p;
  RhythmState s;  // x = 0, y = 0 < Θ
  RhythmInputs in;
  for (int k = 0; k < 50; ++k) {
    step_rhythm(p, s, in);
    EXPECT_FALSE(s.p[0]);
  }
}

TEST(RhythmGenerator, GStimForms) {
  const RhythmParams p;
  // Fore: exp(log(μ_FL) (λ_FL S - η_FL)^2) is 1 at λ S = η and μ_FL one unit away.
  EXPECT_DOUBLE_EQ(g_stim(p, true, p.eta_fl / p.lambda_fl), 1.0);
  EXPECT_NEAR(g_stim(p, true, (p.eta_fl + 1) / p.lambda_fl), p.mu_fl, 1e-12);
  // Hind: μ_HL / (1 + exp(-λ_HL S + η_HL)) is μ_HL / 2 at λ S = η and rises with S.
  EXPECT_NEAR(g_stim(p, false, p.eta_hl / p.lambda_hl), p.mu_hl / 2, 1e-12);
  EXPECT_LT(g_stim(p, false, 0.5), g_stim(p, false, 1.5));
}

TEST(RhythmGenerator, NociceptorReshapesSwingCouplingAsEq317) {
  RhythmParams p;
  for (std::size_t i = 0; i < kLegs; ++i) {
    for (std::size_t j = 0; j < kLegs; ++j) {
      p.w_sr[i][j] = 0.1 * (i + 1) + 0.01 * j;
      p.w_ns[i][j] = -0.5 + 0.2 * i - 0.1 * j;
      p.w_fr[i][j] = 0.3 * j;
    }
  }
  p.nociceptor_eta_hl = 3.0;  // the nociceptor term's own G_STIM (reading 17)
  RhythmInputs in;
  in.speed_stimulus = 0.8;
  in.swing = {1.0, 0.0, 1.0, 0.5};
  in.force = {0.2, 0.3, 0.0, 0.25};
  const PerLeg healthy = sensory_feedback(p, in);
  in.nociceptor[kLh] = 1.0;
  const PerLeg injured = sensory_feedback(p, in);
  const double g_lh = g_stim(p, false, 0.8);
  const double g_ns_lh = g_stim_nociceptor(p, false, 0.8);
  ASSERT_NE(g_ns_lh, g_lh);
  for (std::size_t i = 0; i < kLegs; ++i) {
    // Additive reading: the injured leg's swing afferent gains N_j w_NS,ij, with its G_STIM.
    EXPECT_NEAR(injured[i] - healthy[i], g_ns_lh * 1.0 * p.w_ns[i][kLh], 1e-12) << "neuron " << i;
    double expected = p.alpha0[i];
    for (std::size_t j = 0; j < kLegs; ++j) {
      expected += in.force[j] * p.w_fr[i][j] +
                  g_stim(p, is_fore(j), 0.8) * in.swing[j] * p.w_sr[i][j];
    }
    EXPECT_NEAR(healthy[i], expected, 1e-12) << "neuron " << i;
  }
  p.nociceptor_form = NociceptorForm::kMultiplicative;
  const PerLeg mult = sensory_feedback(p, in);
  p.nociceptor_form = NociceptorForm::kLiteral;
  const PerLeg literal = sensory_feedback(p, in);
  for (std::size_t i = 0; i < kLegs; ++i) {
    EXPECT_NEAR(mult[i] - healthy[i], g_lh * p.w_sr[i][kLh] * p.w_ns[i][kLh], 1e-12);
    // Literal: only the injured leg's swing afferent remains, weighted w_SR w_NS.
    double expected = p.alpha0[i];
    for (std::size_t j = 0; j < kLegs; ++j) expected += in.force[j] * p.w_fr[i][j];
    expected += g_lh * 1.0 * p.w_sr[i][kLh] * p.w_ns[i][kLh];
    EXPECT_NEAR(literal[i], expected, 1e-12);
  }
}

TEST(RhythmGenerator, NociceptorChangesTheRhythm) {
  RhythmParams p = default_rhythm_params();
  for (std::size_t i = 0; i < kLegs; ++i) p.w_ns[i][kLf] = i == kLf ? -1.5 : 1.0;
  // The fore G_STIM of Table 3.3's λ_FL (the defaults' nociceptor shape is ~0 at S_STIM 1).
  p.nociceptor_lambda_fl = 2.04;
  p.nociceptor_eta_fl = 1.0;
  RhythmState healthy = initial_rhythm_state(p), injured = healthy;
  RhythmInputs in;
  in.speed_stimulus = 1.0;
  in.swing = {1, 1, 1, 1};
  RhythmInputs hurt = in;
  hurt.nociceptor[kLf] = 1.0;
  double diff = 0;
  for (int k = 0; k < 400; ++k) {
    step_rhythm(p, healthy, in);
    step_rhythm(p, injured, hurt);
    diff = std::max(diff, std::abs(healthy.x[kLf] - injured.x[kLf]));
  }
  EXPECT_GT(diff, 0.5);
}

TEST(RhythmGenerator, Table32EncodingFillsTheStructure) {
  std::array<double, 23> r{};
  r[0] = 4;  // A = 2, B = 1, C = 3 -> neurons 2, 1, 3 (0-based)
  for (int n = 2; n <= 23; ++n) r[static_cast<std::size_t>(n - 1)] = n;
  const RhythmParams p = rhythm_params_from_r(r);
  const auto perm = rg_permutation(4);
  ASSERT_EQ(perm, (std::array<std::size_t, 3>{2, 1, 3}));
  const std::size_t A = 2, B = 1, C = 3;
  EXPECT_EQ(p.w_rg[0][A], 2);
  EXPECT_EQ(p.w_rg[0][B], 3);
  EXPECT_EQ(p.w_rg[0][C], 4);
  EXPECT_EQ(p.w_rg[A][0], 5);
  EXPECT_EQ(p.w_rg[A][B], 6);
  EXPECT_EQ(p.w_rg[A][C], 7);
  EXPECT_EQ(p.w_rg[B][0], 3);
  EXPECT_EQ(p.w_rg[B][A], 4);
  EXPECT_EQ(p.w_rg[B][C], 2);
  EXPECT_EQ(p.w_rg[C][0], 6);
  EXPECT_EQ(p.w_rg[C][A], 7);
  EXPECT_EQ(p.w_rg[C][B], 5);
  for (std::size_t i = 0; i < kLegs; ++i) {
    EXPECT_EQ(p.w_rg[i][i], 0);
    EXPECT_EQ(p.w_fr[i][0], 8 + static_cast<double>(i));
    EXPECT_EQ(p.w_fr[i][3], 8 + static_cast<double>(i));
    EXPECT_EQ(p.w_fr[i][1], 12 + static_cast<double>(i));
    EXPECT_EQ(p.w_fr[i][2], 12 + static_cast<double>(i));
    EXPECT_EQ(p.w_sr[i][0], 16 + static_cast<double>(i));
    EXPECT_EQ(p.w_sr[i][2], 20 + static_cast<double>(i));
  }
  r[0] = 7;
  EXPECT_THROW(rhythm_params_from_r(r), std::invalid_argument);
}

TEST(RhythmGenerator, DefaultCouplingGivesLateralSequenceRhythm) {
  const RhythmParams p = default_rhythm_params();
  RhythmState s = initial_rhythm_state(p);
  RhythmInputs in;
  in.speed_stimulus = 1.0;
  std::array<std::vector<double>, kLegs> onsets;
  for (int k = 0; k < 6000; ++k) {
    step_rhythm(p, s, in);
    for (std::size_t i = 0; i < kLegs; ++i) {
      if (k > 3000 && s.burst_onset[i]) onsets[i].push_back(s.time);
    }
  }
  ASSERT_GE(onsets[kLh].size(), 3u);
  const double period =
      (onsets[kLh].back() - onsets[kLh].front()) / static_cast<double>(onsets[kLh].size() - 1);
  const double t0 = onsets[kLh][0];
  const auto phase = [&](std::size_t leg) {
    for (double t : onsets[leg]) {
      if (t >= t0) return std::fmod((t - t0) / period, 1.0);
    }
    return -1.0;
  };
  EXPECT_NEAR(phase(kLf), 0.25, 0.06);  // lateral sequence: lh, lf, rh, rf
  EXPECT_NEAR(phase(kRh), 0.5, 0.06);
  EXPECT_NEAR(phase(kRf), 0.75, 0.06);
}

TEST(RhythmGenerator, ValidateNamesTheField) {
  RhythmParams p;
  p.gamma_ref = 1.0;
  try {
    validate(p);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gamma_ref"), std::string::npos) << e.what();
  }
  p = RhythmParams{};
  p.w_rg[2][2] = 1;
  EXPECT_THROW(validate(p), std::invalid_argument);
}

}  // namespace
}  // namespace felis::locomotion
