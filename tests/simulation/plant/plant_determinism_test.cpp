// Same inputs and seed, same states, bit for bit: repeated runs, reset, snapshot/restore.
#include <gtest/gtest.h>

#include <cstring>

#include "plant_test_support.h"

namespace felis::sim {
namespace {

using testing::cat;

void trot_for(Plant& plant, double seconds) {
  const TrotParams trot;
  testing::run(plant, seconds, 0.005,
               [&](Plant& p, std::vector<JointCommand>& c) { trot_targets(cat(), trot, p.time(), c); },
               nullptr);
}

bool bit_identical(const PlantSnapshot& a, const PlantSnapshot& b) {
  return a.x.size() == b.x.size() && a.time == b.time && a.steps == b.steps &&
         std::memcmp(a.x.data(), b.x.data(), a.x.size() * sizeof(double)) == 0;
}

bool same_outputs(const PlantState& a, const PlantState& b) {
  if (a.joints.size() != b.joints.size()) return false;
  for (std::size_t j = 0; j < a.joints.size(); ++j) {
    if (std::memcmp(&a.joints[j], &b.joints[j], sizeof(JointState)) != 0) return false;
  }
  for (std::size_t l = 0; l < a.feet.size(); ++l) {
    if (a.feet[l].force != b.feet[l].force || a.feet[l].position != b.feet[l].position) return false;
  }
  return a.imu.specific_force == b.imu.specific_force && a.base.position == b.base.position;
}

World rough() {
  RoughTerrainParams p;
  p.seed = 5;
  p.size = 6;
  return rough_world(p);
}

TEST(PlantDeterminism, RepeatedRunsAreBitIdentical) {
  Plant a = Plant::create(cat(), rough());
  Plant b = Plant::create(cat(), rough());
  trot_for(a, 3.0);
  trot_for(b, 3.0);
  EXPECT_TRUE(bit_identical(a.snapshot(), b.snapshot()));
  EXPECT_TRUE(same_outputs(a.state(), b.state()));
}

TEST(PlantDeterminism, ResetReplaysTheSameRun) {
  Plant a = Plant::create(cat(), flat_world());
  trot_for(a, 2.0);
  const PlantSnapshot first = a.snapshot();
  a.reset();
  trot_for(a, 2.0);
  EXPECT_TRUE(bit_identical(first, a.snapshot()));
}

TEST(PlantDeterminism, RestoringASnapshotContinuesIdentically) {
  Plant a = Plant::create(cat(), flat_world());
  trot_for(a, 1.5);
  const PlantSnapshot mid = a.snapshot();
  trot_for(a, 1.0);
  Plant b = Plant::create(cat(), flat_world());
  b.restore(mid);
  trot_for(b, 1.0);
  EXPECT_TRUE(bit_identical(a.snapshot(), b.snapshot()));
}

TEST(PlantDeterminism, TheSeedDrivesTheInitialJitterAndNothingElse) {
  PlantParams p;
  p.initial_joint_jitter = 0.02;
  Plant a = Plant::create(cat(), flat_world(), p);
  Plant b = Plant::create(cat(), flat_world(), p);
  a.reset(42);
  b.reset(42);
  EXPECT_TRUE(bit_identical(a.snapshot(), b.snapshot()));
  trot_for(a, 1.0);
  trot_for(b, 1.0);
  EXPECT_TRUE(bit_identical(a.snapshot(), b.snapshot()));
  b.reset(43);
  a.reset(42);
  EXPECT_FALSE(bit_identical(a.snapshot(), b.snapshot()));
}

TEST(PlantDeterminism, ReadingTheStateDoesNotChangeTheRun) {
  Plant a = Plant::create(cat(), flat_world());
  Plant b = Plant::create(cat(), flat_world());
  const TrotParams trot;
  std::vector<JointCommand> ca = a.commands(), cb = b.commands();
  for (int i = 0; i < 300; ++i) {
    trot_targets(cat(), trot, a.time(), ca);
    trot_targets(cat(), trot, b.time(), cb);
    a.set_commands(ca);
    b.set_commands(cb);
    a.advance(0.005);
    b.advance(0.005);
    (void)a.state();  // only a is observed
  }
  EXPECT_TRUE(bit_identical(a.snapshot(), b.snapshot()));
}

}  // namespace
}  // namespace felis::sim
