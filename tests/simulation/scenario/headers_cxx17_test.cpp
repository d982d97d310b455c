// The Simbody plant is C++17 (Simbody 3.7's headers do not compile as C++20): every simulation
// header it may include must compile as C++17. This target is built with CXX_STANDARD 17.
#include "felis/sim/foot_sensor.h"
#include "felis/sim/imu_noise.h"
#include "felis/sim/lrf.h"
#include "felis/sim/random.h"
#include "felis/sim/ray_scene.h"
#include "felis/sim/scenario.h"
#include "felis/sim/tof.h"
#include "felis/sim/world.h"
#include "felis/sim/worlds.h"

#include <gtest/gtest.h>

static_assert(__cplusplus == 201703L, "this test must be compiled as C++17");

namespace felis::sim {
namespace {

TEST(HeadersCxx17, PlantStyleUse) {
  const Scenario s = parse_scenario("seed: 3\nduration: 5\nworld: {kind: slope, angle_deg: 10}\n", "c17.yaml");
  const World w = build_world(s);
  RayScene scene;
  scene.update(w, 0.0);
  const QuadTofModel tof{QuadTofParams{}};
  QuadTofWorkspace ws(tof);
  std::vector<float> xyz(3 * static_cast<std::size_t>(tof.point_count()));
  TofInput in;
  in.base_in_world.translation().z() = 0.4;
  EXPECT_EQ(tof.render(scene, in, ws, xyz.data()), 0xFu);
  ImuNoiseState st = make_imu_noise_state(ImuNoiseParams{});
  (void)apply_imu_noise(ImuNoiseParams{}, st, 0.0025, ImuSample{});
}

}  // namespace
}  // namespace felis::sim
