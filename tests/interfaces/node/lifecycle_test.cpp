// Lifecycle state machine: the whole transition table, every failure and error path, invalid
// transitions, thread-safety and observer records.
#include "felis/node/lifecycle.h"

#include <gtest/gtest.h>

#include <atomic>
#include <ostream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace felis::node {
namespace {

// Callbacks whose results are scripted per callback, and which log what ran.
class Scripted : public LifecycleCallbacks {
 public:
  struct Script {
    CallbackResult result = CallbackResult::kSuccess;
    bool throw_instead = false;
  };
  Script configure, cleanup, activate, deactivate, shutdown, error;
  std::vector<std::string> calls;
  State shutdown_from = State::kFinalized;
  State error_from = State::kFinalized;
  LifecycleMachine* machine = nullptr;  // to observe state() from inside callbacks
  std::vector<State> state_during;

  CallbackResult on_configure() override { return run("configure", configure); }
  CallbackResult on_cleanup() override { return run("cleanup", cleanup); }
  CallbackResult on_activate() override { return run("activate", activate); }
  CallbackResult on_deactivate() override { return run("deactivate", deactivate); }
  CallbackResult on_shutdown(State from) override {
    shutdown_from = from;
    return run("shutdown", shutdown);
  }
  CallbackResult on_error(State from) override {
    error_from = from;
    return run("error", error);
  }

