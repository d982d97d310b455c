#include "felis/gait/gait_analysis.h"

#include <cmath>

#include <gtest/gtest.h>

namespace felis::gait {
namespace {

struct Pattern {
  double lateral_phase;  // lf footfall after lh, in strides
  double duty;
  double lr = 0.5;       // rh footfall after lh
};

// Footfall offsets of lf, rf, lh, rh in strides for a symmetrical gait (rf follows rh as lf
// follows lh).
std::array<double, kLegs> offsets(const Pattern& p) {
  return {p.lateral_phase, std::fmod(p.lr + p.lateral_phase, 1.0), 0.0, p.lr};
}

// 200 Hz contact forces: 15 N in stance with sensor chatter, 0 in swing with a 1-sample spike.
void append(GaitRecording& rec, const Pattern& p, double stride, int strides, double& t) {
  const auto off = offsets(p);
  const double t_start = t;
  const double dt = 0.005;
  for (; t < t_start + strides * stride - 1e-9; t += dt) {
    GaitSample s;
    s.t = t;
    for (std::size_t leg = 0; leg < kLegs; ++leg) {
      const double u = std::fmod((t - t_start) / stride - off[leg] + 2.0, 1.0);
      if (u < p.duty) {
        s.force[leg] = 15.0 + 2.0 * std::sin(40 * t);
      } else if (u < p.duty + 0.02) {
        s.force[leg] = 3.5;  // between the thresholds: hysteresis keeps the lift-off
      } else {
        const double mid = 0.5 * (1.0 + p.duty);  // a 1-sample spike mid-swing: debounced
        s.force[leg] = std::abs(u - mid) < 0.5 * dt / stride ? 6.0 : 0.0;
      }
    }
    s.x = 0.5 * t;
    s.y = 0.02 * t;
    s.yaw = 0.01 * t;
    rec.push_back(s);
  }
}

GaitAnalysis analyze(const Pattern& p, double stride = 1.0) {
  GaitRecording rec;
  double t = 0;
  append(rec, p, stride, 10, t);
  return analyze_gait(rec);
}

void expect_gait(const Pattern& p, GaitLabel label) {
  const GaitAnalysis a = analyze(p);
  ASSERT_GE(a.strides.size(), 8u);
  for (std::size_t k = 1; k < a.strides.size(); ++k) {
    const Stride& s = a.strides[k];
    EXPECT_EQ(s.label, label) << "stride " << k << " phase " << s.lateral_phase;
    EXPECT_NEAR(s.lateral_phase, p.lateral_phase, 0.02);
    EXPECT_NEAR(s.left_right_phase, p.lr, 0.02);
    EXPECT_NEAR(s.duty_mean, p.duty + 0.02, 0.02);
    EXPECT_NEAR(s.length, 0.5 * std::hypot(1.0, 0.04), 3e-3);  // footfalls on 5 ms samples
  }
  for (std::size_t leg = 0; leg < kLegs; ++leg) EXPECT_NEAR(a.duty_factor[leg], p.duty + 0.02, 0.02);
  ASSERT_FALSE(a.segments.empty());
  EXPECT_EQ(a.segments.back().label, label);
}

TEST(GaitAnalysis, LabelsWalk) { expect_gait({0.25, 0.7}, GaitLabel::kWalk); }
TEST(GaitAnalysis, LabelsAmble) { expect_gait({0.25, 0.35}, GaitLabel::kAmble); }
TEST(GaitAnalysis, LabelsPace) { expect_gait({0.0, 0.5}, GaitLabel::kPace); }
TEST(GaitAnalysis, LabelsTrot) { expect_gait({0.5, 0.5}, GaitLabel::kTrot); }
TEST(GaitAnalysis, LabelsSymmetricalWalk) { expect_gait({0.75, 0.6}, GaitLabel::kSymmetricalWalk); }

TEST(GaitAnalysis, LabelsBoundAsAsymmetric) {
  const GaitAnalysis a = analyze({0.5, 0.4, 0.0});
  ASSERT_GE(a.strides.size(), 8u);
  EXPECT_EQ(a.strides[3].label, GaitLabel::kAsymmetric);
}

TEST(GaitAnalysis, HysteresisAndDebounceGiveOneFootfallPerStride) {
  const GaitAnalysis a = analyze({0.25, 0.7});
  for (std::size_t leg = 0; leg < kLegs; ++leg) {
    EXPECT_GE(a.footfalls[leg].size(), 9u);
    EXPECT_LE(a.footfalls[leg].size(), 10u);
  }
}

TEST(GaitAnalysis, SpeedDistanceAndHeadingDrift) {
  const GaitAnalysis a = analyze({0.5, 0.5});
  EXPECT_NEAR(a.speed, 0.5 * std::hypot(1.0, 0.04), 1e-3);
  EXPECT_NEAR(a.heading_drift, 0.01, 1e-4);
  EXPECT_NEAR(a.lateral_deviation, 0.02 * 9.995, 1e-3);
  EXPECT_NE(to_json(a).find("\"label\":\"trot\""), std::string::npos);
}

TEST(GaitAnalysis, SegmentsFollowATransition) {
  GaitRecording rec;
  double t = 0;
  append(rec, {0.25, 0.7}, 1.0, 6, t);
  append(rec, {0.5, 0.5}, 0.6, 8, t);
  const GaitAnalysis a = analyze_gait(rec);
  ASSERT_GE(a.segments.size(), 2u);
  EXPECT_EQ(a.segments.front().label, GaitLabel::kWalk);
  EXPECT_EQ(a.segments.back().label, GaitLabel::kTrot);
  EXPECT_GE(a.segments.front().strides, 4u);
  EXPECT_GE(a.segments.back().strides, 6u);
  EXPECT_NEAR(a.segments.front().lateral_phase, 0.25, 0.02);
  EXPECT_NEAR(a.segments.front().duty_mean, 0.72, 0.02);
  EXPECT_NEAR(a.segments.front().speed, 0.5, 0.01);
  EXPECT_NEAR(a.segments.back().lateral_phase, 0.5, 0.02);
  EXPECT_NEAR(a.segments.back().duty_mean, 0.52, 0.02);
}

TEST(GaitAnalysis, SummaryOfAWindowAndTheGaitChangeAcrossIt) {
  GaitRecording rec;
  double t = 0;
  append(rec, {0.25, 0.7}, 1.0, 6, t);   // walk until 6 s
  append(rec, {0.25, 0.6}, 1.0, 6, t);   // the same order, every duty factor 0.1 lower
  const GaitAnalysis a = analyze_gait(rec);
  const GaitSummary before = summarize(a, 0.0, 6.0);
  const GaitSummary after = summarize(a, 6.0, 12.0);
  EXPECT_GE(before.strides, 4u);
  EXPECT_GE(after.strides, 4u);
  EXPECT_EQ(before.label, GaitLabel::kWalk);
  EXPECT_EQ(after.label, GaitLabel::kWalk);
  EXPECT_NEAR(before.lateral_phase, 0.25, 0.02);
  EXPECT_NEAR(before.duty[kLh], 0.72, 0.02);
  EXPECT_NEAR(after.duty[kLh], 0.62, 0.02);
  EXPECT_NEAR(before.speed, 0.5, 0.01);
  EXPECT_TRUE(gait_changed(before, after));                   // duty factors moved by 0.1
  EXPECT_FALSE(gait_changed(before, after, {0.05, 0.15}));    // not by 0.15
  EXPECT_FALSE(gait_changed(before, summarize(a, 0.0, 5.0)));  // the same gait
  EXPECT_FALSE(gait_changed(before, summarize(a, 20.0, 30.0)));  // no strides there
  EXPECT_EQ(summarize(a, 20.0, 30.0).label, GaitLabel::kNone);
}

TEST(GaitAnalysis, GaitChangeByLabelOrPhase) {
  GaitRecording rec;
  double t = 0;
  append(rec, {0.25, 0.7}, 1.0, 6, t);
  append(rec, {0.5, 0.7}, 1.0, 6, t);  // trot
  const GaitAnalysis a = analyze_gait(rec);
  const GaitSummary walk = summarize(a, 0.0, 6.0), trot = summarize(a, 6.0, 12.0);
  EXPECT_EQ(trot.label, GaitLabel::kTrot);
  EXPECT_TRUE(gait_changed(walk, trot));
  GaitSummary shifted = walk;
  shifted.lateral_phase = walk.lateral_phase + 0.06;
  EXPECT_TRUE(gait_changed(walk, shifted));
  shifted.lateral_phase = walk.lateral_phase + 0.03;
  EXPECT_FALSE(gait_changed(walk, shifted));
}

TEST(GaitAnalysis, ClassifyThresholds) {
  EXPECT_EQ(classify(0.95, 0.5, 0.5), GaitLabel::kPace);
  EXPECT_EQ(classify(0.12, 0.6, 0.5), GaitLabel::kWalk);
  EXPECT_EQ(classify(0.12, 0.4, 0.5), GaitLabel::kAmble);
  EXPECT_EQ(classify(0.59, 0.4, 0.5), GaitLabel::kTrot);
  EXPECT_EQ(classify(0.65, 0.4, 0.5), GaitLabel::kSymmetricalWalk);
  EXPECT_EQ(classify(-1, 0.4, 0.5), GaitLabel::kNone);
  EXPECT_NEAR(circular_mean({0.95, 0.05}), 0.0, 1e-12);
}

TEST(GaitAnalysis, StandingHasNoStrides) {
  GaitRecording rec;
  for (int k = 0; k < 400; ++k) {
    GaitSample s;
    s.t = 0.005 * k;
    s.force.fill(15.0);
    rec.push_back(s);
  }
  const GaitAnalysis a = analyze_gait(rec);
  EXPECT_TRUE(a.strides.empty());
  EXPECT_TRUE(a.footfalls[kLh].empty());  // in contact from the first sample: not a footfall
}

}  // namespace
}  // namespace felis::gait
