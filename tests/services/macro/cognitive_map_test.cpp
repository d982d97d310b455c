// The cognitive map (Th. 4.1): traversability for this embodiment, segment costs on the mesh,
// obstacle reports, experience, and incremental updates of the CGAL triangulation.
#include "felis/cognitive_map/cognitive_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace {

using felis::cognitive_map::CognitiveMap;
using felis::cognitive_map::Embodiment;
using felis::cognitive_map::grid_map;
using felis::cognitive_map::Label;
using felis::cognitive_map::MapNode;
using felis::cognitive_map::under_the_head;
using felis::cognitive_map::ObstacleReport;
using felis::cognitive_map::Traversal;
using Eigen::Vector2d;

constexpr double kDeg = M_PI / 180.0;

CognitiveMap ramp(double angle_deg, double spacing = 0.2) {
  const double grade = std::tan(angle_deg * kDeg);
  return grid_map(16, 8, 0.0, 0.0, spacing, [grade](double x, double) { return grade * x; });
}

TEST(CognitiveMap, Accepts20DegRampAndRejectsSlopeAboveTheRobotsMax) {
  const auto ok = ramp(20);
  EXPECT_TRUE(std::isfinite(ok.segment_cost({0.1, 0.7}, {2.9, 0.7})));
  EXPECT_TRUE(std::isfinite(ok.segment_cost({2.9, 0.7}, {0.1, 0.7})));
  EXPECT_TRUE(ok.traversable({1.5, 0.7}));
  const auto steep = ramp(35);
  EXPECT_FALSE(std::isfinite(steep.segment_cost({0.1, 0.7}, {2.9, 0.7})));
  EXPECT_FALSE(steep.traversable({1.5, 0.7}));
}

TEST(CognitiveMap, RejectsAStepAboveMaxStepAndAcceptsALowOne) {
  const auto step_of = [](double height) {
    return grid_map(16, 8, 0.0, 0.0, 0.05, [height](double x, double) { return x > 0.38 ? height : 0.0; });
  };
  EXPECT_FALSE(std::isfinite(step_of(0.15).segment_cost({0.1, 0.2}, {0.7, 0.2})));
  EXPECT_TRUE(std::isfinite(step_of(0.03).segment_cost({0.1, 0.2}, {0.7, 0.2})));
}

TEST(CognitiveMap, FlatGroundCostsItsLengthAndSlopesCostMoreUphillThanDownhill) {
  const auto flat = ramp(0);
  EXPECT_NEAR(flat.segment_cost({0.1, 0.5}, {2.1, 0.9}), std::hypot(2.0, 0.4), 1e-9);
  const auto slope = ramp(15);
  const double up = slope.segment_cost({0.1, 0.7}, {2.9, 0.7});
  const double down = slope.segment_cost({2.9, 0.7}, {0.1, 0.7});
  EXPECT_GT(up, down);
  EXPECT_GT(down, 2.8);
}

TEST(CognitiveMap, SegmentCostIsAdditiveAlongALine) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 0.05);
  auto map = grid_map(12, 12, 0.0, 0.0, 0.25, [&](double, double) { return u(rng); });
  const Vector2d a(0.2, 0.3), c(2.6, 1.7);
  const Vector2d mid = 0.5 * (a + c);
  EXPECT_NEAR(map.segment_cost(a, c), map.segment_cost(a, mid) + map.segment_cost(mid, c), 1e-9);
}

TEST(CognitiveMap, WallLabelsBlockAndLeavingTheMeshIsInfinite) {
  auto map = ramp(0);
  for (std::uint32_t j = 0; j < 8; ++j) map.upsert({j * 16 + 8, {8 * 0.2, j * 0.2, 0.0}, Eigen::Vector3d::UnitZ(), Label::kWall});
  EXPECT_FALSE(std::isfinite(map.segment_cost({0.5, 0.7}, {2.5, 0.7})));
  EXPECT_TRUE(std::isfinite(map.segment_cost({0.5, 0.7}, {1.3, 0.7})));
  EXPECT_FALSE(std::isfinite(map.segment_cost({0.5, 0.7}, {-1.0, 0.7})));
}

// A wall of nodes along x = 1.6 for y <= 0.8 (0.2 m grid): passing its end costs more the closer
// it keeps, and nothing with wall_weight 0; far from it the cost is that of flat ground.
TEST(CognitiveMap, WallsRaiseTheCostNearThemSoThatPathsKeepTheBodyOffTheirEnds) {
  const auto walled = [](double weight) {
    Embodiment e;
    e.wall_weight = weight;
    auto map = grid_map(16, 16, 0.0, 0.0, 0.2, [](double, double) { return 0.0; }, e);
    for (std::uint32_t j = 0; j <= 4; ++j) map.upsert({j * 16 + 8, {1.6, j * 0.2, 0.0}, Eigen::Vector3d::UnitZ(), Label::kWall});
    return map;
  };
  const auto map = walled(4.0), plain = walled(0.0);
  const double close = map.segment_cost({0.5, 1.2}, {2.7, 1.2});  // 0.4 m past the wall's end
  const double wide = map.segment_cost({0.5, 2.0}, {2.7, 2.0});   // 1.2 m past it
  EXPECT_GT(close, plain.segment_cost({0.5, 1.2}, {2.7, 1.2}) * 1.1);
  EXPECT_GT(close, wide * 1.1);
  EXPECT_NEAR(wide, plain.segment_cost({0.5, 2.0}, {2.7, 2.0}), 1e-9);
  EXPECT_NEAR(wide, 2.2, 1e-9);
}

