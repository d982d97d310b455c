#include "felis/locomotion/reflex.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace felis::locomotion {
namespace {

void finite(double v, const char* field) {
  if (!std::isfinite(v)) {
    throw std::invalid_argument(std::string("reflex: ") + field + ": " + std::to_string(v) +
                                " (expected finite)");
  }
}

}  // namespace

void validate(const ReflexParams& p) {
  const HindReflexParams& h = p.hind;
  const ForeReflexParams& f = p.fore;
  for (std::size_t m = 0; m < kHindMuscles; ++m) finite(h.s0[m], "hind.s0");
  for (std::size_t m = 0; m < kForeMuscles; ++m) finite(f.s0[m], "fore.s0");
  const std::pair<double, const char*> fields[] = {
      {h.g_bfa_f, "hind.g_bfa_f"}, {h.g_bfa_l, "hind.g_bfa_l"}, {h.g_ip_f, "hind.g_ip_f"},
      {h.g_ip_l, "hind.g_ip_l"}, {h.l_off_bfa, "hind.l_off_bfa"}, {h.c_bfp_st, "hind.c_bfp_st"},
      {h.g_bfp_f_st, "hind.g_bfp_f_st"}, {h.g_va_f, "hind.g_va_f"},
      {h.g_va_fplus, "hind.g_va_fplus"}, {h.g_bfa_y, "hind.g_bfa_y"},
      {h.g_bfa_ls, "hind.g_bfa_ls"}, {h.g_ip_y, "hind.g_ip_y"}, {h.g_ip_ls, "hind.g_ip_ls"},
      {h.l_off_ip, "hind.l_off_ip"}, {h.g_va_y, "hind.g_va_y"}, {h.c_va, "hind.c_va"},
      {h.g_bfp_y, "hind.g_bfp_y"}, {h.c_bfp, "hind.c_bfp"}, {h.g_bfp_f_sw, "hind.g_bfp_f_sw"},
      {f.g_sf_f, "fore.g_sf_f"}, {f.g_sf_l, "fore.g_sf_l"}, {f.l_off_sf, "fore.l_off_sf"},
      {f.g_sf_fa, "fore.g_sf_fa"}, {f.g_se_f, "fore.g_se_f"}, {f.g_se_l, "fore.g_se_l"},
      {f.c_ee, "fore.c_ee"}, {f.g_wf_f, "fore.g_wf_f"}, {f.c_wf, "fore.c_wf"},
      {f.g_sf_y, "fore.g_sf_y"}, {f.g_sf_ls, "fore.g_sf_ls"}, {f.g_se_y, "fore.g_se_y"},
      {f.g_ee_y, "fore.g_ee_y"}, {f.g_ee_l, "fore.g_ee_l"}, {f.g_ef_y, "fore.g_ef_y"},
      {f.g_ef_l, "fore.g_ef_l"}, {f.l_off_ef, "fore.l_off_ef"}, {f.g_we_y, "fore.g_we_y"},
      {f.g_wf_y, "fore.g_wf_y"}};
  for (const auto& [value, name] : fields) finite(value, name);
  if (!std::isfinite(p.length_scale) || p.length_scale <= 0) {
    throw std::invalid_argument("reflex: length_scale: " + std::to_string(p.length_scale) +
                                " (expected > 0)");
  }
}

ReflexParams table_b1_reflex_params() {
  ReflexParams p;
  HindReflexParams& h = p.hind;
  h.s0 = {0.01, 0.01, 0.01, 0.01};
  h.g_bfa_f = 3.455;
  h.g_bfa_l = 1080;
  h.g_ip_f = 3.455;
  h.g_ip_l = 1080;
  h.l_off_bfa = 0.000247;
  h.c_bfp_st = 0.9846;
  h.g_bfp_f_st = 3.51;
  h.g_va_f = 3.51;
  h.g_va_fplus = 0.0;
  h.g_bfa_y = 1.0;
  h.g_bfa_ls = 238.2;
  h.g_ip_y = 1.0;
  h.g_ip_ls = 238.2;
  h.l_off_ip = 0.000247;
  h.g_va_y = 0.836;
  h.c_va = 0.161;
  h.g_bfp_y = 0.242;
  h.c_bfp = 0.199;
  h.g_bfp_f_sw = 0.379;
  ForeReflexParams& f = p.fore;
  f.s0 = {0.01, 0.01, 0.01, 0.01, 0.01, 0.01};
  f.g_sf_f = 6.952;
  f.g_sf_l = 50.2;
  f.l_off_sf = 0.000073;
  f.g_sf_fa = 2.02;
  f.g_se_f = 255.199;
  f.g_se_l = 50.2;
  f.c_ee = 0.73;
  f.g_wf_f = 1.0;
  f.c_wf = 0.2058;
  f.g_sf_y = 0.009;
  f.g_sf_ls = 569.6;
  f.g_se_y = 0.009;
  f.g_ee_y = 0.017;
  f.g_ee_l = 543.8;
  f.g_ef_y = 0.017;
  f.g_ef_l = 543.8;
  f.l_off_ef = 0.001085;
  f.g_we_y = 0.017;
  f.g_wf_y = 0.017;
  p.length_scale = 0.05;
  return p;
}

