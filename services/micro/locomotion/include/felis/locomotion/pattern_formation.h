// Pattern formation (PF) neurons (Th. 3.2.1 Eq. 3.20, Th. 3.3.4.1 Eq. 3.27-3.28): four per leg,
// one per muscle, each shaping the swing activation θ_i,k from the spike count pf_i of its leg's
// RG neuron:
//   pf_i(t) = pf_i(t-1) + p_i                                                      (Eq. 3.28)
//   θ_k = exp(log(0.5) (|pf - μ_k| / (μ_k w_k c_RT,k))^3),  μ_k = (30 - φ_k)/30,  w_k = ψ_k/50
// (Eq. 3.27; Eq. 3.20 is the case c_RT = 1). pf counts the spikes of the current RG burst in
// units of `spikes_per_unit` (15, README) and restarts at each burst onset; between bursts
// (y_i = 0) it is 0, so θ is active only while the leg's RG neuron bursts.
#pragma once

#include <array>

#include "felis/locomotion/leg.h"
#include "felis/locomotion/rhythm_generator.h"

namespace felis::locomotion {

inline constexpr std::size_t kPfPerLeg = 4;
using PerPf = std::array<double, kPfPerLeg>;

struct PatternParams {
  // φ_k, ψ_k per limb type (Th. Table 3.3 for the forelimb; hindlimb from Table B.1, README).
  PerPf phi_fore = {0.034, 12.0, 12.0, 0.034};
  PerPf psi_fore = {20.0, 10.0, 10.0, 20.0};
  PerPf phi_hind = {0.034, 0.230, 0.230, 0.034};
  PerPf psi_hind = {13.234, 29.756, 29.756, 13.234};
  double spikes_per_unit = 18.3528;  // RG spikes per unit of pf (README; first version 15)
};

// Throws std::invalid_argument naming the field: φ >= 30 (μ <= 0), ψ <= 0, spikes_per_unit <= 0.
void validate(const PatternParams& params);

double pf_mu(double phi);   // μ = (30 - φ)/30, Eq. 3.20
double pf_w(double psi);    // w = ψ/50, Eq. 3.20
// Eq. 3.27 (Eq. 3.20 with c_rt = 1) for one PF neuron at count pf.
double pf_activation(double pf, double phi, double psi, double c_rt = 1.0);

struct PatternState {
  PerLeg pf{};                                  // pf_i, spike count in units (Eq. 3.28)
  std::array<PerPf, kLegs> activation{};        // θ_i,k = Y of the muscle laws (App. B)
};

struct PatternInputs {
  std::array<PerPf, kLegs> c_rt{{{1, 1, 1, 1}, {1, 1, 1, 1}, {1, 1, 1, 1}, {1, 1, 1, 1}}};
};

// One tick after step_rhythm(): counts p_i, restarts at burst onsets, zero outside bursts.
void step_pattern(const PatternParams& params, PatternState& state, const RhythmState& rhythm,
                  const PatternInputs& inputs = {});

}  // namespace felis::locomotion
