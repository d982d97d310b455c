// No allocation in a control tick (STYLE: "no allocation, no logging, no blocking I/O in a
// control tick"): set_commands, advance and state allocate nothing once the plant is built.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "plant_test_support.h"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

// The replacement operators themselves pair malloc with free; GCC cannot tell.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace felis::sim {
namespace {

using testing::cat;

void no_allocation_while_trotting(Integrator integrator) {
  PlantParams p;
  p.integrator = integrator;
  Plant plant = Plant::create(cat(), rough_world(RoughTerrainParams{}), p);
  std::vector<JointCommand> cmd = plant.commands();
  const TrotParams trot;
  auto tick = [&] {
    trot_targets(cat(), trot, plant.time(), cmd);
    ASSERT_TRUE(plant.set_commands(cmd).ok());
    ASSERT_EQ(plant.advance(0.005), StepStatus::kOk);
    const PlantState& s = plant.state();
    ASSERT_TRUE(s.base.position.allFinite());
  };
  for (int i = 0; i < 20; ++i) tick();  // warm up
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 400; ++i) tick();  // 2 s of trotting, feet touching down and lifting off
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0) << to_string(integrator);
}

TEST(PlantAllocation, ControlTicksAllocateNothing) {
  for (Integrator i : {Integrator::kSemiImplicitEuler, Integrator::kHeun, Integrator::kRungeKutta4,
                       Integrator::kDormandPrince45}) {
    no_allocation_while_trotting(i);
  }
}

}  // namespace
}  // namespace felis::sim
