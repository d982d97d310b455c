#include "felis/locomotion/rhythm_generator.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

namespace felis::locomotion {
namespace {

void require(bool ok, const std::string& field, double value, const char* expected) {
  if (!ok) {
    throw std::invalid_argument("rhythm generator: " + field + ": " + std::to_string(value) +
                                " (expected " + expected + ")");
  }
}

void require_finite(const Matrix4& m, const char* name) {
  for (std::size_t i = 0; i < kLegs; ++i) {
    for (std::size_t j = 0; j < kLegs; ++j) {
      require(std::isfinite(m[i][j]),
              std::string(name) + "[" + std::to_string(i) + "][" + std::to_string(j) + "]",
              m[i][j], "finite");
    }
  }
}

}  // namespace

void validate(const RhythmParams& p) {
  require(std::isfinite(p.tau) && p.tau > 0, "tau", p.tau, "> 0");
  require(std::isfinite(p.T) && p.T > 0, "T", p.T, "> 0");
  require(std::isfinite(p.b), "b", p.b, "finite");
  require(std::isfinite(p.tau_f) && p.tau_f > 0, "tau_f", p.tau_f, "> 0");
  for (std::size_t i = 0; i < kLegs; ++i) {
    require(std::isfinite(p.alpha0[i]), "alpha0[" + std::to_string(i) + "]", p.alpha0[i],
            "finite");
  }
  require_finite(p.w_rg, "w_rg");
  require_finite(p.w_fr, "w_fr");
  require_finite(p.w_sr, "w_sr");
  require_finite(p.w_ns, "w_ns");
  for (std::size_t i = 0; i < kLegs; ++i) {
    require(p.w_rg[i][i] == 0, "w_rg[" + std::to_string(i) + "][" + std::to_string(i) + "]",
            p.w_rg[i][i], "0: Table 3.2 has no self-coupling");
  }
  require(std::isfinite(p.mu_hl), "mu_hl", p.mu_hl, "finite");
  require(std::isfinite(p.lambda_hl), "lambda_hl", p.lambda_hl, "finite");
  require(std::isfinite(p.eta_hl), "eta_hl", p.eta_hl, "finite");
  require(std::isfinite(p.mu_fl) && p.mu_fl > 0, "mu_fl", p.mu_fl, "> 0 (log(mu_FL))");
  require(std::isfinite(p.lambda_fl), "lambda_fl", p.lambda_fl, "finite");
  require(std::isfinite(p.eta_fl), "eta_fl", p.eta_fl, "finite");
  require(std::isfinite(p.nociceptor_lambda_hl), "nociceptor_lambda_hl", p.nociceptor_lambda_hl, "finite");
  require(std::isfinite(p.nociceptor_eta_hl), "nociceptor_eta_hl", p.nociceptor_eta_hl, "finite");
  require(std::isfinite(p.nociceptor_lambda_fl), "nociceptor_lambda_fl", p.nociceptor_lambda_fl, "finite");
  require(std::isfinite(p.nociceptor_eta_fl), "nociceptor_eta_fl", p.nociceptor_eta_fl, "finite");
  require(std::isfinite(p.theta), "theta", p.theta, "finite");
  require(p.gamma_ref > 0 && p.gamma_ref < 1, "gamma_ref", p.gamma_ref, "in (0, 1)");
  require(std::isfinite(p.R) && p.R > 0, "R", p.R, "> 0");
  require(std::isfinite(p.dt) && p.dt > 0, "dt", p.dt, "> 0");
  require(std::isfinite(p.max_substep) && p.max_substep > 0, "max_substep", p.max_substep, "> 0");
}

std::array<std::size_t, 3> rg_permutation(int r1) {
  // Th. Table 3.2, bottom: A, B, C in 1..3 for r_1 = 1..6; value k is RG neuron k + 1.
  static constexpr int kA[6] = {1, 1, 2, 2, 3, 3};
  static constexpr int kB[6] = {2, 3, 3, 1, 1, 2};
  static constexpr int kC[6] = {3, 2, 1, 3, 2, 1};
  if (r1 < 1 || r1 > 6) {
    throw std::invalid_argument("rhythm generator: r_1: " + std::to_string(r1) +
                                " (expected 1..6, Th. Table 3.2)");
  }
  const int k = r1 - 1;
  return {static_cast<std::size_t>(kA[k]), static_cast<std::size_t>(kB[k]),
          static_cast<std::size_t>(kC[k])};
}

RhythmParams rhythm_params_from_r(const std::array<double, 23>& r, const RhythmParams& base) {
  RhythmParams p = base;
  const auto perm = rg_permutation(static_cast<int>(std::lround(r[0])));
  const auto rr = [&r](int n) { return r[static_cast<std::size_t>(n - 1)]; };  // r_n
  // w_RG of Table 3.2 in the order (1, A, B, C) of rows (receiver) and columns (sender).
  const double table[4][4] = {{0, rr(2), rr(3), rr(4)},
                              {rr(5), 0, rr(6), rr(7)},
                              {rr(3), rr(4), 0, rr(2)},
                              {rr(6), rr(7), rr(5), 0}};
  const std::size_t id[4] = {0, perm[0], perm[1], perm[2]};
  for (std::size_t a = 0; a < 4; ++a) {
    for (std::size_t c = 0; c < 4; ++c) p.w_rg[id[a]][id[c]] = table[a][c];
  }
  // w_FR and w_SR of Table 3.2: legs 1 and 4 share a column, legs 2 and 3 the other.
  for (std::size_t i = 0; i < kLegs; ++i) {
    const int n = static_cast<int>(i);
    p.w_fr[i] = {rr(8 + n), rr(12 + n), rr(12 + n), rr(8 + n)};
    p.w_sr[i] = {rr(16 + n), rr(20 + n), rr(20 + n), rr(16 + n)};
  }
  return p;
}

RhythmParams default_rhythm_params() {
  RhythmParams p = rhythm_params_from_r(kDefaultR, RhythmParams{});
  p.lambda_hl = kDefaultGStimShape[0];
  p.eta_hl = kDefaultGStimShape[1];
  p.lambda_fl = kDefaultGStimShape[2];
  p.eta_fl = kDefaultGStimShape[3];
  p.nociceptor_lambda_hl = kDefaultNociceptorGStimShape[0];
  p.nociceptor_eta_hl = kDefaultNociceptorGStimShape[1];
  p.nociceptor_lambda_fl = kDefaultNociceptorGStimShape[2];
  p.nociceptor_eta_fl = kDefaultNociceptorGStimShape[3];
  p.w_ns = kDefaultWns;
  return p;
}

RhythmState initial_rhythm_state(const RhythmParams& /*params*/) {
  RhythmState s;
  // Spread inner states (lf, rf, lh, rh): the default network starts its rhythm within a cycle
  // (lh, lf, rh, rf) instead of drifting for seconds away from the symmetric equilibrium.
  s.x = {0.5, 0.0, 1.5, 0.0};
  return s;
}

namespace {

// Eq. 3.17's G_STIM forms: hind sigmoid, fore Gaussian in S_STIM.
double g_stim_form(const RhythmParams& p, bool fore, double s, double lambda, double eta) {
  if (fore) {
    const double u = lambda * s - eta;
    return std::exp(std::log(p.mu_fl) * u * u);
  }
  return p.mu_hl / (1.0 + std::exp(-lambda * s + eta));
}

}  // namespace

double g_stim(const RhythmParams& p, bool fore, double s) {
  return g_stim_form(p, fore, s, fore ? p.lambda_fl : p.lambda_hl, fore ? p.eta_fl : p.eta_hl);
}

double g_stim_nociceptor(const RhythmParams& p, bool fore, double s) {
  return g_stim_form(p, fore, s, fore ? p.nociceptor_lambda_fl : p.nociceptor_lambda_hl,
                     fore ? p.nociceptor_eta_fl : p.nociceptor_eta_hl);
}

PerLeg sensory_feedback(const RhythmParams& p, const RhythmInputs& in) {
  PerLeg g{}, g_ns{};
  for (std::size_t j = 0; j < kLegs; ++j) {
    g[j] = g_stim(p, is_fore(j), in.speed_stimulus);
    g_ns[j] = g_stim_nociceptor(p, is_fore(j), in.speed_stimulus);
  }
  PerLeg alpha{};
  for (std::size_t i = 0; i < kLegs; ++i) {
    double a = p.alpha0[i];
    for (std::size_t j = 0; j < kLegs; ++j) {
      a += in.force[j] * p.w_fr[i][j];  // Eq. 3.17, force afferent
      double w = 0;                      // Eq. 3.17, swing afferent reshaped by the nociceptor
      switch (p.nociceptor_form) {
        case NociceptorForm::kAdditive:  // each term with its G_STIM (reading 17)
          a += g_ns[j] * in.swing[j] * in.nociceptor[j] * p.w_ns[i][j];
          w = p.w_sr[i][j];
          break;
        case NociceptorForm::kMultiplicative:
          w = p.w_sr[i][j] * (1.0 + in.nociceptor[j] * p.w_ns[i][j]);
          break;
        case NociceptorForm::kLiteral:
          w = p.w_sr[i][j] * in.nociceptor[j] * p.w_ns[i][j];
          break;
      }
      a += g[j] * in.swing[j] * w;
    }
    alpha[i] = a;
  }
  return alpha;
}

void step_rhythm(const RhythmParams& p, RhythmState& s, const RhythmInputs& in) {
  assert(in.speed_stimulus >= 0);
  const PerLeg alpha = sensory_feedback(p, in);
  // Eq. 3.15-3.16: d/dt scaled by τ_f S_STIM; integrate over dt in neuron time.
  const double span = p.dt * p.tau_f * in.speed_stimulus;
  const int n = std::max(1, static_cast<int>(std::ceil(span / p.max_substep)));
  const double h = span / n;
  const double v_coeff = p.literal_v_term ? 1.0 - p.b : -p.b;
  for (int k = 0; k < n && h > 0; ++k) {
    PerLeg dx{}, dv{};
    for (std::size_t i = 0; i < kLegs; ++i) {
      double inhibition = 0;
      for (std::size_t j = 0; j < kLegs; ++j) inhibition += p.w_rg[i][j] * s.y[j];
      dx[i] = (v_coeff * s.v[i] - s.x[i] - inhibition + alpha[i]) / p.tau;  // Eq. 3.15
      dv[i] = (s.y[i] - s.v[i]) / p.T;                                       // Eq. 3.16
    }
    for (std::size_t i = 0; i < kLegs; ++i) {
      s.x[i] += h * dx[i];
      s.v[i] += h * dv[i];
      s.y[i] = std::max(s.x[i], 0.0);
    }
  }
  for (std::size_t i = 0; i < kLegs; ++i) {
    s.h_ref[i] = p.gamma_ref * s.h_ref[i] - (s.p[i] ? p.R : 0.0);  // Eq. 3.19 (p_i(t-1))
    s.p[i] = s.y[i] + s.h_ref[i] >= p.theta;                        // Eq. 3.18
    s.burst_onset[i] = s.p[i] && !s.in_burst[i];
    if (s.burst_onset[i]) s.in_burst[i] = true;
    if (s.y[i] <= 0) s.in_burst[i] = false;
  }
  s.time += p.dt;
}

}  // namespace felis::locomotion
