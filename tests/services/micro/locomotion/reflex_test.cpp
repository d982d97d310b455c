// Stimulation laws of Th. App. B against values computed by hand (python, from the printed
// equations and Table B.1) for fixed inputs. Stretch values are l_CE - l_opt in m; the laws see
// them times length_scale = 0.05.
#include "felis/locomotion/reflex.h"

#include <cmath>

#include <gtest/gtest.h>

namespace felis::locomotion {
namespace {

ReflexInputs hind_inputs(bool swing) {
  ReflexInputs in;
  in.swing = swing;
  in.f_leg = 0.3;
  in.f_a = 0.2;
  in.f_b = 0.25;
  in.f_c = 0.1;
  in.y = {0.8, 0.0, 0.6, 0.0};
  in.stretch[kBfa] = 0.01;
  in.stretch[kIp] = -0.004;
  in.l_ct = {0.0001, 0, 0, 0};
  return in;
}

ReflexInputs fore_inputs(bool swing) {
  ReflexInputs in;
  in.swing = swing;
  in.f_leg = 0.3;
  in.f_a = 0.2;
  in.f_b = 0.25;
  in.y = {0.9, 0.4, 0.7, 0.5};
  in.stretch[kSf] = 0.006;
  in.stretch[kEe] = -0.002;
  in.stretch[kEf] = 0.012;
  return in;
}

TEST(Reflex, HindlimbStanceMatchesEqB1ToB4) {
  const ReflexParams p = table_b1_reflex_params();
  const auto s = hind_stimulation(p, hind_inputs(false));
  EXPECT_NEAR(s[kBfa], 0.29321326, 1e-9);   // B.1
  EXPECT_NEAR(s[kIp], -0.49038074, 1e-9);   // B.2
  EXPECT_NEAR(s[kBfp], 0.8191, 1e-9);       // B.3
  EXPECT_NEAR(s[kVa], 0.1855, 1e-9);        // B.4
}

TEST(Reflex, HindlimbSwingMatchesEqB5ToB8WithCtOffset) {
  const ReflexParams p = table_b1_reflex_params();
  const auto s = hind_stimulation(p, hind_inputs(true));
  EXPECT_NEAR(s[kBfa], -0.7535554, 1e-9);   // B.5 / 3.29 with l_CT,1 = 0.1 mm
  EXPECT_NEAR(s[kIp], 0.7035246, 1e-9);     // B.6 / 3.30
  EXPECT_NEAR(s[kVa], -0.4978, 1e-9);       // B.7 / 3.31
  EXPECT_NEAR(s[kBfp], 0.0699, 1e-9);       // B.8 / 3.32
}

TEST(Reflex, ForelimbStanceMatchesEqB9ToB14) {
  const ReflexParams p = table_b1_reflex_params();
  const auto s = fore_stimulation(p, fore_inputs(false));
  EXPECT_NEAR(s[kSf], 0.43776624624, 1e-9);   // B.9
  EXPECT_NEAR(s[kSe], -0.57161893692, 1e-9);  // B.10
  EXPECT_NEAR(s[kEe], 2.1304, 1e-9);          // B.11
  EXPECT_NEAR(s[kEf], 0.01, 1e-12);           // B.12
  EXPECT_NEAR(s[kWe], 0.21, 1e-9);            // B.13
  EXPECT_NEAR(s[kWf], 0.2158, 1e-9);          // B.14
}

TEST(Reflex, ForelimbSwingMatchesEqB15ToB20) {
  const ReflexParams p = table_b1_reflex_params();
  const auto s = fore_stimulation(p, fore_inputs(true));
  EXPECT_NEAR(s[kSf], 0.1473992, 1e-9);   // B.15
  EXPECT_NEAR(s[kEe], 0.3730501, 1e-9);   // B.17
  EXPECT_NEAR(s[kEf], -0.1303715, 1e-9);  // B.18
  EXPECT_NEAR(s[kWf], 0.0185, 1e-12);     // B.20
}

TEST(Reflex, VastiiOwnForceFeedbackActsInStanceOnly) {
  ReflexParams p = table_b1_reflex_params();
  p.hind.g_va_fplus = 1.2;
  ReflexInputs in = hind_inputs(false);
  const auto without = hind_stimulation(p, in);
  in.force[kVa] = 0.5;  // F_VA / F_max of the last tick
  const auto with = hind_stimulation(p, in);
  EXPECT_NEAR(with[kVa] - without[kVa], 1.2 * 0.5, 1e-12);  // B.4 + G_VA^{F+} F_VA / F_max
  for (std::size_t m : {kBfa, kIp, kBfp}) EXPECT_EQ(with[m], without[m]);
  in.swing = true;
  const auto swing_with = hind_stimulation(p, in);
  in.force[kVa] = 0;
  EXPECT_EQ(hind_stimulation(p, in), swing_with);  // B.7: no F+ term in swing
}

TEST(Reflex, TableB1ValuesAreTheThesisOnes) {
  const ReflexParams p = table_b1_reflex_params();
  EXPECT_EQ(p.hind.g_va_fplus, 0.0);  // B.4 as printed
  EXPECT_EQ(p.hind.c_bfp_st, 0.9846);
  EXPECT_EQ(p.hind.g_va_f, 3.51);
  EXPECT_EQ(p.fore.c_ee, 0.73);
  EXPECT_EQ(p.fore.g_sf_f, 6.952);
}

TEST(Reflex, CtOffsetsActOnlyInSwing) {
  const ReflexParams p = table_b1_reflex_params();
  ReflexInputs in = fore_inputs(false);
  const auto stance = fore_stimulation(p, in);
  in.l_ct = {0.001, 0.001, 0.001, 0.001};
  EXPECT_EQ(fore_stimulation(p, in), stance);
  in.swing = true;
  const auto with_ct = fore_stimulation(p, in);
  in.l_ct = {};
  const auto without = fore_stimulation(p, in);
  // Eq. 3.33: -G_SF^l l_CT,3.
  EXPECT_NEAR(with_ct[kSf] - without[kSf], -p.fore.g_sf_ls * 0.001, 1e-12);
}

TEST(Reflex, ValidateRejectsNonFiniteGain) {
  ReflexParams p;
  p.fore.g_ee_l = std::nan("");
  EXPECT_THROW(validate(p), std::invalid_argument);
}

}  // namespace
}  // namespace felis::locomotion
