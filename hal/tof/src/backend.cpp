#include "felis/tof/backend.h"

#include <charconv>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "felis/registry/topic_registry.h"
#include "felis/tof/replay_backend.h"
#include "felis/tof/sim_backend.h"

namespace felis::tof {

TofBackend::~TofBackend() = default;

BackendStatus TofBackend::status() const {
  std::lock_guard lock(status_mutex_);
  return status_;
}

void TofBackend::count_frame() {
  std::lock_guard lock(status_mutex_);
  ++status_.frames;
}

void TofBackend::count_fault(std::string what) {
  std::lock_guard lock(status_mutex_);
  ++status_.faults;
  status_.last_fault = std::move(what);
}

ReplayBackend::ReplayBackend(ReplayOptions options) : options_(std::move(options)) {
  if (!(options_.rate_hz >= 0)) throw std::invalid_argument("replay: rate_hz must be >= 0");
}

ReplayBackend::~ReplayBackend() { stop(); }

void ReplayBackend::configure() {
  namespace fs = std::filesystem;
  frames_.clear();
  const fs::path& dir = options_.directory;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw BackendError("replay: " + dir.string() + " is not a directory");
  std::map<std::uint64_t, Frame> found;
  const std::regex name(R"((\d{6})_([0-3])\.pcd)");
  for (const auto& entry : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string file = entry.path().filename().string();
    if (!std::regex_match(file, m, name)) continue;
    const std::uint64_t n = std::stoull(m[1].str());
    const int s = std::stoi(m[2].str());
    Frame& f = found[n];
    f.index = n;
    f.files[static_cast<std::size_t>(s)] = entry.path();
  }
  if (found.empty()) throw BackendError("replay: no <frame>_<sensor>.pcd files in " + dir.string());
  const fs::path stamps = dir / "stamps.txt";
  if (fs::exists(stamps)) {
    std::ifstream in(stamps);
    std::string line;
    int line_no = 0;
    while (std::getline(in, line)) {
      ++line_no;
      if (line.empty() || line[0] == '#') continue;
      std::istringstream row(line);
      std::uint64_t n = 0;
      std::int64_t t = 0;
      std::string extra;
      if (!(row >> n >> t) || (row >> extra))
        throw BackendError("replay: " + stamps.string() + ":" + std::to_string(line_no) + ": expected \"<frame> <stamp_ns>\"");
      if (auto it = found.find(n); it != found.end()) it->second.stamp_ns = t;
    }
    for (const auto& [n, f] : found)
      if (f.stamp_ns == 0) throw BackendError("replay: " + stamps.string() + ": no stamp for frame " + std::to_string(n));
  } else if (options_.rate_hz == 0) {
    throw BackendError("replay: rate_hz 0 (recorded rate) needs " + stamps.string());
  }
  for (auto& [n, f] : found) frames_.push_back(f);
  for (std::size_t k = 1; k < frames_.size(); ++k)
    if (options_.rate_hz == 0 && frames_[k].stamp_ns <= frames_[k - 1].stamp_ns)
      throw BackendError("replay: stamps.txt: frame " + std::to_string(frames_[k].index) + " is not after frame " +
                         std::to_string(frames_[k - 1].index));
  for (auto& c : clouds_) c.points.reserve(kSensorPoints);
  finished_ = false;
}

void ReplayBackend::start(Sink sink) {
  stop();
  finished_ = false;
  thread_ = std::jthread([this, sink = std::move(sink)](std::stop_token st) { run(st, sink); });
}

void ReplayBackend::stop() {
  if (thread_.joinable()) {
    thread_.request_stop();
    thread_.join();
  }
}

void ReplayBackend::close() {
  stop();
  frames_.clear();
}

void ReplayBackend::run(std::stop_token stop, const Sink& sink) {
  using clock = std::chrono::steady_clock;
  auto due = clock::now();
  TofFrameSet set;
  while (!stop.stop_requested()) {
    for (std::size_t k = 0; k < frames_.size() && !stop.stop_requested(); ++k) {
      const Frame& f = frames_[k];
      for (int s = 0; s < kSensors; ++s) {
        auto& in = set.sensors[static_cast<std::size_t>(s)];
        in = SensorInput::none();
        const auto& file = f.files[static_cast<std::size_t>(s)];
        if (file.empty()) continue;
        try {
          PcdCloud& c = clouds_[static_cast<std::size_t>(s)];
          read_pcd(file, c);
          if (c.width != static_cast<std::uint32_t>(kWidth) || c.height != static_cast<std::uint32_t>(kHeight)) {
            count_fault(file.string() + ": " + std::to_string(c.width) + " x " + std::to_string(c.height) +
                        " points, expected 224 x 171");
            continue;
          }
          in = SensorInput::from_points(c.points.data());
        } catch (const PcdError& e) {
          count_fault(e.what());
        }
      }
      std::this_thread::sleep_until(due);
      if (stop.stop_requested()) break;
      set.stamp_ns = 0;
      sink(set);
      count_frame();
      if (!options_.loop && k + 1 == frames_.size()) finished_ = true;
      // The next frame's due time: the configured period, or the recorded gap.
      const double gap = options_.rate_hz > 0 ? 1.0 / options_.rate_hz
                         : k + 1 < frames_.size()
                             ? 1e-9 * static_cast<double>(frames_[k + 1].stamp_ns - f.stamp_ns)
                             : 1e-9 * static_cast<double>(frames_.size() > 1 ? frames_[1].stamp_ns - frames_[0].stamp_ns : 100'000'000);
      due += std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(gap));
      if (clock::now() > due + std::chrono::seconds(1)) due = clock::now();  // do not catch up after a stall
    }
    if (!options_.loop) break;
  }
}

SimBackend::SimBackend(ipc::Participant& participant) : participant_(participant) {}

SimBackend::~SimBackend() { close(); }

void SimBackend::configure() {
  sub_ = std::make_unique<ipc::FrameSubscriber<ipc::PointCloudFrame>>(
      participant_, registry::require_topic(registry::topic::kSimTofFrames),
      [this](const ipc::PointCloudFrame& frame, const ipc::SampleMeta&) { on_frame(frame); });
}

void SimBackend::start(Sink sink) {
  std::lock_guard lock(sink_mutex_);
  sink_ = std::move(sink);
}

void SimBackend::stop() {
  std::lock_guard lock(sink_mutex_);
  sink_ = nullptr;
}

void SimBackend::close() {
  stop();
  sub_.reset();
}

void SimBackend::on_frame(const ipc::PointCloudFrame& frame) {
  std::lock_guard lock(sink_mutex_);
  if (!sink_) return;
  using F = ipc::PointCloudFrame;
  if (frame.width != F::kSensorWidth || frame.height != F::kSensors * F::kSensorHeight) {
    count_fault(std::string(registry::topic::kSimTofFrames) + " frame " + std::to_string(frame.header.seq) + ": " +
                std::to_string(frame.width) + " x " + std::to_string(frame.height) + " points, expected 224 x 684");
    return;
  }
  TofFrameSet set;
  set.stamp_ns = frame.header.stamp_ns;
  set.neck_angle = frame.neck_angle;
  for (int s = 0; s < kSensors; ++s)
    set.sensors[static_cast<std::size_t>(s)] =
        (frame.sensor_mask >> s) & 1u ? SensorInput::from_points(frame.points + static_cast<std::size_t>(s) * kSensorPoints)
                                      : SensorInput::none();
  sink_(set);
  count_frame();
}

}  // namespace felis::tof
