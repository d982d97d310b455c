#include "felis/node/lifecycle.h"

#include <fmt/format.h>

#include <array>
#include <exception>
#include <stdexcept>
#include <utility>

namespace felis::node {

std::string_view to_string(State state) {
  switch (state) {
    case State::kUnconfigured: return "unconfigured";
    case State::kInactive: return "inactive";
    case State::kActive: return "active";
    case State::kFinalized: return "finalized";
    case State::kConfiguring: return "configuring";
    case State::kCleaningUp: return "cleaning_up";
    case State::kActivating: return "activating";
    case State::kDeactivating: return "deactivating";
    case State::kShuttingDown: return "shutting_down";
    case State::kErrorProcessing: return "error_processing";
  }
  return "unknown";
}

std::string_view to_string(Transition transition) {
  switch (transition) {
    case Transition::kConfigure: return "configure";
    case Transition::kCleanup: return "cleanup";
    case Transition::kActivate: return "activate";
    case Transition::kDeactivate: return "deactivate";
    case Transition::kShutdown: return "shutdown";
  }
  return "unknown";
}

std::string_view to_string(CallbackResult result) {
  switch (result) {
    case CallbackResult::kSuccess: return "success";
    case CallbackResult::kFailure: return "failure";
    case CallbackResult::kError: return "error";
  }
  return "unknown";
}

std::string_view to_string(TransitionStatus status) {
  switch (status) {
    case TransitionStatus::kOk: return "ok";
    case TransitionStatus::kFailedStayed: return "failed_stayed";
    case TransitionStatus::kErrorRecovered: return "error_recovered";
    case TransitionStatus::kErrorFinalized: return "error_finalized";
    case TransitionStatus::kInvalidTransition: return "invalid_transition";
  }
  return "unknown";
}

namespace {
constexpr std::array kTransitions = {Transition::kConfigure, Transition::kCleanup,
                                     Transition::kActivate, Transition::kDeactivate,
                                     Transition::kShutdown};
constexpr std::array kStates = {State::kUnconfigured, State::kInactive,     State::kActive,
                                State::kFinalized,    State::kConfiguring,  State::kCleaningUp,
                                State::kActivating,   State::kDeactivating, State::kShuttingDown,
                                State::kErrorProcessing};
}  // namespace

std::optional<Transition> transition_from_string(std::string_view name) {
  for (const Transition t : kTransitions) {
    if (to_string(t) == name) return t;
  }
  return std::nullopt;
}

std::optional<State> state_from_string(std::string_view name) {
  for (const State s : kStates) {
    if (to_string(s) == name) return s;
  }
  return std::nullopt;
}

bool is_primary(State state) {
  return state == State::kUnconfigured || state == State::kInactive ||
         state == State::kActive || state == State::kFinalized;
}

State goal_state(Transition transition) {
  switch (transition) {
    case Transition::kConfigure: return State::kInactive;
    case Transition::kCleanup: return State::kUnconfigured;
    case Transition::kActivate: return State::kActive;
    case Transition::kDeactivate: return State::kInactive;
    case Transition::kShutdown: return State::kFinalized;
  }
  return State::kFinalized;
}

State transition_state(Transition transition) {
  switch (transition) {
    case Transition::kConfigure: return State::kConfiguring;
    case Transition::kCleanup: return State::kCleaningUp;
    case Transition::kActivate: return State::kActivating;
    case Transition::kDeactivate: return State::kDeactivating;
    case Transition::kShutdown: return State::kShuttingDown;
  }
  return State::kErrorProcessing;
}

bool is_allowed(State state, Transition transition) {
  switch (transition) {
    case Transition::kConfigure: return state == State::kUnconfigured;
    case Transition::kCleanup: return state == State::kInactive;
    case Transition::kActivate: return state == State::kInactive;
    case Transition::kDeactivate: return state == State::kActive;
    case Transition::kShutdown:
      return state == State::kUnconfigured || state == State::kInactive ||
             state == State::kActive;
  }
  return false;
}

LifecycleCallbacks::~LifecycleCallbacks() = default;
CallbackResult LifecycleCallbacks::on_configure() { return CallbackResult::kSuccess; }
CallbackResult LifecycleCallbacks::on_cleanup() { return CallbackResult::kSuccess; }
CallbackResult LifecycleCallbacks::on_activate() { return CallbackResult::kSuccess; }
CallbackResult LifecycleCallbacks::on_deactivate() { return CallbackResult::kSuccess; }
CallbackResult LifecycleCallbacks::on_shutdown(State) { return CallbackResult::kSuccess; }
CallbackResult LifecycleCallbacks::on_error(State) { return CallbackResult::kSuccess; }

LifecycleMachine::LifecycleMachine(LifecycleCallbacks& callbacks) : callbacks_(callbacks) {}

void LifecycleMachine::set_observer(std::function<void(const TransitionRecord&)> observer) {
  if (busy_thread_.load() == std::this_thread::get_id()) {
    throw std::logic_error("LifecycleMachine::set_observer called from inside a transition");
  }
  const std::lock_guard lock(mutex_);
  observer_ = std::move(observer);
}

namespace {
std::string_view callback_name(State via) {
  switch (via) {
    case State::kConfiguring: return "on_configure";
    case State::kCleaningUp: return "on_cleanup";
    case State::kActivating: return "on_activate";
    case State::kDeactivating: return "on_deactivate";
    case State::kShuttingDown: return "on_shutdown";
    case State::kErrorProcessing: return "on_error";
    default: return "callback";
  }
}
}  // namespace

// Runs the callback of transition state `via` (from: the argument of on_shutdown / on_error).
// Exceptions become kError with their text in `message`.
CallbackResult LifecycleMachine::run(State via, State from, std::string& message) {
  const std::string_view name = callback_name(via);
  CallbackResult result = CallbackResult::kError;
  try {
    switch (via) {
      case State::kConfiguring: result = callbacks_.on_configure(); break;
      case State::kCleaningUp: result = callbacks_.on_cleanup(); break;
      case State::kActivating: result = callbacks_.on_activate(); break;
      case State::kDeactivating: result = callbacks_.on_deactivate(); break;
      case State::kShuttingDown: result = callbacks_.on_shutdown(from); break;
      case State::kErrorProcessing: result = callbacks_.on_error(from); break;
      default: break;
    }
    if (result != CallbackResult::kSuccess) {
      message += fmt::format("{} returned {}", name, to_string(result));
    }
  } catch (const std::exception& e) {
    result = CallbackResult::kError;
    message += fmt::format("{} threw: {}", name, e.what());
  } catch (...) {
    result = CallbackResult::kError;
    message += fmt::format("{} threw a non-standard exception", name);
  }
  return result;
}

TransitionStatus LifecycleMachine::trigger(Transition transition) {
  if (busy_thread_.load() == std::this_thread::get_id()) {
    // Re-entrant call from a callback or the observer: the lock is ours already.
    return TransitionStatus::kInvalidTransition;
  }
  const std::lock_guard lock(mutex_);
  struct BusyGuard {
    std::atomic<std::thread::id>& busy;
    explicit BusyGuard(std::atomic<std::thread::id>& b) : busy(b) {
      busy.store(std::this_thread::get_id());
    }
    ~BusyGuard() { busy.store(std::thread::id{}); }
    BusyGuard(const BusyGuard&) = delete;
    BusyGuard& operator=(const BusyGuard&) = delete;
  } const busy_guard(busy_thread_);

  TransitionRecord record;
  record.transition = transition;
  record.from = state();
  if (!is_allowed(record.from, transition)) {
    record.to = record.from;
    record.status = TransitionStatus::kInvalidTransition;
    record.message =
        fmt::format("cannot {} from {}", to_string(transition), to_string(record.from));
  } else {
    const State via = transition_state(transition);
    state_.store(via, std::memory_order_release);
    const CallbackResult result = run(via, record.from, record.message);
    switch (result) {
      case CallbackResult::kSuccess:
        record.to = goal_state(transition);
        record.status = TransitionStatus::kOk;
        break;
      case CallbackResult::kFailure:
        record.to = record.from;
        record.status = TransitionStatus::kFailedStayed;
        break;
      case CallbackResult::kError: {
        state_.store(State::kErrorProcessing, std::memory_order_release);
        std::string error_message;
        const CallbackResult recovery = run(State::kErrorProcessing, via, error_message);
        if (recovery == CallbackResult::kSuccess) {
          record.to = State::kUnconfigured;
          record.status = TransitionStatus::kErrorRecovered;
          record.message += "; on_error recovered";
        } else {
          record.to = State::kFinalized;
          record.status = TransitionStatus::kErrorFinalized;
          record.message += "; " + error_message;
        }
        break;
      }
    }
    state_.store(record.to, std::memory_order_release);
  }

  if (observer_) {
    try {
      observer_(record);
    } catch (...) {
      // An observer is a bystander: its failure must not change the outcome.
    }
  }
  return record.status;
}

}  // namespace felis::node
