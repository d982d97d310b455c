// felis_hal_tof: the quad ToF head service (SPEC §4, Th. App. A.2.1). A thin shell: a backend
// (sim: /sim/hw/tof/frames; replay: PCD files) hands per-sensor frames to fuse() (fusion.h),
// which writes straight into a loaned zero-copy sample of /sensors/tof/cloud; a decimated copy
// goes to /sensors/tof/cloud_preview. Fusion time per frame is the "fusion" loop of the
// heartbeat.
#include <cmath>
#include <mutex>

#include "felis/ipc/frame_channel.h"
#include "felis/node/node.h"
#include "felis/robot/robot_description.h"
#include "felis/tof/fusion.h"
#include "felis/tof/replay_backend.h"
#include "felis/tof/sim_backend.h"
#include "felis/v1/sensors.pb.h"

using namespace felis;
using namespace std::chrono_literals;

class HalTof : public node::Node {
 public:
  static node::ParamSchema parameters(std::string name) {
    node::ParamSchema s(std::move(name));
    s.add_string("backend", "sim", "sim: /sim/hw/tof/frames; replay: recorded PCD files", {"sim", "replay"});
    s.add_string("replay.directory", "", "Directory of <frame>_<sensor>.pcd files (and stamps.txt) for backend replay");
    s.add_double("replay.rate_hz", 0.0, node::Range::closed(0, 100), "Hz", "Replay rate; 0: the recorded rate (stamps.txt)");
    s.add_bool("replay.loop", false, "Start over after the last recorded frame");
    s.add_string("robot_description", "", "Robot description file; empty: the robot's own (felis_cat.yaml)");
    s.add_double("range_min", 0.0, node::Range::closed(0, 10), "m", "Nearest valid return; 0: the robot description's");
    s.add_double("range_max", 0.0, node::Range::closed(0, 100), "m", "Farthest valid return; 0: the robot description's");
    s.add_string("neck.source", "joint_states",
                 "Head pose from the neck joint in /sensors/joint_states, or fixed at neck.angle", {"joint_states", "fixed"});
    s.add_double("neck.angle", 0.0, node::Range::closed(-3.2, 3.2), "rad", "Neck angle while none is received (or always, fixed)");
    s.add_double_list("extrinsics_override", std::vector<double>{}, node::Range::closed(-10, 10), std::nullopt, "m, rad",
                      "Empty: sensor poses from the robot description; else 24 values, x y z roll pitch yaw of "
                      "each sensor's optical frame in the head link, sensors in description order");
    s.add_double_list("intrinsics_override", std::vector<double>{}, node::Range::closed(-10000, 10000), std::nullopt, "px",
                      "Empty: pinhole from the description's fields of view; else fu fv cu cv for all sensors (4 "
                      "values) or per sensor in description order (16)");
    s.add_double("preview.rate_hz", 5.0, node::Range::closed(0, 45), "Hz", "Rate of /sensors/tof/cloud_preview; 0: off");
    s.add_int("preview.decimation", 4, node::Range::closed(1, 57), "", "Keep every n-th row and column in the preview");
    s.add_bool("checksum", false, "Fill header.checksum of each cloud (frame_checksum of the points; about 0.4 ms per frame)");
    s.add_double("frame_timeout", 1.0, node::Range::closed(0.01, 60), "s", "No frame for this long: health WARN");
    s.add_double("fault_hold", 2.0, node::Range::closed(0.1, 60), "s", "Health stays WARN this long after a fault");
    return s;
  }
  explicit HalTof(node::NodeOptions o) : Node(std::move(o), parameters(o.name)) {}

