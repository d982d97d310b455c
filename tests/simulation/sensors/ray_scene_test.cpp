// RayScene: hits where the world geometry says, incremental updates, fan == single rays.
#include "felis/sim/ray_scene.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "felis/sim/random.h"
#include "felis/sim/worlds.h"

namespace felis::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

Box wall(double x, double appears_at = -1) {
  Box b;
  b.name = "wall";
  b.size = {0.2, 4.0, 2.0};
  b.pose = Eigen::Isometry3d(Eigen::Translation3d(x + 0.1, 0.0, 1.0));
  if (appears_at >= 0) b.appears_at = appears_at;
  return b;
}

TEST(RayScene, HitsFlatAndSlopedGround) {
  RayScene scene;
  EXPECT_THROW(scene.cast({0, 0, 1}, {0, 0, -1}, 0, 10), std::logic_error);
  World w = flat_world();
  EXPECT_TRUE(scene.update(w, 0.0));
  auto h = scene.cast({0.3, -0.2, 1.0}, {0, 0, -1}, 0, 10);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->distance, 1.0, 1e-6);
  EXPECT_EQ(h->object, -1);
  EXPECT_NEAR(h->cos_incidence, 1.0, 1e-6);
  EXPECT_FALSE(scene.cast({0, 0, 1}, {0, 0, 1}, 0, 10));
  EXPECT_FALSE(scene.cast({0, 0, 1}, {0, 0, -1}, 0, 0.9));

  w = slope_world(20 * kPi / 180);
  EXPECT_TRUE(scene.update(w, 0.0));
  for (double x : {-3.0, 0.0, 2.5, 40.0}) {
    h = scene.cast({x, 1.0, 30.0}, {0, 0, -1}, 0, 100);
    ASSERT_TRUE(h);
    EXPECT_NEAR(h->point.z(), w.ground.height(x, 1.0), 2e-5) << x;
    EXPECT_NEAR(h->cos_incidence, std::cos(20 * kPi / 180), 1e-5);
  }
}

TEST(RayScene, HeightFieldHitsAgreeWithTheWorldHeight) {
  RoughTerrainParams p;
  p.seed = 3;
  p.amplitude = 0.05;
  const World w = rough_world(p);
  RayScene scene;
  scene.update(w, 0.0);
  Rng rng(9);
  const HeightField& f = w.ground.field;
  for (int i = 0; i < 500; ++i) {
    // Inside the field and beyond its borders (clamped heights extruded).
    const double x = f.x_min - 3 + (f.x_max() - f.x_min + 6) * rng.uniform();
    const double y = f.y_min - 3 + (f.y_max() - f.y_min + 6) * rng.uniform();
    const auto h = scene.cast({x, y, 1.0}, {0, 0, -1}, 0, 5);
    ASSERT_TRUE(h);
    // Triangles vs bilinear: well under a millimetre for this smooth field.
    EXPECT_NEAR(h->point.z(), w.ground.height(x, y), 1e-3) << x << "," << y;
  }
}

