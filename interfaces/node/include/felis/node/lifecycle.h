// The managed lifecycle of every felis node, HAL backend and the simulation (ROS 2 managed-node
// semantics, the state machine of design.ros2.org/articles/node_lifecycle.html).
//
// Primary states and what a node holds in each:
//
//   kUnconfigured  constructed; parameters may not be loaded, nothing is opened. Initial state,
//                  and the state after cleanup or after a successful error recovery.
//   kInactive      configured: parameters validated, resources allocated, devices opened,
//                  publishers created; no processing (timers do not drive outputs, commands are
//                  not sent to hardware).
//   kActive        running: timers fire, inputs are processed, outputs are published.
//   kFinalized     terminal: after shutdown, or when error recovery failed. Only destruction
//                  remains; every trigger is an invalid transition.
//
// Transitions, the callback each runs, and where each callback result leads:
//
//   transition  from             via            callback        kSuccess       kFailure
//   ----------  ---------------  -------------  --------------  -------------  -------------
//   configure   kUnconfigured    kConfiguring   on_configure()  kInactive      kUnconfigured
//   cleanup     kInactive        kCleaningUp    on_cleanup()    kUnconfigured  kInactive
//   activate    kInactive        kActivating    on_activate()   kActive        kInactive
//   deactivate  kActive          kDeactivating  on_deactivate() kInactive      kActive
//   shutdown    kUnconfigured,   kShuttingDown  on_shutdown(s)  kFinalized     s (the start)
//               kInactive,
//               kActive
//
//   kFailure:  the callback refused; the machine returns to the start state (status
//              kFailedStayed) and the transition may be tried again.
//   kError:    (or any exception thrown by the callback) the machine enters kErrorProcessing
//              and runs on_error(s), s being the transition state the error happened in
//              (kConfiguring, ..., kShuttingDown):
//                on_error kSuccess            -> kUnconfigured  (status kErrorRecovered)
//                on_error kFailure / kError /
//                         exception           -> kFinalized     (status kErrorFinalized)
//   Any other (state, transition) pair is refused with kInvalidTransition; nothing runs.
//
// Note: unlike rcl, whose shutdown always ends in kFinalized, a shutdown callback returning
// kFailure leaves the node in its start state; the caller sees kFailedStayed and decides.
//
// Callbacks return results; exceptions are for bugs and are contained (treated as kError, their
// text goes into the TransitionRecord message). Callbacks run on the thread calling trigger().
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>

namespace felis::node {

enum class State : std::uint8_t {
  // primary
  kUnconfigured,
  kInactive,
  kActive,
  kFinalized,
  // transition
  kConfiguring,
  kCleaningUp,
  kActivating,
  kDeactivating,
  kShuttingDown,
  kErrorProcessing,
};

enum class Transition : std::uint8_t { kConfigure, kCleanup, kActivate, kDeactivate, kShutdown };

enum class CallbackResult : std::uint8_t { kSuccess, kFailure, kError };

enum class TransitionStatus : std::uint8_t {
  kOk,                 // reached the goal state
  kFailedStayed,       // callback returned kFailure; back in the start state
  kErrorRecovered,     // callback errored, on_error succeeded; now kUnconfigured
  kErrorFinalized,     // callback errored, on_error did not succeed; now kFinalized
  kInvalidTransition,  // not allowed from the current state (or re-entrant); nothing ran
};

std::string_view to_string(State state);
std::string_view to_string(Transition transition);
std::string_view to_string(CallbackResult result);
std::string_view to_string(TransitionStatus status);
// "configure", "cleanup", "activate", "deactivate", "shutdown".
std::optional<Transition> transition_from_string(std::string_view name);
// "unconfigured", "inactive", "active", "finalized", "configuring", ... as to_string(State).
std::optional<State> state_from_string(std::string_view name);

bool is_primary(State state);
// The state a successful transition ends in (kFinalized for shutdown).
State goal_state(Transition transition);
// The transition state a transition passes through.
State transition_state(Transition transition);
// True if `transition` may be triggered from `state`.
bool is_allowed(State state, Transition transition);

// What a node does in each transition. Every default returns kSuccess.
class LifecycleCallbacks {
 public:
  virtual ~LifecycleCallbacks();
  virtual CallbackResult on_configure();
  virtual CallbackResult on_cleanup();
  virtual CallbackResult on_activate();
  virtual CallbackResult on_deactivate();
  // `from`: the primary state the shutdown started in.
  virtual CallbackResult on_shutdown(State from);
  // `from`: the transition state in which the error happened (kConfiguring ... kShuttingDown).
  virtual CallbackResult on_error(State from);
};

// One completed trigger() call, including refused ones.
struct TransitionRecord {
  State from = State::kUnconfigured;  // primary state before
  State to = State::kUnconfigured;    // primary state after
  Transition transition = Transition::kConfigure;
  TransitionStatus status = TransitionStatus::kOk;
  // Empty on kOk; otherwise why: "on_activate returned failure", "on_configure threw: <what>",
  // "cannot activate from unconfigured", and for errors how on_error ended.
  std::string message;
};

// The state machine around one LifecycleCallbacks object (which must outlive it).
// trigger() is thread-safe: concurrent calls are serialized; state() may be read at any time
// from any thread and shows the transition state while a callback runs. A trigger() from
// inside a callback or the observer (same thread) is refused with kInvalidTransition.
class LifecycleMachine {
 public:
  explicit LifecycleMachine(LifecycleCallbacks& callbacks);
  LifecycleMachine(const LifecycleMachine&) = delete;
  LifecycleMachine& operator=(const LifecycleMachine&) = delete;

  State state() const { return state_.load(std::memory_order_acquire); }
  TransitionStatus trigger(Transition transition);
  // Called at the end of every trigger(), on the triggering thread, while the machine is
  // still locked (records arrive in order). Must not block for long. Thread-safe; calling it
  // from a callback or the observer itself throws std::logic_error.
  void set_observer(std::function<void(const TransitionRecord&)> observer);

 private:
  CallbackResult run(State via, State from, std::string& message);

  LifecycleCallbacks& callbacks_;
  std::atomic<State> state_{State::kUnconfigured};
  std::mutex mutex_;
  std::atomic<std::thread::id> busy_thread_{};
  std::function<void(const TransitionRecord&)> observer_;
};

}  // namespace felis::node
