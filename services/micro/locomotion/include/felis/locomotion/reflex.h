// Muscle stimulation laws of the musculoskeletal reflex model (Th. App. B, Eq. B.1-B.20; swing
// forms with the CT offsets l_CT of Th. Eq. 3.29-3.38). Hindlimb: IP (hip flexor), BFA (hip
// extensor), BFP (knee flexor and hip extensor), VA (knee extensor). Forelimb: SF/SE (shoulder
// flexor/extensor), EE/EF (elbow extensor/flexor), WE/WF (wrist extensor/flexor).
//
// Pure functions of the inputs of one leg. Forces are ground forces over body weight; fibre
// lengths enter as the stretch δ = length_scale (l_CE - l_opt) (README: Table B.1's offsets of
// 0.07-1.1 mm and gains up to 1100 per m are on that scale). Default values are Table B.1's
// "optimized value" column; the gains that Table B.1 does not list are marked "README".
#pragma once

#include <array>
#include <cstddef>

namespace felis::locomotion {

enum HindMuscle : std::size_t { kIp = 0, kBfa = 1, kBfp = 2, kVa = 3 };
enum ForeMuscle : std::size_t { kSf = 0, kSe = 1, kEe = 2, kEf = 3, kWe = 4, kWf = 5 };
inline constexpr std::size_t kHindMuscles = 4;
inline constexpr std::size_t kForeMuscles = 6;
inline constexpr std::size_t kMaxMuscles = 6;
inline constexpr std::array<const char*, kHindMuscles> kHindMuscleNames = {"ip", "bfa", "bfp", "va"};
inline constexpr std::array<const char*, kForeMuscles> kForeMuscleNames = {"sf", "se", "ee",
                                                                          "ef", "we", "wf"};

struct HindReflexParams {
  std::array<double, kHindMuscles> s0 = {0.01, 0.01, 0.01, 0.01};  // S_0 (README: GH 2010)
  // Stance, Eq. B.1-B.4.
  // Defaults: the robot's (`felis optimize stability`, README); Table B.1's in table_b1_reflex_params().
  double g_bfa_f = 3.73885;   // G_BFA^F (Table B.1: 3.455)
  double g_bfa_l = 1080;      // G_BFA^l, 1/m
  double g_ip_f = 3.455;      // G_IP^f
  double g_ip_l = 1080;       // G_IP^l, 1/m
  double l_off_bfa = 0.000247;  // m, l_off,BFA (also in Eq. B.2, as printed)
  double c_bfp_st = 0.506506;  // C_BFP^st (0.9846)
  double g_bfp_f_st = 0.0983656;  // G_BFP^F of Eq. B.3 (Table B.1 row "G_BFP^F, G_VA^F": 3.51)
  double g_va_f = 4.32488;    // G_VA^F (3.51)
  // G_VA^{F+}: VA's own force feedback F_VA / F_max, the stance "spring mechanism" App. B.1.1
  // describes ("VA is stimulated with its own muscle activity using F+") but Eq. B.4 omits
  // (README). 0: B.4 as printed.
  double g_va_fplus = 1.53586;
  // Swing, Eq. B.5-B.8 / 3.29-3.32.
  double g_bfa_y = 1.0;       // G_BFA^y (not in Table B.1: README)
  double g_bfa_ls = 238.2;    // G_BFA^{l,S}, 1/m
  double g_ip_y = 0.641521;   // G_IP^y (not in Table B.1: README, 1)
  double g_ip_ls = 238.2;     // G_IP^{l,S}, 1/m
  double l_off_ip = 0.000247;   // m, l_off,IP (Table B.1 lists l_off,BFA only: README)
  double g_va_y = 0.738558;   // G_VA^Y (0.836)
  double c_va = 0.141756;     // C_VA (0.161)
  double g_bfp_y = 0.313156;  // G_BFP^Y (0.242)
  double c_bfp = 0.199;       // C_BFP
  double g_bfp_f_sw = 0.379;  // G_BFP^F of Eq. B.8 (Table B.1, PF-gain rows)
};

struct ForeReflexParams {
  std::array<double, kForeMuscles> s0 = {0.01, 0.01, 0.01, 0.01, 0.01, 0.01};  // S_0 (README)
  // Stance, Eq. B.9-B.14.
  // Defaults: the robot's, as for the hindlimb.
  double g_sf_f = 6.00278;    // G_SF^F (also in Eq. B.11, as printed; Table B.1: 6.952)
  double g_sf_l = 50.2;       // G_SF^l, 1/m (row "G_SF^l, G_SE^l")
  double l_off_sf = 0.000073;   // m, l_off,SF
  double g_sf_fa = 2.78851;   // G_SF^{F,A} (2.02)
  double g_se_f = 255.199;    // G_SE^F
  double g_se_l = 50.2;       // G_SE^l, 1/m
  double c_ee = 0.582704;     // C_EE (0.73)
  double g_wf_f = 1.0;        // G_WF^F of Eq. B.13 (not in Table B.1: README)
  double c_wf = 0.2058;       // C_WF
  // Swing, Eq. B.15-B.20 / 3.33-3.38.
  double g_sf_y = 0.009;      // G_SF^Y
  double g_sf_ls = 569.6;     // G_SF^l of Eq. B.15 (the second "G_SF^l" row: README)
  double g_se_y = 0.009;      // G_SE^Y
  double g_ee_y = 0.354457;   // G_EE^Y (0.017)
  double g_ee_l = 543.8;      // G_EE^l, 1/m (row "G_EF^l, G_EE^l")
  double g_ef_y = 0.22406;    // G_EF^Y (0.017)
  double g_ef_l = 543.8;      // G_EF^l, 1/m
  double l_off_ef = 0.001085;   // m, l_off,EF
  double g_we_y = 0.017;      // G_WE^Y (not in Table B.1: README)
  double g_wf_y = 0.017;      // G_WF^Y (not in Table B.1: README)
};

struct ReflexParams {
  HindReflexParams hind;
  ForeReflexParams fore;
  double length_scale = 0.05;  // δ = length_scale (l_CE - l_opt): thesis length units per m
};

// Throws std::invalid_argument naming the first non-finite field (or length_scale <= 0).
void validate(const ReflexParams& params);

// The gains as the thesis gives them: Table B.1's optimized values (and the README's choices
// where it gives none), Eq. B.4 without the F+ term. The in-class defaults above are the
// robot's, tuned from these by `felis optimize stability` (README, "Parameters").
ReflexParams table_b1_reflex_params();

// Inputs of one leg's laws. For a hindlimb A, B, C = contralateral hindlimb, ipsilateral
// forelimb, contralateral forelimb (App. B.1); for a forelimb the same roles mirrored
// (contralateral forelimb, ipsilateral hindlimb, contralateral hindlimb; README).
struct ReflexInputs {
  bool swing = false;          // phase of the leg: swing laws (B.5-B.8, B.15-B.20) or stance
  double f_leg = 0;            // F_leg
  double f_a = 0, f_b = 0, f_c = 0;  // F_leg^A, F_leg^B, F_leg^C
  std::array<double, 4> y{};   // PF activations θ_1..4 of the leg (Y of the laws)
  std::array<double, kMaxMuscles> stretch{};  // l_CE - l_opt per muscle, m (unscaled)
  std::array<double, kMaxMuscles> force{};    // F / F_max per muscle, of the last tick (F+)
  std::array<double, 4> l_ct{};  // hind: l_CT,1 (BFA), l_CT,2 (IP); fore: l_CT,3..6 (SF,SE,EE,EF)
};

// Raw stimulations (not yet clipped to [S_min, 1]; the muscle clips them).
std::array<double, kHindMuscles> hind_stimulation(const ReflexParams& params,
                                                  const ReflexInputs& in);
std::array<double, kForeMuscles> fore_stimulation(const ReflexParams& params,
                                                  const ReflexInputs& in);

}  // namespace felis::locomotion