 protected:
  node::CallbackResult on_configure() override {
    const auto& p = params();
    const std::string path = p.get_string("robot_description").empty() ? robot::default_robot_description_path()
                                                                        : p.get_string("robot_description");
    try {
      robot_ = std::make_unique<robot::RobotDescription>(robot::load_robot_description(path));
      tof::TofHeadModel head = tof::head_model_from_description(*robot_);
      if (p.get_double("range_min") > 0) head.range_min = p.get_double("range_min");
      if (p.get_double("range_max") > 0) head.range_max = p.get_double("range_max");
      const auto& ov = p.get_double_list("extrinsics_override");
      if (!ov.empty() && ov.size() != 6 * tof::kSensors) {
        log().error("extrinsics_override: expected 0 or 24 values, got {}", ov.size());
        return node::CallbackResult::kFailure;
      }
      if (!ov.empty())
        for (int s = 0; s < tof::kSensors; ++s) head.sensor_in_head[s] = tof::pose_from_xyz_rpy(&ov[6 * static_cast<std::size_t>(s)]);
      const auto& iv = p.get_double_list("intrinsics_override");
      if (!iv.empty() && iv.size() != 4 && iv.size() != 4 * tof::kSensors) {
        log().error("intrinsics_override: expected 0, 4 or 16 values, got {}", iv.size());
        return node::CallbackResult::kFailure;
      }
      for (int s = 0; s < tof::kSensors && !iv.empty(); ++s) {
        const double* v = &iv[iv.size() == 4 ? 0 : 4 * static_cast<std::size_t>(s)];
        auto& in = head.intrinsics[s];
        in.fu = v[0], in.fv = v[1], in.cu = v[2], in.cv = v[3];
      }
      model_ = std::make_unique<tof::FusionModel>(head);
    } catch (const std::exception& e) {
      log().error("{}", e.what());
      return node::CallbackResult::kFailure;
    }
    set_neck(p.get_double("neck.angle"));
    if (p.get_string("neck.source") == "joint_states" && model_->head().neck_joint >= 0) {
      const std::string neck = robot_->joints()[static_cast<std::size_t>(model_->head().neck_joint)].name;
      joints_sub_ = create_subscription<v1::JointState>(registry::topic::kJointStates, [this, neck](const v1::JointState& js) {
        for (const auto& j : js.joints())
          if (j.name() == neck) set_neck(j.position());
      });
    }

    const bool sim = p.get_string("backend") == "sim";
    double rate = registry::require_topic(registry::topic::kSimTofFrames).nominal_rate_hz;
    if (sim) {
      backend_ = std::make_unique<tof::SimBackend>(participant());
    } else {
      if (p.get_string("replay.directory").empty()) {
        log().error("replay.directory: required with backend replay");
        return node::CallbackResult::kFailure;
      }
      tof::ReplayOptions options{p.get_string("replay.directory"), p.get_double("replay.rate_hz"), p.get_bool("replay.loop")};
      if (options.rate_hz > 0) rate = options.rate_hz;
      backend_ = std::make_unique<tof::ReplayBackend>(options);
    }
    try {
      backend_->configure();
    } catch (const std::exception& e) {
      log().error("{}", e.what());
      backend_.reset();
      return node::CallbackResult::kFailure;
    }
    cloud_pub_ = std::make_unique<ipc::FramePublisher<ipc::PointCloudFrame>>(
        participant(), registry::require_topic(registry::topic::kTofCloud));
    preview_pub_ = create_publisher<v1::PointCloud>(registry::topic::kTofCloudPreview);
    preview_period_ns_ = p.get_double("preview.rate_hz") > 0 ? static_cast<std::int64_t>(1e9 / p.get_double("preview.rate_hz")) : 0;
    decimation_ = static_cast<std::uint32_t>(p.get_int("preview.decimation"));
    checksum_ = p.get_bool("checksum");
    frame_timeout_ = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(p.get_double("frame_timeout")));
    fault_hold_ = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(p.get_double("fault_hold")));
    if (!fusion_stats_) {  // registered once: a reconfigured node keeps its series
      fusion_stats_ = std::make_shared<node::LoopStats>(
          "fusion", std::chrono::duration_cast<node::Duration>(std::chrono::duration<double>(1.0 / rate)));
      add_loop_stats(fusion_stats_);
    }
    health_timer_ = create_timer("health", 100ms, [this](const node::TimerTick&) { update_health(); });
    log().info("ToF head: {} backend, sensors {} {} {} {}, range [{}, {}] m", backend_->name(), model_->head().names[0],
               model_->head().names[1], model_->head().names[2], model_->head().names[3], model_->head().range_min,
               model_->head().range_max);
    return node::CallbackResult::kSuccess;
  }

  node::CallbackResult on_activate() override {
    activated_at_ = std::chrono::steady_clock::now();
    backend_->start([this](const tof::TofFrameSet& set) { on_frames(set); });
    return node::CallbackResult::kSuccess;
  }
  node::CallbackResult on_deactivate() override {
    backend_->stop();
    return node::CallbackResult::kSuccess;
  }
  node::CallbackResult on_cleanup() override {
    if (backend_) backend_->close();
    backend_.reset();
    cloud_pub_.reset();
    joints_sub_.reset();
    cancel_timer(health_timer_);
    return node::CallbackResult::kSuccess;
  }
  node::CallbackResult on_shutdown(node::State) override {
    if (backend_) backend_->stop();
    return node::CallbackResult::kSuccess;
  }

 private:
  void set_neck(double angle) {
    const Eigen::Isometry3d pose = tof::head_in_base(*robot_, model_->head(), angle, link_scratch_);
    std::lock_guard lock(head_mutex_);
    head_in_base_ = pose;
    neck_angle_ = angle;
  }

  // On the backend's thread (the middleware's for sim): fuse into a loaned sample, publish.
  void on_frames(const tof::TofFrameSet& set) {
    auto loan = cloud_pub_->loan();
    if (!loan) {
      ++loan_failures_;
      return;
    }
    tof::FusionInput input;
    input.sensors = set.sensors;
    float neck = 0;
    if (std::isfinite(set.neck_angle) && joints_sub_) {
      // The frame says where the neck was at its capture (the simulation's do): no joint state of
      // another moment, and the same pose in every run.
      input.head_in_base = tof::head_in_base(*robot_, model_->head(), set.neck_angle, frame_link_scratch_);
      neck = static_cast<float>(set.neck_angle);
    } else {
      std::lock_guard lock(head_mutex_);
      input.head_in_base = head_in_base_;
      neck = static_cast<float>(neck_angle_);
    }
    ipc::PointCloudFrame& frame = **loan;
    const auto t0 = std::chrono::steady_clock::now();
    tof::fuse(*model_, input, frame);
    const auto t1 = std::chrono::steady_clock::now();
    fusion_stats_->record(node::Time(t0.time_since_epoch()), node::Time(t0.time_since_epoch()),
                          std::chrono::duration_cast<node::Duration>(t1 - t0));
    frame.header.stamp_ns = set.stamp_ns != 0 ? set.stamp_ns : now().count();
    frame.header.seq = seq_++;
    frame.header.checksum = checksum_ ? ipc::frame_checksum(std::as_bytes(std::span(frame.points, frame.point_count()))) : 0;
    frame.header.reserved = 0;
    frame.neck_angle = neck;
    if (preview_period_ns_ > 0 && frame.header.stamp_ns - last_preview_ns_ >= preview_period_ns_) {
      last_preview_ns_ = frame.header.stamp_ns;
      fill_preview(frame);
      preview_pub_->publish(preview_, ipc::Stamp::kKeep);
    }
    cloud_pub_->publish(std::move(*loan));
    last_frame_ns_.store(std::chrono::steady_clock::now().time_since_epoch().count());
  }

  void fill_preview(const ipc::PointCloudFrame& frame) {
    const std::uint32_t w = (frame.width + decimation_ - 1) / decimation_;
    const std::uint32_t h = (frame.height + decimation_ - 1) / decimation_;
    preview_.mutable_header()->set_stamp_ns(frame.header.stamp_ns);
    preview_.mutable_header()->set_frame_id(frame.header.frame_id);
    preview_.set_width(w);
    preview_.set_height(h);
    auto* xyz = preview_.mutable_xyz();
    xyz->Resize(static_cast<int>(3 * w * h), 0.0f);
    int k = 0;
    for (std::uint32_t r = 0; r < frame.height; r += decimation_)
      for (std::uint32_t c = 0; c < frame.width; c += decimation_) {
        const ipc::PointXyz& p = frame.points[std::size_t{r} * frame.width + c];
        xyz->Set(k++, p.x);
        xyz->Set(k++, p.y);
        xyz->Set(k++, p.z);
      }
  }

  void update_health() {
    const auto now_t = std::chrono::steady_clock::now();
    const tof::BackendStatus st = backend_->status();
    const std::uint64_t faults = st.faults + loan_failures_.load();
    if (faults != seen_faults_) {
      window_faults_ += faults - seen_faults_;
      seen_faults_ = faults;
      last_fault_at_ = now_t;
      last_fault_ = st.faults > 0 ? st.last_fault : "no free loaned sample (subscribers too slow)";
    }
    if (window_faults_ > 0 && now_t - last_fault_at_ < fault_hold_) {
      set_health(v1::HEALTH_LEVEL_WARN, "ToF " + std::string(backend_->name()) + ": " + std::to_string(window_faults_) +
                                            " faults (last: " + last_fault_ + ")");
      return;
    }
    window_faults_ = 0;
    const std::int64_t last = last_frame_ns_.load();
    const auto since = last == 0 ? now_t - activated_at_ : now_t - std::chrono::steady_clock::time_point(std::chrono::nanoseconds(last));
    if (since > frame_timeout_) {
      const auto* replay = dynamic_cast<const tof::ReplayBackend*>(backend_.get());
      if (replay && replay->finished()) {
        set_health(v1::HEALTH_LEVEL_OK, "replay finished");
        return;
      }
      set_health(v1::HEALTH_LEVEL_WARN, "ToF " + std::string(backend_->name()) + ": no frames for " +
                                            std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(since).count()) + " ms");
      return;
    }
    set_health(v1::HEALTH_LEVEL_OK, "");
  }

  std::unique_ptr<robot::RobotDescription> robot_;
  std::unique_ptr<tof::FusionModel> model_;
  std::unique_ptr<tof::TofBackend> backend_;
  std::unique_ptr<ipc::FramePublisher<ipc::PointCloudFrame>> cloud_pub_;
  std::unique_ptr<Publisher<v1::PointCloud>> preview_pub_;
  std::unique_ptr<ipc::Subscriber<v1::JointState>> joints_sub_;
  std::shared_ptr<node::LoopStats> fusion_stats_;
  node::TimerId health_timer_{};
  std::vector<Eigen::Isometry3d> link_scratch_;  // executor (set_neck)
  std::vector<Eigen::Isometry3d> frame_link_scratch_;  // backend thread (on_frames)
  std::mutex head_mutex_;
  Eigen::Isometry3d head_in_base_ = Eigen::Isometry3d::Identity();
  double neck_angle_ = 0;  // rad, the angle head_in_base_ was made from
  // Backend thread only.
  std::uint64_t seq_ = 0;
  std::int64_t last_preview_ns_ = 0;
  std::int64_t preview_period_ns_ = 0;
  std::uint32_t decimation_ = 4;
  bool checksum_ = false;
  v1::PointCloud preview_;
  std::atomic<std::uint64_t> loan_failures_{0};
  std::atomic<std::int64_t> last_frame_ns_{0};
  // Executor only.
  std::chrono::steady_clock::duration frame_timeout_{}, fault_hold_{};
  std::chrono::steady_clock::time_point activated_at_{}, last_fault_at_{};
  std::uint64_t seen_faults_ = 0, window_faults_ = 0;
  std::string last_fault_;
};

int main(int argc, char** argv) {
  return node::run_node<HalTof>(argc, argv, "hal_tof",
                                "Quad ToF head service: fuses the four pico flexx frames (simulation or recorded PCD "
                                "files) into /sensors/tof/cloud in base_link (zero-copy) and a decimated preview");
}
