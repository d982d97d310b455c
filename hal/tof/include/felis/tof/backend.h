// Where the ToF head's frames come from. The vendor SDK of the pico flexx does not exist here
// (SPEC §4), so the backends are the simulation (sim_backend.h) and recorded files
// (replay_backend.h); a real backend would implement the same interface over the SDK.
//
// Lifecycle (the service's, lifecycle.h):
//   configure()  on_configure: check the source (files exist, subscription created), allocate
//   start(sink)  on_activate: frames flow; `sink` runs on the backend's thread, once per frame set
//   stop()       on_deactivate: no sink call runs or starts after it returns
//   close()      on_cleanup: release everything; configure() may be called again
// configure() throws BackendError with a message naming what is wrong; runtime problems (a bad
// file, a malformed frame) are counted in status() and the frame goes on without that sensor.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>

#include "felis/tof/fusion.h"

namespace felis::tof {

struct BackendError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// One frame of the head: per-sensor data (views valid during the sink call only).
struct TofFrameSet {
  std::int64_t stamp_ns = 0;  // capture time on the producer's clock; 0: let the service stamp it
  // The neck's encoder reading at the capture (the simulation's frames carry it); NaN: take the
  // head pose from the joint states.
  double neck_angle = std::numeric_limits<double>::quiet_NaN();
  std::array<SensorInput, kSensors> sensors{};
};

struct BackendStatus {
  std::uint64_t frames = 0;   // frame sets delivered to the sink
  std::uint64_t faults = 0;   // frames or sensor images refused
  std::string last_fault;     // what and where, e.g. "rec/000012_2.pcd:9: expected 3 values, got 2"
};

class TofBackend {
 public:
  using Sink = std::function<void(const TofFrameSet&)>;

  virtual ~TofBackend();
  virtual std::string_view name() const = 0;  // "sim", "replay"
  virtual void configure() = 0;
  virtual void start(Sink sink) = 0;
  virtual void stop() = 0;
  virtual void close() = 0;
  BackendStatus status() const;

 protected:
  void count_frame();
  void count_fault(std::string what);

 private:
  mutable std::mutex status_mutex_;
  BackendStatus status_;
};

}  // namespace felis::tof