TEST(CognitiveMap, ObstacleReportBlocksItsFootprintRaisesCostAroundItAndClears) {
  auto map = grid_map(30, 30, 0.0, 0.0, 0.1, [](double, double) { return 0.0; });
  const double before = map.segment_cost({0.2, 1.5}, {2.8, 1.5});
  const double beside_before = map.segment_cost({0.2, 2.2}, {2.8, 2.2});
  map.report_obstacle({7, {1.5, 1.5}, {0.15, 0.1}});
  EXPECT_FALSE(std::isfinite(map.segment_cost({0.2, 1.5}, {2.8, 1.5})));
  EXPECT_FALSE(map.traversable({1.5, 1.5}));
  const double beside = map.segment_cost({0.2, 2.2}, {2.8, 2.2});
  EXPECT_GT(beside, beside_before * 1.01);
  EXPECT_TRUE(std::isfinite(beside));
  EXPECT_TRUE(map.clear_obstacle(7));
  EXPECT_NEAR(map.segment_cost({0.2, 1.5}, {2.8, 1.5}), before, 1e-12);
}

TEST(ObstacleMemory, UnderTheHeadMeansTheFootprintWithinTheDistanceOfTheBase) {
  const Eigen::Vector2d base(1.0, 2.0);
  const ObstacleReport box{1, {1.5, 2.0}, {0.1, 0.2}};  // nearest point 0.4 m ahead
  EXPECT_TRUE(under_the_head(base, 0.6, box));
  EXPECT_FALSE(under_the_head(base, 0.35, box));
  EXPECT_TRUE(under_the_head({1.5, 2.1}, 1e-9, box));  // inside the footprint
  EXPECT_FALSE(under_the_head({1.0, 1.0}, 0.6, box));  // 0.89 m off its corner
}

TEST(CognitiveMap, FailuresLowerTheSuccessEstimateAndRaiseTheCost) {
  auto map = ramp(5);
  const double before = map.segment_cost({0.5, 0.7}, {2.5, 0.7});
  for (int i = 0; i < 5; ++i) map.record_traversal(Traversal{{0.5, 0.7}, {2.5, 0.7}, false});
  const double after = map.segment_cost({0.5, 0.7}, {2.5, 0.7});
  EXPECT_GT(after, 1.5 * before);
  double min_success = 1;
  for (const auto& f : map.faces()) min_success = std::min(min_success, f.success);
  EXPECT_LT(min_success, 0.6);
}

TEST(CognitiveMap, InsertsMovesAndRemovalsKeepTheTriangulationValid) {
  CognitiveMap map;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> xy(0.0, 5.0), z(0.0, 0.1);
  for (std::uint32_t id = 0; id < 400; ++id) map.upsert({id, {xy(rng), xy(rng), z(rng)}, Eigen::Vector3d::UnitZ(), Label::kSafeGround});
  EXPECT_TRUE(map.is_valid());
  EXPECT_EQ(map.size(), 400u);
  const auto rev = map.revision();
  for (std::uint32_t id = 0; id < 400; id += 3) map.upsert({id, {xy(rng), xy(rng), z(rng)}, Eigen::Vector3d::UnitZ(), Label::kSafeGround});
  for (std::uint32_t id = 1; id < 400; id += 5) EXPECT_TRUE(map.remove(id));
  EXPECT_FALSE(map.remove(1));
  EXPECT_GT(map.revision(), rev);
  EXPECT_TRUE(map.is_valid());
  EXPECT_EQ(map.size(), 400u - 80u);
  // A node on the x-y of another replaces it.
  const auto other = *map.node(0);
  map.upsert({1000, other.position + Eigen::Vector3d(0.0001, 0, 0.05), Eigen::Vector3d::UnitZ(), Label::kSafeGround});
  EXPECT_FALSE(map.node(0).has_value());
  EXPECT_TRUE(map.node(1000).has_value());
  EXPECT_TRUE(map.is_valid());
  for (const auto& e : map.edges()) {
    EXPECT_TRUE(map.node(e.a).has_value());
    EXPECT_TRUE(map.node(e.b).has_value());
  }
}

TEST(CognitiveMap, RefusesNonFiniteInputAndBadEmbodimentsByField) {
  CognitiveMap map;
  EXPECT_THROW(map.upsert({1, {NAN, 0, 0}, Eigen::Vector3d::UnitZ(), Label::kSafeGround}), std::invalid_argument);
  EXPECT_THROW(map.report_obstacle({1, {0, 0}, {-1, 0}}), std::invalid_argument);
  Embodiment e;
  e.max_slope = -1;
  try {
    CognitiveMap bad(e);
    FAIL() << "accepted a negative max slope";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("max_slope"), std::string::npos) << error.what();
  }
}

}  // namespace
