// Rhythm generator (RG) of the single-rhythm CPG (Th. 3.2.1): four Matsuoka neurons, one per leg,
// coupled by w_RG (Th. Table 3.2), fed by ground-force, swing-phase and nociceptor afferents
// (Eq. 3.17), time scaled by the speed stimulus S_STIM (Eq. 3.15-3.16), emitting a refractory
// spike train p_i to the leg's PF neurons (Eq. 3.18-3.19).
//
//   RhythmParams params = rhythm_params_from_r(r, base);   // or fill the matrices directly
//   validate(params);                                       // throws std::invalid_argument
//   RhythmState state = initial_rhythm_state(params);
//   for (each 5 ms tick) { RhythmInputs in{...}; step_rhythm(params, state, in); state.p[i]; }
//
// Neuron i is leg i of leg.h (lf, rf, lh, rh). Readings of the ambiguous parts of the thesis
// (the v_i term of Eq. 3.15, the nociceptor product of Eq. 3.17, the mislabelled w_SR table) are
// documented in services/micro/locomotion/README.md.
#pragma once

#include <array>
#include <cstdint>

#include "felis/locomotion/leg.h"

namespace felis::locomotion {

// How N_j enters the swing-afferent weight of Eq. 3.17.
enum class NociceptorForm : std::uint8_t {
  kAdditive,        // w_SR,ij + N_j w_NS,ij (default, see README)
  kMultiplicative,  // w_SR,ij (1 + N_j w_NS,ij)
  kLiteral,         // w_SR,ij N_j w_NS,ij, as printed: swing feedback only from injured legs
};

struct RhythmParams {
  double tau = 1.2;        // τ, Eq. 3.15, Th. Table 3.3 (dimensionless: in S_STIM-scaled time)
  double T = 1.0;          // T, Eq. 3.16, Th. Table 3.3
  double b = 1.5;          // b, adaptation rate, Eq. 3.15, Th. Table 3.3
  double tau_f = 6.0;      // τ_f, 1/s: converts S_STIM into the rate of neuron time (Eq. 3.15)
  // Literal Eq. 3.15 has "v_i - x_i - ..."; false drops that v_i (README: with it a Matsuoka
  // pair cannot oscillate at Table 3.3's τ, T, b).
  bool literal_v_term = false;
  PerLeg alpha0 = {3.45, 3.45, 3.45, 3.45};  // α_i,0, basic stimulation (Th. Table 3.3 "α")
  Matrix4 w_rg{};          // w_RG,ij: inhibition of neuron i by y_j (Table 3.2)
  Matrix4 w_fr{};          // w_FR,ij: force afferent of leg j to neuron i
  Matrix4 w_sr{};          // w_SR,ij: swing afferent of leg j to neuron i
  Matrix4 w_ns{};          // w_NS,ij: nociceptor of leg j reshaping w_SR,ij (Sec. 3.2.2.2)
  NociceptorForm nociceptor_form = NociceptorForm::kAdditive;
  // G_STIM of Eq. 3.17, by the leg j of the swing afferent:
  //   hind: μ_HL / (1 + exp(-λ_HL S_STIM + η_HL)),  fore: exp(log(μ_FL) (λ_FL S_STIM - η_FL)^2)
  double mu_hl = 1.676, lambda_hl = 2.0, eta_hl = 2.0;   // μ_HL Table 3.3; λ_HL, η_HL README
  double mu_fl = 0.501, lambda_fl = 2.04, eta_fl = 1.0;  // μ_FL, λ_FL Table 3.3; η_FL README
  // The G_STIM of the nociceptor term N_j w_NS,ij (additive form): the same forms and μ with
  // their own λ, η (README reading 17), so that reshaping the swing afferent's G_STIM for the
  // gait sequence does not silence the injury compensation. Defaults: λ, η above.
  double nociceptor_lambda_hl = 2.0, nociceptor_eta_hl = 2.0;
  double nociceptor_lambda_fl = 2.04, nociceptor_eta_fl = 1.0;
  double theta = 0.1;      // Θ, firing threshold, Eq. 3.18
  double gamma_ref = 0.2;  // γ^ref in (0, 1), discount of h^ref per tick, Eq. 3.19
  double R = 12.5;         // R > 0, refractory drop after a spike, Eq. 3.19, Table 3.3
  double dt = 0.005;       // s, the control tick
  double max_substep = 0.005;  // largest Euler step in neuron time (S_STIM scaling exact to 3 %)
};

// Throws std::invalid_argument naming the field and the value (non-finite, τ, T, τ_f, R <= 0,
// γ^ref outside (0, 1), dt <= 0, ...).
void validate(const RhythmParams& params);

// The 23-parameter encoding of Th. Table 3.2: r[0] = r_1 in 1..6 picks (A, B, C), r[1..22] =
// r_2..r_23 fill w_RG (r_2-r_7), w_FR (r_8-r_15) and w_SR (r_16-r_23; printed as "w_NS" in the
// table, see README). Other fields are copied from `base`. Throws std::invalid_argument for r_1
// outside 1..6 (rounded to the nearest integer).
RhythmParams rhythm_params_from_r(const std::array<double, 23>& r, const RhythmParams& base = {});
// The shipped default (README, "Default coupling"): r_1 = 4, (r_2..r_7) = (0, 1.8, 0.6, 0.6, 0,
// 1.8) hand-picked, a lateral-sequence walk rhythm (lateral phase 0.25) with a 0.5 s period at
// S_STIM = 2; no force feedback (r_8..r_15 = 0); the swing afferents r_16..r_23 from `felis
// optimize sweep` through the sensor models on the thesis's ramp (config/optimized/
// sweep_ssga_seed63.yaml, README).
inline constexpr std::array<double, 23> kDefaultR = {
    4, 0, 1.8, 0.6, 0.6, 0, 1.8, 0, 0, 0, 0, 0, 0, 0, 0,
    0.2555951899101814, -1.4339835696288605, -1.484326111059126, -1.289056875379969,
    1.067956540517263, 1.1889713427379367, -0.216030630496013, 0.40053237519203766};
// The swing afferent's G_STIM shape of the defaults (λ_HL, η_HL, λ_FL, η_FL; same run): near 0
// at and below S_STIM 2, rising above it (reading 17).
inline constexpr std::array<double, 4> kDefaultGStimShape = {0.6488512270125629, 6.530440425601987,
                                                             0.8973574841483659, 5.969745959470518};
// The shipped w_NS (row receiver RG i, column injured leg j; legs lf, rf, lh, rh) and the
// nociceptor term's G_STIM shape (λ_HL, η_HL, λ_FL, η_FL; reading 17): `felis optimize injury
// --injury-criteria` on the robot's defaults, config/optimized/injury_ssga_seed64.yaml (README).
inline constexpr Matrix4 kDefaultWns = {{
    {-0.17321334100522792, -1.5295473018583594, 0.5428502102857724, -0.10869104978439725},
    {-1.5549335511877294, -1.046285891431801, 0.6786368226227149, 0.1947028016064014},
    {1.458366426470343, 0.9727235222627959, 0.0940518573879745, 2.2560039592461467},
    {-0.9713171878576174, -0.35503087478858486, -0.8765450208958535, -1.009355026950419}}};
inline constexpr std::array<double, 4> kDefaultNociceptorGStimShape = {0.6194023252822014, 5.473437918089637,
                                                                       4.588553969065007, 1.0773466303432817};
RhythmParams default_rhythm_params();
// The permutation of Table 3.2 for r_1 (1..6): neuron ids (0-based) of A, B, C among 1, 2, 3.
std::array<std::size_t, 3> rg_permutation(int r1);

struct RhythmState {
  PerLeg x{};      // inner state x_i, Eq. 3.15
  PerLeg v{};      // self-adaptation v_i, Eq. 3.16
  PerLeg y{};      // output y_i = max(x_i, 0)
  PerLeg h_ref{};  // refractory term h_i^ref, Eq. 3.19
  std::array<bool, kLegs> p{};  // firing p_i of this tick, Eq. 3.18
  std::array<bool, kLegs> burst_onset{};  // p_i fired this tick for the first time since y_i was 0
  std::array<bool, kLegs> in_burst{};     // y_i > 0 since the last onset
  double time = 0;  // s of control time
};

// x_i spread (0.5, 0, 1.5, 0) so that the rhythm starts at once, all else 0.
RhythmState initial_rhythm_state(const RhythmParams& params);

struct RhythmInputs {
  double speed_stimulus = 0;  // S_STIM (Eq. 3.15-3.17), >= 0; 0 freezes the rhythm
  PerLeg force{};             // F_j, ground force of leg j over body weight (dimensionless)
  PerLeg swing{};             // S_j, swing-phase afferent of leg j in [0, 1]
  PerLeg nociceptor{};        // N_j in [0, 1]: 1 for an injured leg
};

// G_STIM of Eq. 3.17 for a fore or hind leg.
double g_stim(const RhythmParams& params, bool fore, double speed_stimulus);
// The nociceptor term's G_STIM (README reading 17).
double g_stim_nociceptor(const RhythmParams& params, bool fore, double speed_stimulus);
// α_i of Eq. 3.17 for all four neurons.
PerLeg sensory_feedback(const RhythmParams& params, const RhythmInputs& inputs);
// One control tick: Eq. 3.15-3.16 over dt (Euler sub-steps in S_STIM-scaled time), then
// Eq. 3.18-3.19. No allocation.
void step_rhythm(const RhythmParams& params, RhythmState& state, const RhythmInputs& inputs);

}  // namespace felis::locomotion