 private:
  CallbackResult run(const std::string& name, const Script& s) {
    calls.push_back(name);
    if (machine != nullptr) state_during.push_back(machine->state());
    if (s.throw_instead) throw std::runtime_error(name + " exploded");
    return s.result;
  }
};

// Drives a fresh machine to `target` (kUnconfigured, kInactive or kActive) with default results.
void drive_to(LifecycleMachine& m, State target) {
  if (target == State::kUnconfigured) return;
  ASSERT_EQ(m.trigger(Transition::kConfigure), TransitionStatus::kOk);
  if (target == State::kInactive) return;
  ASSERT_EQ(m.trigger(Transition::kActivate), TransitionStatus::kOk);
  ASSERT_EQ(target, State::kActive);
}

TEST(Lifecycle, StartsUnconfigured) {
  LifecycleCallbacks cb;
  const LifecycleMachine m(cb);
  EXPECT_EQ(m.state(), State::kUnconfigured);
}

TEST(Lifecycle, HappyPathThroughEveryPrimaryState) {
  Scripted cb;
  LifecycleMachine m(cb);
  EXPECT_EQ(m.trigger(Transition::kConfigure), TransitionStatus::kOk);
  EXPECT_EQ(m.state(), State::kInactive);
  EXPECT_EQ(m.trigger(Transition::kActivate), TransitionStatus::kOk);
  EXPECT_EQ(m.state(), State::kActive);
  EXPECT_EQ(m.trigger(Transition::kDeactivate), TransitionStatus::kOk);
  EXPECT_EQ(m.state(), State::kInactive);
  EXPECT_EQ(m.trigger(Transition::kCleanup), TransitionStatus::kOk);
  EXPECT_EQ(m.state(), State::kUnconfigured);
  EXPECT_EQ(m.trigger(Transition::kShutdown), TransitionStatus::kOk);
  EXPECT_EQ(m.state(), State::kFinalized);
  EXPECT_EQ(cb.calls, (std::vector<std::string>{"configure", "activate", "deactivate",
                                                "cleanup", "shutdown"}));
}

TEST(Lifecycle, StateShowsTheTransitionStateWhileACallbackRuns) {
  Scripted cb;
  LifecycleMachine m(cb);
  cb.machine = &m;
  cb.activate.result = CallbackResult::kError;
  m.trigger(Transition::kConfigure);
  m.trigger(Transition::kActivate);
  EXPECT_EQ(cb.state_during,
            (std::vector<State>{State::kConfiguring, State::kActivating, State::kErrorProcessing}));
}

// kFailure returns to the start state, for every transition.
struct FailureCase {
  State start;
  Transition transition;
  Scripted::Script Scripted::*script;
};

void PrintTo(const FailureCase& c, std::ostream* os) {
  *os << to_string(c.transition) << " from " << to_string(c.start);
}

class LifecycleFailure : public ::testing::TestWithParam<FailureCase> {};

TEST_P(LifecycleFailure, FailureStaysInStartStateAndCanBeRetried) {
  const FailureCase c = GetParam();
  Scripted cb;
  LifecycleMachine m(cb);
  drive_to(m, c.start);
  (cb.*c.script).result = CallbackResult::kFailure;
  EXPECT_EQ(m.trigger(c.transition), TransitionStatus::kFailedStayed);
  EXPECT_EQ(m.state(), c.start);
  EXPECT_EQ(cb.calls.back(), std::string(to_string(c.transition)));
  // Retry succeeds once the callback does.
  (cb.*c.script).result = CallbackResult::kSuccess;
  EXPECT_EQ(m.trigger(c.transition), TransitionStatus::kOk);
  EXPECT_EQ(m.state(), goal_state(c.transition));
}

INSTANTIATE_TEST_SUITE_P(
    AllTransitions, LifecycleFailure,
    ::testing::Values(
        FailureCase{State::kUnconfigured, Transition::kConfigure, &Scripted::configure},
        FailureCase{State::kInactive, Transition::kCleanup, &Scripted::cleanup},
        FailureCase{State::kInactive, Transition::kActivate, &Scripted::activate},
        FailureCase{State::kActive, Transition::kDeactivate, &Scripted::deactivate},
        FailureCase{State::kUnconfigured, Transition::kShutdown, &Scripted::shutdown},
        FailureCase{State::kInactive, Transition::kShutdown, &Scripted::shutdown},
        FailureCase{State::kActive, Transition::kShutdown, &Scripted::shutdown}));

// kError (or an exception) goes to on_error, which decides between kUnconfigured and kFinalized.
struct ErrorCase {
  State start;
  Transition transition;
  Scripted::Script Scripted::*script;
  State via;
};

void PrintTo(const ErrorCase& c, std::ostream* os) {
  *os << to_string(c.transition) << " from " << to_string(c.start);
}

class LifecycleError : public ::testing::TestWithParam<ErrorCase> {};

TEST_P(LifecycleError, ErrorThenRecoverySucceedsGoesUnconfigured) {
  const ErrorCase c = GetParam();
  Scripted cb;
  LifecycleMachine m(cb);
  drive_to(m, c.start);
  (cb.*c.script).result = CallbackResult::kError;
  EXPECT_EQ(m.trigger(c.transition), TransitionStatus::kErrorRecovered);
  EXPECT_EQ(m.state(), State::kUnconfigured);
  EXPECT_EQ(cb.calls.back(), "error");
  EXPECT_EQ(cb.error_from, c.via);
}

TEST_P(LifecycleError, ErrorThenRecoveryFailsGoesFinalized) {
  const ErrorCase c = GetParam();
  Scripted cb;
  LifecycleMachine m(cb);
  drive_to(m, c.start);
  (cb.*c.script).result = CallbackResult::kError;
  cb.error.result = CallbackResult::kFailure;
  EXPECT_EQ(m.trigger(c.transition), TransitionStatus::kErrorFinalized);
  EXPECT_EQ(m.state(), State::kFinalized);
}

TEST_P(LifecycleError, ErrorThenRecoveryErrorsGoesFinalized) {
  const ErrorCase c = GetParam();
  Scripted cb;
  LifecycleMachine m(cb);
  drive_to(m, c.start);
  (cb.*c.script).result = CallbackResult::kError;
  cb.error.result = CallbackResult::kError;
  EXPECT_EQ(m.trigger(c.transition), TransitionStatus::kErrorFinalized);
  EXPECT_EQ(m.state(), State::kFinalized);
}

TEST_P(LifecycleError, ExceptionCountsAsError) {
  const ErrorCase c = GetParam();
  Scripted cb;
  LifecycleMachine m(cb);
  drive_to(m, c.start);
  (cb.*c.script).throw_instead = true;
  EXPECT_EQ(m.trigger(c.transition), TransitionStatus::kErrorRecovered);
  EXPECT_EQ(m.state(), State::kUnconfigured);
  EXPECT_EQ(cb.error_from, c.via);
}

TEST_P(LifecycleError, ExceptionInOnErrorFinalizes) {
  const ErrorCase c = GetParam();
  Scripted cb;
  LifecycleMachine m(cb);
  drive_to(m, c.start);
  (cb.*c.script).throw_instead = true;
  cb.error.throw_instead = true;
  EXPECT_EQ(m.trigger(c.transition), TransitionStatus::kErrorFinalized);
  EXPECT_EQ(m.state(), State::kFinalized);
}

INSTANTIATE_TEST_SUITE_P(
    AllTransitions, LifecycleError,
    ::testing::Values(
        ErrorCase{State::kUnconfigured, Transition::kConfigure, &Scripted::configure,
                  State::kConfiguring},
        ErrorCase{State::kInactive, Transition::kCleanup, &Scripted::cleanup,
                  State::kCleaningUp},
        ErrorCase{State::kInactive, Transition::kActivate, &Scripted::activate,
                  State::kActivating},
        ErrorCase{State::kActive, Transition::kDeactivate, &Scripted::deactivate,
                  State::kDeactivating},
        ErrorCase{State::kUnconfigured, Transition::kShutdown, &Scripted::shutdown,
                  State::kShuttingDown},
        ErrorCase{State::kInactive, Transition::kShutdown, &Scripted::shutdown,
                  State::kShuttingDown},
        ErrorCase{State::kActive, Transition::kShutdown, &Scripted::shutdown,
                  State::kShuttingDown}));

TEST(Lifecycle, ShutdownFromEachPrimaryStateTellsTheCallbackWhereFrom) {
  for (const State start : {State::kUnconfigured, State::kInactive, State::kActive}) {
    Scripted cb;
    LifecycleMachine m(cb);
    drive_to(m, start);
    EXPECT_EQ(m.trigger(Transition::kShutdown), TransitionStatus::kOk) << to_string(start);
    EXPECT_EQ(m.state(), State::kFinalized);
    EXPECT_EQ(cb.shutdown_from, start);
  }
}

TEST(Lifecycle, InvalidTransitionsAreRefusedWithoutRunningCallbacks) {
  struct Case {
    State start;
    Transition transition;
  };
  const std::vector<Case> cases = {
      {State::kUnconfigured, Transition::kCleanup},
      {State::kUnconfigured, Transition::kActivate},
      {State::kUnconfigured, Transition::kDeactivate},
      {State::kInactive, Transition::kConfigure},
      {State::kInactive, Transition::kDeactivate},
      {State::kActive, Transition::kConfigure},
      {State::kActive, Transition::kCleanup},
      {State::kActive, Transition::kActivate},
  };
  for (const Case& c : cases) {
    Scripted cb;
    LifecycleMachine m(cb);
    drive_to(m, c.start);
    const std::size_t calls = cb.calls.size();
    EXPECT_EQ(m.trigger(c.transition), TransitionStatus::kInvalidTransition)
        << to_string(c.transition) << " from " << to_string(c.start);
    EXPECT_EQ(m.state(), c.start);
    EXPECT_EQ(cb.calls.size(), calls);
  }
}

TEST(Lifecycle, FinalizedIsTerminal) {
  Scripted cb;
  LifecycleMachine m(cb);
  m.trigger(Transition::kShutdown);
  for (const Transition t : {Transition::kConfigure, Transition::kCleanup, Transition::kActivate,
                             Transition::kDeactivate, Transition::kShutdown}) {
    EXPECT_EQ(m.trigger(t), TransitionStatus::kInvalidTransition) << to_string(t);
    EXPECT_EQ(m.state(), State::kFinalized);
  }
  EXPECT_EQ(cb.calls.size(), 1U);
}

TEST(Lifecycle, ReentrantTriggerFromACallbackIsRefused) {
  struct Reentrant : LifecycleCallbacks {
    LifecycleMachine* m = nullptr;
    TransitionStatus inner = TransitionStatus::kOk;
    CallbackResult on_configure() override {
      inner = m->trigger(Transition::kActivate);
      return CallbackResult::kSuccess;
    }
  } cb;
  LifecycleMachine m(cb);
  cb.m = &m;
  EXPECT_EQ(m.trigger(Transition::kConfigure), TransitionStatus::kOk);
  EXPECT_EQ(cb.inner, TransitionStatus::kInvalidTransition);
  EXPECT_EQ(m.state(), State::kInactive);
}

TEST(Lifecycle, ObserverRecordsEveryTrigger) {
  Scripted cb;
  LifecycleMachine m(cb);
  std::vector<TransitionRecord> records;
  m.set_observer([&](const TransitionRecord& r) { records.push_back(r); });

  m.trigger(Transition::kActivate);  // invalid
  m.trigger(Transition::kConfigure);
  cb.activate.result = CallbackResult::kFailure;
  m.trigger(Transition::kActivate);
  cb.activate.throw_instead = true;
  m.trigger(Transition::kActivate);  // throws, recovered
  cb.configure.result = CallbackResult::kError;
  cb.error.result = CallbackResult::kFailure;
  m.trigger(Transition::kConfigure);  // error, finalized

  ASSERT_EQ(records.size(), 5U);
  EXPECT_EQ(records[0].status, TransitionStatus::kInvalidTransition);
  EXPECT_EQ(records[0].from, State::kUnconfigured);
  EXPECT_EQ(records[0].to, State::kUnconfigured);
  EXPECT_EQ(records[0].message, "cannot activate from unconfigured");

  EXPECT_EQ(records[1].transition, Transition::kConfigure);
  EXPECT_EQ(records[1].status, TransitionStatus::kOk);
  EXPECT_EQ(records[1].from, State::kUnconfigured);
  EXPECT_EQ(records[1].to, State::kInactive);
  EXPECT_EQ(records[1].message, "");

  EXPECT_EQ(records[2].status, TransitionStatus::kFailedStayed);
  EXPECT_EQ(records[2].to, State::kInactive);
  EXPECT_EQ(records[2].message, "on_activate returned failure");

  EXPECT_EQ(records[3].status, TransitionStatus::kErrorRecovered);
  EXPECT_EQ(records[3].from, State::kInactive);
  EXPECT_EQ(records[3].to, State::kUnconfigured);
  EXPECT_EQ(records[3].message, "on_activate threw: activate exploded; on_error recovered");

  EXPECT_EQ(records[4].status, TransitionStatus::kErrorFinalized);
  EXPECT_EQ(records[4].to, State::kFinalized);
  EXPECT_EQ(records[4].message, "on_configure returned error; on_error returned failure");
}

TEST(Lifecycle, ConcurrentTriggersAreSerialized) {
  // Many threads race configure/cleanup; each success must alternate the state, so the number
  // of successful configures equals successful cleanups (+1 if it ends inactive).
  struct Counting : LifecycleCallbacks {
    std::atomic<int> inside{0};
    std::atomic<bool> overlap{false};
    CallbackResult enter() {
      if (inside.fetch_add(1) != 0) overlap = true;
      std::this_thread::yield();
      inside.fetch_sub(1);
      return CallbackResult::kSuccess;
    }
    CallbackResult on_configure() override { return enter(); }
    CallbackResult on_cleanup() override { return enter(); }
  } cb;
  LifecycleMachine m(cb);
  std::atomic<int> configured{0};
  std::atomic<int> cleaned{0};
  std::vector<std::thread> threads;
  for (int i = 0; i < 4; ++i) {
    threads.emplace_back([&, i] {
      for (int k = 0; k < 500; ++k) {
        if (i % 2 == 0) {
          if (m.trigger(Transition::kConfigure) == TransitionStatus::kOk) ++configured;
        } else {
          if (m.trigger(Transition::kCleanup) == TransitionStatus::kOk) ++cleaned;
        }
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_FALSE(cb.overlap.load());
  EXPECT_EQ(configured - cleaned, m.state() == State::kInactive ? 1 : 0);
}

TEST(Lifecycle, NamesRoundTrip) {
  for (const Transition t : {Transition::kConfigure, Transition::kCleanup, Transition::kActivate,
                             Transition::kDeactivate, Transition::kShutdown}) {
    EXPECT_EQ(transition_from_string(to_string(t)), t);
  }
  EXPECT_EQ(transition_from_string("configure"), Transition::kConfigure);
  EXPECT_EQ(transition_from_string("Configure"), std::nullopt);
  EXPECT_EQ(transition_from_string("launch"), std::nullopt);
  EXPECT_EQ(to_string(State::kErrorProcessing), "error_processing");
  EXPECT_EQ(state_from_string("active"), State::kActive);
  EXPECT_EQ(to_string(TransitionStatus::kErrorFinalized), "error_finalized");
  EXPECT_TRUE(is_primary(State::kFinalized));
  EXPECT_FALSE(is_primary(State::kActivating));
}

}  // namespace
}  // namespace felis::node