std::array<double, kHindMuscles> hind_stimulation(const ReflexParams& p, const ReflexInputs& in) {
  const HindReflexParams& g = p.hind;
  const double l_bfa = p.length_scale * in.stretch[kBfa];
  const double l_ip = p.length_scale * in.stretch[kIp];
  const double y_ip = in.y[kIp];
  const double y_bfp = in.y[kBfp];
  std::array<double, kHindMuscles> s{};
  if (!in.swing) {
    s[kBfa] = g.s0[kBfa] + g.g_bfa_f * in.f_leg * g.g_bfa_l * (l_bfa - g.l_off_bfa);  // Eq. B.1
    s[kIp] = g.s0[kIp] + g.g_ip_f * in.f_leg * g.g_ip_l * (l_ip - g.l_off_bfa);       // Eq. B.2
    s[kBfp] = g.s0[kBfp] + g.c_bfp_st - g.g_bfp_f_st * in.f_a * in.f_b;             // Eq. B.3
    s[kVa] = g.s0[kVa] + g.g_va_f * in.f_a * in.f_b +
             g.g_va_fplus * in.force[kVa];                                           // Eq. B.4, F+
  } else {
    const double l_ct1 = in.l_ct[0];
    const double l_ct2 = in.l_ct[1];
    s[kBfa] = g.s0[kBfa] - g.g_bfa_y * y_ip +
              g.g_bfa_ls * (l_bfa - g.l_off_bfa - l_ct1);                             // Eq. 3.29
    s[kIp] = g.s0[kIp] + g.g_ip_y * y_ip + g.g_ip_ls * (l_ip - g.l_off_ip - l_ct2);   // Eq. 3.30
    s[kVa] = g.s0[kVa] - g.g_va_y * y_ip + g.c_va;                                    // Eq. 3.31
    s[kBfp] = g.s0[kBfp] + g.g_bfp_y * y_bfp - g.c_bfp + g.g_bfp_f_sw * in.f_leg;     // Eq. 3.32
  }
  return s;
}

std::array<double, kForeMuscles> fore_stimulation(const ReflexParams& p, const ReflexInputs& in) {
  const ForeReflexParams& g = p.fore;
  const double l_sf = p.length_scale * in.stretch[kSf];
  const double l_ee = p.length_scale * in.stretch[kEe];
  const double l_ef = p.length_scale * in.stretch[kEf];
  // App. B.2 has four PF neurons for six muscles: the wrist follows the elbow (README).
  const double y_sf = in.y[0], y_se = in.y[1], y_ee = in.y[2], y_ef = in.y[3];
  const double y_we = y_ee, y_wf = y_ef;
  std::array<double, kForeMuscles> s{};
  if (!in.swing) {
    s[kSf] = g.s0[kSf] + g.g_sf_f * in.f_leg * g.g_sf_l * (l_sf - g.l_off_sf) +
             g.g_sf_fa * in.f_a;                                                     // Eq. B.9
    s[kSe] = g.s0[kSe] - g.g_se_f * in.f_a * g.g_se_l * (l_sf - g.l_off_sf);         // Eq. B.10
    s[kEe] = g.s0[kEe] + g.g_sf_f * in.f_a + g.c_ee;                                 // Eq. B.11
    s[kEf] = g.s0[kEf];                                                              // Eq. B.12
    s[kWe] = g.s0[kWe] + g.g_wf_f * in.f_a;                                          // Eq. B.13
    s[kWf] = g.s0[kWf] + g.c_wf;                                                     // Eq. B.14
  } else {
    s[kSf] = g.s0[kSf] + g.g_sf_y * y_sf + g.g_sf_ls * (l_sf - g.l_off_sf - in.l_ct[0]);  // 3.33
    s[kSe] = g.s0[kSe] - g.g_se_y * y_se + g.g_se_l * (l_sf - g.l_off_sf - in.l_ct[1]);   // 3.34
    s[kEe] = g.s0[kEe] - g.g_ee_y * y_ee +
             g.g_ee_l * y_ee * (l_ee - (-g.l_off_ef - in.l_ct[2]));                       // 3.35
    s[kEf] = g.s0[kEf] - g.g_ef_y * (1.0 - y_ef) +
             g.g_ef_l * y_ef * (l_ef - g.l_off_ef - in.l_ct[3]);                          // 3.36
    s[kWe] = g.s0[kWe] + g.g_we_y * y_we;                                                 // 3.37
    s[kWf] = g.s0[kWf] + g.g_wf_y * (1.0 - y_wf);                                         // 3.38
  }
  return s;
}

}  // namespace felis::locomotion