TEST(RayScene, BoxAppearsAtItsTimeAndOnlyItIsRebuilt) {
  World w = flat_world();
  w.boxes.push_back(wall(2.0, 1.5));
  RayScene scene;
  EXPECT_TRUE(scene.update(w, 0.0));
  const auto s0 = scene.stats();
  EXPECT_EQ(s0.commits, 1u);
  EXPECT_EQ(s0.geometry_builds, 2u);  // ground + box
  EXPECT_FALSE(scene.cast({0, 0, 0.5}, {1, 0, 0}, 0, 10));
  EXPECT_FALSE(scene.update(w, 1.4));  // nothing changed
  EXPECT_EQ(scene.stats().commits, 1u);
  EXPECT_TRUE(scene.update(w, 1.5));  // appears: toggled, no geometry rebuilt
  EXPECT_EQ(scene.stats().commits, 2u);
  EXPECT_EQ(scene.stats().geometry_builds, 2u);
  auto h = scene.cast({0, 0, 0.5}, {1, 0, 0}, 0, 10);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->distance, 2.0, 1e-6);
  EXPECT_EQ(h->object, 0);
  // Moving the box re-uploads only its corners.
  w.boxes[0] = wall(3.0, 1.5);
  EXPECT_TRUE(scene.update(w, 2.0));
  EXPECT_EQ(scene.stats().geometry_builds, 3u);
  h = scene.cast({0, 0, 0.5}, {1, 0, 0}, 0, 10);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->distance, 3.0, 1e-6);
  // A second box added later; then removed.
  Box b = wall(1.0);
  b.size = {0.1, 0.1, 0.1};
  b.pose.translation() = Eigen::Vector3d(1.05, 0.0, 0.5);
  w.boxes.push_back(b);
  EXPECT_TRUE(scene.update(w, 2.0));
  h = scene.cast({0, 0, 0.5}, {1, 0, 0}, 0, 10);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->distance, 1.0, 1e-6);
  EXPECT_EQ(h->object, 1);
  w.boxes.pop_back();
  EXPECT_TRUE(scene.update(w, 2.0));
  h = scene.cast({0, 0, 0.5}, {1, 0, 0}, 0, 10);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->distance, 3.0, 1e-6);
  EXPECT_EQ(scene.stats().triangles, 2u + 12u);
}

TEST(RayScene, RungsAreTaggedPerRung) {
  const World w = ladder_world();
  RayScene scene;
  scene.update(w, 0.0);
  for (std::size_t k = 0; k < w.rungs.size(); ++k) {
    const auto h = scene.cast({0.0, 0.0, w.rungs[k].center.z()}, {1, 0, 0}, 0, 5);
    ASSERT_TRUE(h);
    EXPECT_EQ(h->object, -2 - static_cast<int>(k));
    EXPECT_NEAR(h->distance, 1.0 - 0.015, 1e-4);  // prism face at the front
  }
  // Between the rungs the ray reaches the upper floor's front face.
  const auto h = scene.cast({0.0, 0.0, 0.44}, {1, 0, 0}, 0, 5);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->distance, 1.12, 1e-5);
}

TEST(RayScene, FanAgreesWithSingleRays) {
  World w = planning_world();
  w.boxes.push_back(sudden_obstacle(w.ground, "cuboid_300x200x40", 1.0, 2.0, 0.3));
  RayScene scene;
  scene.update(w, 0.0);
  const Eigen::Vector3f origin(0.5f, 2.0f, 0.6f);
  const std::size_t n = 1000;  // not a multiple of 16
  std::vector<float> dx(n), dy(n), dz(n), dist(n), cosi(n);
  std::vector<std::int32_t> obj(n);
  Rng rng(4);
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3f d(static_cast<float>(rng.uniform()), static_cast<float>(rng.uniform() - 0.5),
                      static_cast<float>(-rng.uniform()));
    d.normalize();
    dx[i] = d.x();
    dy[i] = d.y();
    dz[i] = d.z();
  }
  scene.cast_fan(origin, dx.data(), dy.data(), dz.data(), n, 0.0f, 4.0f, dist.data(), cosi.data(), obj.data());
  int hits = 0, box_hits = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto h = scene.cast(origin.cast<double>(), Eigen::Vector3d(dx[i], dy[i], dz[i]), 0.0, 4.0);
    ASSERT_EQ(h.has_value(), std::isfinite(dist[i])) << i;
    if (!h) continue;
    ++hits;
    box_hits += h->object == 0;
    EXPECT_NEAR(h->distance, dist[i], 1e-5);
    EXPECT_NEAR(h->cos_incidence, cosi[i], 1e-4);
    EXPECT_EQ(h->object, obj[i]);
  }
  EXPECT_GT(hits, 500);
  EXPECT_GT(box_hits, 0);
}

}  // namespace
}  // namespace felis::sim
