// Rung affordance (Th. 5.4.3, Alg. 14-15, Eq. 5.34-5.39) on a synthetic vertical ladder.
#include "felis/attention/rungs.h"

#include <cmath>
#include <iostream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "felis/attention/perception.h"
#include "synthetic_scene.h"

namespace felis::attention {
namespace {

using synthetic::Noise;
using synthetic::Scene;

// The ladder of Th. 5.4.5: four rungs 455 mm long, 180 mm apart, the top one at 710 mm.
constexpr float kRungHeights[4] = {0.17f, 0.35f, 0.53f, 0.71f};
constexpr float kRungLength = 0.455f, kRungThickness = 0.025f, kLadderX = 1.0f;

Scene ladder(bool with_rungs) {
  Scene s;
  s.floor(0.0f, 2.0f, -1.0f, 1.0f);
  if (with_rungs) {
    for (float z : kRungHeights) {
      s.box(Eigen::Vector3f(kLadderX, 0.0f, z - kRungThickness / 2), Eigen::Vector3f(kRungThickness, kRungLength, kRungThickness));
    }
  }
  return s;
}

struct LadderRun {
  PerceptionParams p;
  RungParams rp;
  PerceptionState st{p};
  RungState rungs{p.gng, rp};
};

// DD-GNG with the attention on the ladder (as the ladder behaviour directs it), then the rungs.
void run(LadderRun& r, const std::vector<ipc::PointXyz>& cloud, int frames) {
  const AttentionSphere sphere{Eigen::Vector3f(kLadderX, 0.0f, 0.44f), 0.45f};
  for (int f = 0; f < frames; ++f) {
    gng_step(r.p.gng, r.st.gng, cloud, {&sphere, 1});
    segment(r.p.segmentation, r.st.gng, r.st.segmentation);
    affordance_step(r.p.affordance, r.st.gng, r.st.segmentation, r.st.affordance, AffordanceInput{f * 22'222'222LL, 0, 0});
    rung_step(r.rp, r.st.gng, r.st.affordance, r.rungs);
  }
}

TEST(RungParams, InvalidValuesAreRejectedNamingTheField) {
  RungParams p;
  p.outlier_radius = p.inlier_radius / 2;
  try {
    p.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rungs.outlier_radius"), std::string::npos) << e.what();
  }
  p = {};
  p.age_detected = p.age_initial;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

TEST(Rungs, FourLadderRungsAreDetectedWhereTheyAre) {
  LadderRun r;
  r.p.segmentation.viewpoint = r.p.affordance.viewpoint = Eigen::Vector3f(0.0f, 0.0f, 0.5f);
  const auto cloud = synthetic::sample_uniform(ladder(true), 100000, Noise{0.003f, 0.0f, 41});
  run(r, cloud, 400);
  bool found[4] = {};
  int detected = 0;
  for (const Rung& g : r.rungs.rungs) {
    if (!g.detected) {
      std::cout << "candidate " << g.id << " mid " << (0.5f * (g.start + g.end)).transpose() << " length " << g.length()
                << " theta " << g.evaluation << " c_i " << g.inliers << " c_o " << g.outliers << " age " << g.age << "\n";
      continue;
    }
    ++detected;
    const Eigen::Vector3f mid = 0.5f * (g.start + g.end);
    const Eigen::Vector3f dir = (g.end - g.start).normalized();
    std::cout << "rung " << g.id << " mid " << mid.transpose() << " length " << g.length() << " theta " << g.evaluation
              << " c_i " << g.inliers << " c_o " << g.outliers << " diameter " << g.diameter << " age " << g.age
              << (g.safe ? " safe" : " unsafe") << "\n";
    int k = -1;
    for (int i = 0; i < 4; ++i) {
      if (std::abs(mid.z() - kRungHeights[i]) < 0.03f) k = i;
    }
    ASSERT_GE(k, 0) << "detected rung at height " << mid.z() << " matches none";
    EXPECT_FALSE(found[k]) << "rung " << k << " detected twice";
    found[k] = true;
    EXPECT_NEAR(mid.x(), kLadderX, 0.03f);
    EXPECT_NEAR(mid.y(), 0.0f, 0.05f);
    EXPECT_GT(std::abs(dir.y()), 0.95f) << "axis not along the rung";
    EXPECT_GT(g.length(), 0.7f * kRungLength);
    EXPECT_LT(g.length(), 1.15f * kRungLength);
    EXPECT_LE(g.diameter, r.rp.tightness);
    EXPECT_TRUE(g.safe);
  }
  EXPECT_EQ(detected, 4);
}

TEST(Rungs, FlatFloorHasNoRungs) {
  LadderRun r;
  r.p.segmentation.viewpoint = r.p.affordance.viewpoint = Eigen::Vector3f(0.0f, 0.0f, 0.5f);
  const auto cloud = synthetic::sample_uniform(ladder(false), 60000, Noise{0.003f, 0.0f, 42});
  const AttentionSphere sphere{Eigen::Vector3f(kLadderX, 0.0f, 0.0f), 0.45f};
  for (int f = 0; f < 200; ++f) {
    gng_step(r.p.gng, r.st.gng, cloud, {&sphere, 1});
    segment(r.p.segmentation, r.st.gng, r.st.segmentation);
    affordance_step(r.p.affordance, r.st.gng, r.st.segmentation, r.st.affordance, AffordanceInput{});
    rung_step(r.rp, r.st.gng, r.st.affordance, r.rungs);
  }
  int detected = 0;
  for (const Rung& g : r.rungs.rungs) detected += g.detected;
  EXPECT_EQ(detected, 0);
}

// Grasp affordance on an object (Th. 3.1.3.2, Eq. 3.7-3.14): a 25 mm post standing 0.4 m tall on
// the floor is a grasp axis along the vertical when any tilt is allowed (max_tilt pi/2), with the
// approach from the viewer's side (+x) and a safe zone between its ends; as a rung (level axes
// only, the default 30 deg) it is not.
TEST(Rungs, AnUprightPostIsAFreeGraspButNoRung) {
  Scene scene;
  scene.floor(0.0f, 2.0f, -1.0f, 1.0f);
  scene.box(Eigen::Vector3f(1.0f, 0.0f, 0.0f), Eigen::Vector3f(0.025f, 0.025f, 0.4f));
  const auto cloud = synthetic::sample_uniform(scene, 100000, Noise{0.003f, 0.0f, 43});
  const AttentionSphere sphere{Eigen::Vector3f(1.0f, 0.0f, 0.25f), 0.3f};
  for (const float max_tilt : {1.5707964f, 0.5236f}) {
    LadderRun r;
    r.p.segmentation.viewpoint = r.p.affordance.viewpoint = Eigen::Vector3f(0.0f, 0.0f, 0.5f);
    r.rp.max_tilt = max_tilt;
    r.rp.max_length = 0.5f;
    for (int f = 0; f < 400; ++f) {
      gng_step(r.p.gng, r.st.gng, cloud, {&sphere, 1});
      segment(r.p.segmentation, r.st.gng, r.st.segmentation);
      affordance_step(r.p.affordance, r.st.gng, r.st.segmentation, r.st.affordance, AffordanceInput{f * 22'222'222LL, 0, 0});
      rung_step(r.rp, r.st.gng, r.st.affordance, r.rungs, &r.st.segmentation);
    }
    int detected = 0;
    for (const Rung& g : r.rungs.rungs) {
      if (!g.detected) continue;
      ++detected;
      const Eigen::Vector3f mid = 0.5f * (g.start + g.end);
      EXPECT_NEAR(mid.x(), 1.0f, 0.02f);
      EXPECT_NEAR(mid.y(), 0.0f, 0.02f);
      EXPECT_GT(std::abs((g.end - g.start).normalized().z()), 0.95f) << "axis not along the post";
      EXPECT_GT(g.length(), 0.2f);
      EXPECT_LE(g.diameter, r.rp.tightness);
      EXPECT_TRUE(g.safe);
      EXPECT_GT(g.grasp_direction.x(), 0.7f) << "approach from the viewer, got " << g.grasp_direction.transpose();
    }
    if (max_tilt > 1.0f) {
      EXPECT_EQ(detected, 1) << "free grasp";
    } else {
      EXPECT_EQ(detected, 0) << "rung";
    }
  }
}

}  // namespace
}  // namespace felis::attention
