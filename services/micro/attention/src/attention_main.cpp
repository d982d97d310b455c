// felis_attention: the micro-scope perception service (SPEC §6.1-6.3), a thin shell over the
// perception core of Alg. 7 (perception.h) and the rung detector (rungs.h). The zero-copy fused
// cloud /sensors/tof/cloud is copied into a preallocated frame on the middleware thread (the
// newest frame wins: a frame still waiting when the next one arrives is dropped and counted); a
// dedicated thread runs the core and publishes topology, surfaces, affordances and the neck
// target, each stamped with the cloud's header.stamp_ns. Per-frame time is the "perception" loop
// of the heartbeat.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <Eigen/Geometry>

#include "felis/attention/perception.h"
#include "felis/attention/rungs.h"
#include "felis/ipc/frame_channel.h"
#include "felis/node/node.h"
#include "felis/v1/actuation.pb.h"
#include "felis/v1/perception.pb.h"
#include "felis/v1/sensors.pb.h"

using namespace felis;
using namespace std::chrono_literals;
namespace att = felis::attention;

namespace {


void set_vec(v1::Vector3* out, const Eigen::Vector3f& v) {
  out->set_x(v.x());
  out->set_y(v.y());
  out->set_z(v.z());
}

Eigen::Vector3f vec3(const std::vector<double>& v) {
  return Eigen::Vector3f(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]));
}

}  // namespace

class Attention : public node::Node {
 public:
  static node::ParamSchema parameters(std::string name) {
    const att::GngParams g;
    const att::SegmentationParams sg;
    const att::AffordanceParams af;
    const att::RungParams rg;
    const auto d = [](float v) {  // the float default as written (0.08, not 0.0799999982)
      char text[32];
      std::snprintf(text, sizeof text, "%.6g", static_cast<double>(v));
      return std::strtod(text, nullptr);
    };
    node::ParamSchema s(std::move(name));
    s.add_bool("attention", true, "Close the attention loop (Alg. 7); false: plain GNG-U");
    s.add_double_list("up", std::vector<double>{0, 0, 1}, node::Range::closed(-1, 1), 3, "",
                      "Gravity-aligned vertical in the cloud frame (base_link)");
    s.add_double_list("viewpoint", std::vector<double>{0.41, 0, 0.07}, node::Range::closed(-10, 10), 3, "m",
                      "Sensor position in the cloud frame; normals face it (felis_cat.yaml tof_array at neck 0)");
    s.add_double("pathway.x_min", d(sg.pathway.x_min), node::Range::closed(-10, 10), "m", "Pathway start along x");
    s.add_double("pathway.x_max", d(sg.pathway.x_max), node::Range::closed(-10, 10), "m", "Pathway end along x");
    s.add_double("pathway.half_width", d(sg.pathway.half_width), node::Range::positive(), "m", "Pathway |y| limit");
    s.add_int("gng.lambda", g.lambda, node::Range::closed(1, 100000), "samples", "Learning samples per frame (Table 3.1)");
    s.add_int("gng.kappa", g.kappa, node::Range::closed(1, 100000), "samples", "Period of discounting, removal, insertion");
    s.add_double("gng.eta1", d(g.eta1), node::Range::closed(0, 1), "", "Winner learning rate");
    s.add_double("gng.eta2", d(g.eta2), node::Range::closed(0, 1), "", "Neighbour learning rate");
    s.add_int("gng.g_max", g.g_max, node::Range::closed(1, 1000000), "samples", "Edges older than this are removed");
    s.add_double("gng.alpha", d(g.alpha), node::Range::closed(0, 1), "", "Error reduction at insertion");
    s.add_double("gng.beta", d(g.beta), node::Range::closed(0, 1), "", "Error discount per kappa samples");
    s.add_double("gng.chi", d(g.chi), node::Range::closed(0, 1), "", "Utility discount per kappa samples");
    s.add_double("gng.k", d(g.k), node::Range::positive(), "", "GNG-U removal ratio");
    s.add_int("gng.max_nodes", g.max_nodes, node::Range::closed(3, 100000), "nodes", "Node cap");
    s.add_double("gng.strength_gain", d(g.strength_gain), node::Range::at_least(0), "", "Strength inside a sphere is 1 + gain");
    s.add_double("gng.strength_softness", d(g.strength_softness), node::Range::positive(), "", "Sphere edge width, fraction of the radius");
    s.add_double("gng.cell_size", d(g.cell_size), node::Range::positive(), "m", "Spatial-hash cell");
    s.add_int("gng.max_spheres", g.max_spheres, node::Range::closed(0, 64), "", "Attended spheres used per frame");
    s.add_int("gng.seed", static_cast<std::int64_t>(g.seed), node::Range::at_least(0), "", "Sampling seed");
    s.add_double_list("gng.roi_min", std::vector<double>{-100, -100, -100}, node::Range::closed(-100, 100), 3, "m",
                      "Region of interest, lower corner in the cloud frame: points outside are not sampled");
    s.add_double_list("gng.roi_max", std::vector<double>{100, 100, 100}, node::Range::closed(-100, 100), 3, "m",
                      "Region of interest, upper corner");
    s.add_double("segmentation.psi", d(sg.psi), node::Range::positive(), "rad", "Facets join below this angle (Eq. 3.3)");
    s.add_double("segmentation.region_angle", d(sg.region_angle), node::Range::positive(), "rad", "And within this of the region's mean normal");
    s.add_double("segmentation.slope_limit", d(sg.slope_limit), node::Range::closed(0, 1.5708), "rad", "Steepest walkable slope");
    s.add_double("segmentation.slope_tolerance", d(sg.slope_tolerance), node::Range::closed(0, 1.5708), "rad", "Normal error allowed on slope_limit");
    s.add_double("segmentation.wall_angle", d(sg.wall_angle), node::Range::closed(0, 1.5708), "rad", "Steeper surfaces are vertical");
    s.add_double("segmentation.wall_min_height", d(sg.wall_min_height), node::Range::positive(), "m", "A vertical surface this high is a wall");
    s.add_double("segmentation.obstacle_min_height", d(sg.obstacle_min_height), node::Range::at_least(0), "m", "Lower objects are ground roughness");
    s.add_double("segmentation.step_height", d(sg.step_height), node::Range::at_least(0), "m", "A walkable surface starting higher is an object top");
    s.add_double("segmentation.local_ground_radius", d(sg.local_ground_radius), node::Range::at_least(0), "m",
                 "An object's height is taken above the safe ground this close around it (0: the fitted ground plane)");
    s.add_double("segmentation.edge_margin", d(sg.edge_margin), node::Range::at_least(0), "m",
                 "An object this close to the edge of the graph is cut by the view: unknown until seen whole (0: off)");
    s.add_double("affordance.theta_non_h", d(af.theta_non_h), node::Range::closed(0, 1.5708), "rad", "Theta: steeper normals are non-homogeneous");
    s.add_double("affordance.alpha_threshold", d(af.alpha_threshold), node::Range::positive(), "m/node", "A group is attended while alpha < this (Eq. 3.26)");
    s.add_int("affordance.min_non_h_nodes", af.min_non_h_nodes, node::Range::closed(1, 100000), "", "Smallest group worth attention");
    s.add_double("affordance.attention_margin", d(af.attention_margin), node::Range::at_least(0), "m", "Added to R_a");
    s.add_double("affordance.min_radius", d(af.min_radius), node::Range::positive(), "m", "Smallest sphere");
    s.add_double("affordance.max_radius", d(af.max_radius), node::Range::positive(), "m", "Largest sphere");
    s.add_double("affordance.min_pair_sine", d(af.min_pair_sine), node::Range::closed(0, 1), "", "Near-collinear edge pairs left out of Eq. 3.25");
    s.add_double("affordance.track_gate", d(af.track_gate), node::Range::positive(), "m", "Obstacle track association distance");
    s.add_double("affordance.merge_gap", d(af.merge_gap), node::Range::at_least(0), "m", "Obstacle boxes closer than this are one");
    s.add_double("affordance.track_timeout", static_cast<double>(af.track_timeout_ns) * 1e-9, node::Range::positive(), "s", "A track unseen this long is dropped");
    s.add_int("affordance.max_spheres", af.max_spheres, node::Range::closed(0, 64), "", "Spheres fed back (<= gng.max_spheres)");
    s.add_int("affordance.max_obstacles", af.max_obstacles, node::Range::closed(1, 1024), "", "Tracked obstacles");
    s.add_bool("neck.enabled", true, "Publish the neck law's target (Th. 3.3.1) on /actuators/joint_commands");
    s.add_string("neck.joint", "neck_pitch", "Neck joint name (robot description)");
    s.add_double("neck.theta_off", d(af.neck.theta_off), node::Range::closed(-3.2, 3.2), "rad", "Default neck angle");
    s.add_double("neck.m_off", d(af.neck.m_off), node::Range::closed(-10, 10), "", "View centre, half fields of view");
    s.add_double("neck.rate", d(af.neck.rate), node::Range::positive(), "rad/s", "Neck rate at saturation");
    s.add_double("neck.lower", d(af.neck.lower), node::Range::closed(-3.2, 3.2), "rad", "Lower joint limit (felis_cat.yaml)");
    s.add_double("neck.upper", d(af.neck.upper), node::Range::closed(-3.2, 3.2), "rad", "Upper joint limit (felis_cat.yaml)");
    s.add_double_list("neck.pivot", std::vector<double>{0.3, 0, 0.08}, node::Range::closed(-10, 10), 3, "m", "Neck axis in the cloud frame");
    s.add_double("neck.view_pitch", d(af.neck.view_pitch), node::Range::closed(-1.5708, 1.5708), "rad", "Sensor axis below the head's x axis");
    s.add_double("neck.half_fov", d(af.neck.half_fov), node::Range::closed(0.01, 1.5708), "rad", "Half the vertical field of view");
    s.add_double("neck.valid_for", 0.2, node::Range::closed(0.001, 10), "s", "Validity of each neck command");
    s.add_bool("rungs.enabled", false, "Run the rung / grasp detector (Alg. 14-15) after the affordances");
    s.add_double("rungs.min_strength", d(rg.min_strength), node::Range::at_least(1), "", "Only nodes this strong are candidates");
    s.add_double("rungs.lambda_theta", d(rg.lambda_theta), node::Range::positive(), "1/m", "Theta threshold (Eq. 3.8)");
    s.add_double("rungs.tightness", d(rg.tightness), node::Range::positive(), "m", "l_max, gripper tightness");
    s.add_double("rungs.max_tilt", d(rg.max_tilt), node::Range::closed(0, 1.5708), "rad", "Steepest rung axis against the horizontal");
    s.add_double("frame_timeout", 1.0, node::Range::closed(0.01, 60), "s", "No cloud for this long while active: health WARN");
    return s;
  }
  explicit Attention(node::NodeOptions o) : Node(std::move(o), parameters(o.name)) {}
  // The frame callback uses the hand-over members declared after cloud_sub_: end it first.
  ~Attention() override {
    active_.store(false);
    cloud_sub_.reset();
    joints_sub_.reset();
    stop_worker();
  }

 protected:
  node::CallbackResult on_configure() override {
    const auto& p = params();
    att::PerceptionParams prm;
    prm.attention = p.get_bool("attention");
    const Eigen::Vector3f up = vec3(p.get_double_list("up"));
    const Eigen::Vector3f viewpoint = vec3(p.get_double_list("viewpoint"));
    att::Pathway pathway{static_cast<float>(p.get_double("pathway.x_min")), static_cast<float>(p.get_double("pathway.x_max")),
                         static_cast<float>(p.get_double("pathway.half_width"))};
    const auto f = [&](const char* key) { return static_cast<float>(p.get_double(key)); };
    const auto i = [&](const char* key) { return static_cast<int>(p.get_int(key)); };
    auto& g = prm.gng;
    g.lambda = i("gng.lambda"), g.kappa = i("gng.kappa"), g.eta1 = f("gng.eta1"), g.eta2 = f("gng.eta2");
    g.g_max = i("gng.g_max"), g.alpha = f("gng.alpha"), g.beta = f("gng.beta"), g.chi = f("gng.chi"), g.k = f("gng.k");
    g.max_nodes = i("gng.max_nodes"), g.strength_gain = f("gng.strength_gain"), g.strength_softness = f("gng.strength_softness");
    g.cell_size = f("gng.cell_size"), g.max_spheres = i("gng.max_spheres"), g.seed = static_cast<std::uint64_t>(p.get_int("gng.seed"));
    g.roi_min = vec3(p.get_double_list("gng.roi_min")), g.roi_max = vec3(p.get_double_list("gng.roi_max"));
    auto& sg = prm.segmentation;
    sg.psi = f("segmentation.psi"), sg.region_angle = f("segmentation.region_angle");
    sg.slope_limit = f("segmentation.slope_limit"), sg.slope_tolerance = f("segmentation.slope_tolerance");
    sg.wall_angle = f("segmentation.wall_angle"), sg.wall_min_height = f("segmentation.wall_min_height");
    sg.obstacle_min_height = f("segmentation.obstacle_min_height"), sg.step_height = f("segmentation.step_height");
    sg.local_ground_radius = f("segmentation.local_ground_radius");
    sg.edge_margin = f("segmentation.edge_margin");
    sg.up = up, sg.viewpoint = viewpoint, sg.pathway = pathway;
    auto& af = prm.affordance;
    af.theta_non_h = f("affordance.theta_non_h"), af.alpha_threshold = f("affordance.alpha_threshold");
    af.min_non_h_nodes = i("affordance.min_non_h_nodes"), af.attention_margin = f("affordance.attention_margin");
    af.min_radius = f("affordance.min_radius"), af.max_radius = f("affordance.max_radius");
    af.min_pair_sine = f("affordance.min_pair_sine"), af.track_gate = f("affordance.track_gate");
    af.merge_gap = f("affordance.merge_gap");
    af.track_timeout_ns = static_cast<std::int64_t>(p.get_double("affordance.track_timeout") * 1e9);
    af.max_spheres = i("affordance.max_spheres"), af.max_obstacles = i("affordance.max_obstacles");
    af.up = up, af.viewpoint = viewpoint, af.pathway = pathway;
    auto& nk = af.neck;
    nk.theta_off = f("neck.theta_off"), nk.m_off = f("neck.m_off"), nk.rate = f("neck.rate");
    nk.lower = f("neck.lower"), nk.upper = f("neck.upper"), nk.pivot = vec3(p.get_double_list("neck.pivot"));
    nk.view_pitch = f("neck.view_pitch"), nk.half_fov = f("neck.half_fov");
    att::RungParams rg;
    rg.min_strength = f("rungs.min_strength"), rg.lambda_theta = f("rungs.lambda_theta");
    rg.tightness = f("rungs.tightness"), rg.max_tilt = f("rungs.max_tilt"), rg.up = up;
    try {
      prm.validate();
      rg.validate();
    } catch (const std::invalid_argument& e) {
      log().error("{}", located(e.what()));
      return node::CallbackResult::kFailure;
    }
    stop_worker();
    params_ = std::make_unique<const att::PerceptionParams>(prm);
    rung_params_ = std::make_unique<const att::RungParams>(rg);
    state_ = std::make_unique<att::PerceptionState>(*params_);
    rungs_ = std::make_unique<att::RungState>(params_->gng, *rung_params_);
    rungs_enabled_ = p.get_bool("rungs.enabled");
    slot_index_.assign(static_cast<std::size_t>(params_->gng.max_nodes), -1);
    if (!pending_) pending_ = std::make_unique<ipc::PointCloudFrame>();
    if (!work_) work_ = std::make_unique<ipc::PointCloudFrame>();
    has_pending_ = false;
    neck_enabled_ = p.get_bool("neck.enabled");
    neck_joint_ = p.get_string("neck.joint");
    neck_valid_for_ns_ = static_cast<std::int64_t>(p.get_double("neck.valid_for") * 1e9);
    neck_angle_.store(nk.theta_off);
    frame_timeout_ns_ = static_cast<std::int64_t>(p.get_double("frame_timeout") * 1e9);
    last_stamp_ns_ = 0;

    topology_pub_ = create_publisher<v1::TopologyGraph>(registry::topic::kTopology);
    surfaces_pub_ = create_publisher<v1::Surfaces>(registry::topic::kSurfaces);
    affordances_pub_ = create_publisher<v1::Affordances>(registry::topic::kAffordances);
    if (neck_enabled_) command_pub_ = create_publisher<v1::JointCommand>(registry::topic::kJointCommands);
    joints_sub_ = create_subscription<v1::JointState>(registry::topic::kJointStates, [this](const v1::JointState& js) {
      for (const auto& j : js.joints())
        if (j.name() == neck_joint_) neck_angle_.store(static_cast<float>(j.position()));
    });
    const double rate = registry::require_topic(registry::topic::kTofCloud).nominal_rate_hz;
    if (!loop_stats_) {  // registered once: a reconfigured node keeps its series
      loop_stats_ = std::make_shared<node::LoopStats>(
          "perception", std::chrono::duration_cast<node::Duration>(std::chrono::duration<double>(1.0 / rate)));
      add_loop_stats(loop_stats_);
    }
    cloud_sub_ = std::make_unique<ipc::FrameSubscriber<ipc::PointCloudFrame>>(
        participant(), registry::require_topic(registry::topic::kTofCloud),
        [this](const ipc::PointCloudFrame& frame, const ipc::SampleMeta&) { on_cloud(frame); });
    worker_ = std::jthread([this](std::stop_token stop) { work(stop); });
    health_timer_ = create_timer("health", 200ms, [this](const node::TimerTick&) { update_health(); });
    log().info("attention: {} nodes, loop {}, neck {}, rungs {}", params_->gng.max_nodes, prm.attention ? "closed" : "open",
               neck_enabled_ ? neck_joint_ : std::string("off"), rungs_enabled_ ? "on" : "off");
    return node::CallbackResult::kSuccess;
  }

  node::CallbackResult on_activate() override {
    activated_at_ns_ = steady_ns();
    active_.store(true);
    return node::CallbackResult::kSuccess;
  }
  node::CallbackResult on_deactivate() override {
    active_.store(false);
    return node::CallbackResult::kSuccess;
  }
  node::CallbackResult on_cleanup() override {
    cloud_sub_.reset();
    stop_worker();
    joints_sub_.reset();
    cancel_timer(health_timer_);
    return node::CallbackResult::kSuccess;
  }
  node::CallbackResult on_shutdown(node::State) override {
    active_.store(false);
    cloud_sub_.reset();
    stop_worker();
    return node::CallbackResult::kSuccess;
  }

 private:
  static std::int64_t steady_ns() { return std::chrono::steady_clock::now().time_since_epoch().count(); }

  // "gng.lambda: ..." -> "cfg.yaml:4: gng.lambda: ..." when the field is a parameter of ours.
  std::string located(const std::string& what) const {
    const auto colon = what.find(':');
    if (colon != std::string::npos) {
      std::string key = what.substr(0, colon);
      const auto keys = params().keys();
      const auto declared = [&](const std::string& k) { return std::find(keys.begin(), keys.end(), k) != keys.end(); };
      if (key == "affordance.track_timeout_ns") key = "affordance.track_timeout";
      // Fields the service shares between the cores (up, viewpoint, pathway, neck) are top-level keys.
      for (const char* part : {"affordance.", "segmentation.", "rungs."})
        if (!declared(key) && key.rfind(part, 0) == 0 && declared(key.substr(std::strlen(part)))) key = key.substr(std::strlen(part));
      if (declared(key)) return params().source(key) + ": " + key + what.substr(colon);
    }
    return what;
  }

  void stop_worker() {
    if (worker_.joinable()) {
      worker_.request_stop();
      cv_.notify_all();
      worker_.join();
    }
  }

  // Middleware thread: copy the frame (only the rows in use) and hand it over; never waits for
  // the core, except in lock-step, where every frame is answered (the simulation waits for the
  // neck's goals), so a frame waits here for the worker to take the one before.
  void on_cloud(const ipc::PointCloudFrame& frame) {
    received_.fetch_add(1);
    if (!active_.load()) return;
    if (frame.width * std::uint64_t{frame.height} > ipc::PointCloudFrame::kMaxPoints) {
      rejected_.fetch_add(1);
      return;
    }
    {
      std::unique_lock lock(mutex_);
      if (has_pending_ && lockstep()) taken_cv_.wait_for(lock, std::chrono::seconds(1), [&] { return !has_pending_; });
      if (has_pending_) dropped_.fetch_add(1);  // the worker is busy: the newer frame replaces it
      std::memcpy(static_cast<void*>(pending_.get()), &frame, offsetof(ipc::PointCloudFrame, points));
      std::memcpy(pending_->points, frame.points, frame.point_count() * sizeof(ipc::PointXyz));
      has_pending_ = true;
      arrived_ns_ = steady_ns();
    }
    cv_.notify_one();
  }

  void work(std::stop_token stop) {
    while (!stop.stop_requested()) {
      std::int64_t arrived = 0;
      {
        std::unique_lock lock(mutex_);
        cv_.wait(lock, [&] { return has_pending_ || stop.stop_requested(); });
        if (stop.stop_requested()) return;
        std::swap(pending_, work_);
        has_pending_ = false;
        arrived = arrived_ns_;
      }
      taken_cv_.notify_all();
      try {
        process(*work_, arrived);
      } catch (const std::exception& e) {
        rejected_.fetch_add(1);
        log().warn("frame {}: {}", work_->header.seq, e.what());
      }
    }
  }

  // Worker thread: Alg. 7 over one frame, then the messages.
  void process(const ipc::PointCloudFrame& frame, std::int64_t arrived_ns) {
    const std::int64_t stamp = frame.header.stamp_ns;
    const float dt = last_stamp_ns_ > 0 && stamp > last_stamp_ns_ ? static_cast<float>(stamp - last_stamp_ns_) * 1e-9f : 0.0f;
    last_stamp_ns_ = stamp;
    const auto& prm = *params_;
    auto& st = *state_;
    // The neck angle the cloud was fused with (hal_tof); without one, the last joint state's.
    const float neck = std::isfinite(frame.neck_angle) ? frame.neck_angle : neck_angle_.load();
    att::AffordanceInput in{stamp, neck, std::min(dt, 0.5f)};
    const std::span<const ipc::PointXyz> cloud(frame.points, frame.point_count());

    const auto t0 = std::chrono::steady_clock::now();
    const int n = prm.attention ? st.n_spheres : 0;
    const att::GngStepStats gs =
        att::gng_step(prm.gng, st.gng, cloud, std::span<const att::AttentionSphere>(st.spheres.data(), static_cast<std::size_t>(n)));
    const auto t1 = std::chrono::steady_clock::now();
    att::segment(prm.segmentation, st.gng, st.segmentation);
    const auto t2 = std::chrono::steady_clock::now();
    att::affordance_step(prm.affordance, st.gng, st.segmentation, st.affordance, in);
    st.n_spheres = att::attention_spheres(st.affordance, st.spheres);
    if (rungs_enabled_) att::rung_step(*rung_params_, st.gng, st.affordance, *rungs_, &st.segmentation);
    const auto t3 = std::chrono::steady_clock::now();

    const std::string frame_id(frame.header.frame_id, strnlen(frame.header.frame_id, sizeof frame.header.frame_id));
    publish_topology(stamp, frame_id, gs.samples, n, t1 - t0);
    publish_surfaces(stamp, frame_id, t2 - t1);
    publish_affordances(stamp, frame_id, t3 - t2);
    if (neck_enabled_) publish_neck(stamp);
    const auto t4 = std::chrono::steady_clock::now();
    // The loop's tick is the frame's arrival; its duration runs to the last message sent.
    const node::Time arrived{std::chrono::nanoseconds(arrived_ns)};
    loop_stats_->record(arrived, arrived, std::chrono::duration_cast<node::Duration>(t4.time_since_epoch()) - arrived);
    processed_.fetch_add(1);
    last_processed_ns_.store(steady_ns());
  }

  void publish_topology(std::int64_t stamp, const std::string& frame_id, int samples, int n_spheres,
                        std::chrono::steady_clock::duration took) {
    const auto& st = *state_;
    auto& m = topology_;
    m.Clear();
    m.mutable_header()->set_stamp_ns(stamp);
    m.mutable_header()->set_frame_id(frame_id);
    int index = 0;
    for (std::size_t s = 0; s < st.gng.nodes.size(); ++s) {
      const att::GngNode& node = st.gng.nodes[s];
      slot_index_[s] = node.alive ? index++ : -1;
      if (!node.alive) continue;
      auto* out = m.add_nodes();
      out->set_id(node.id);
      set_vec(out->mutable_position(), node.h);
      set_vec(out->mutable_normal(), st.affordance.node_normal[s]);
      out->set_strength(node.strength);
      out->set_label(static_cast<v1::SurfaceLabel>(st.segmentation.node_label[s]));
      out->set_error(node.error);
      out->set_utility(node.utility);
    }
    for (std::size_t s = 0; s < st.gng.nodes.size(); ++s) {
      const att::GngNode& node = st.gng.nodes[s];
      if (!node.alive) continue;
      for (int k = 0; k < node.degree; ++k) {
        const auto j = static_cast<std::size_t>(node.neighbour[static_cast<std::size_t>(k)]);
        if (j <= s) continue;  // each undirected edge once
        auto* e = m.add_edges();
        e->set_a(static_cast<std::uint32_t>(slot_index_[s]));
        e->set_b(static_cast<std::uint32_t>(slot_index_[j]));
        e->set_age(node.age[static_cast<std::size_t>(k)]);
      }
    }
    for (int k = 0; k < n_spheres; ++k) {
      auto* a = m.add_attention();
      set_vec(a->mutable_center(), st.gng.spheres[static_cast<std::size_t>(k)].center);
      a->set_radius(st.gng.spheres[static_cast<std::size_t>(k)].radius);
    }
    m.set_iterations(static_cast<std::uint32_t>(samples));
    m.set_compute_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(took).count());
    topology_pub_->publish(m, ipc::Stamp::kKeep);
  }

  void publish_surfaces(std::int64_t stamp, const std::string& frame_id, std::chrono::steady_clock::duration took) {
    const auto& st = *state_;
    const auto& seg = st.segmentation;
    auto& m = surfaces_;
    m.Clear();
    m.mutable_header()->set_stamp_ns(stamp);
    m.mutable_header()->set_frame_id(frame_id);
    for (std::size_t r = 0; r < seg.regions.size(); ++r) {
      const att::Region& region = seg.regions[r];
      auto* out = m.add_surfaces();
      out->set_id(static_cast<std::uint32_t>(r));
      out->set_label(static_cast<v1::SurfaceLabel>(region.label));
      set_vec(out->mutable_centroid(), region.centroid);
      set_vec(out->mutable_normal(), region.normal);
      set_vec(out->mutable_extent(), region.extent);
      Eigen::Matrix3f axes = region.axes;
      if (axes.determinant() < 0) axes.col(2) = -axes.col(2);  // a rotation, not a reflection
      const Eigen::Quaternionf q(axes);
      auto* o = out->mutable_orientation();
      o->set_x(q.x()), o->set_y(q.y()), o->set_z(q.z()), o->set_w(q.w());
      out->set_area(region.area);
      out->set_slope(region.slope);
    }
    for (std::size_t s = 0; s < st.gng.nodes.size(); ++s) {
      const std::int32_t r = seg.node_region[s];
      if (st.gng.nodes[s].alive && r >= 0 && r < m.surfaces_size()) m.mutable_surfaces(r)->add_node_ids(st.gng.nodes[s].id);
    }
    for (const att::Facet& facet : seg.facets) {
      for (const std::int32_t v : facet.v) m.add_facet_node_ids(st.gng.nodes[static_cast<std::size_t>(v)].id);
      m.add_facet_surface_ids(static_cast<std::uint32_t>(std::max(facet.region, 0)));
    }
    m.set_compute_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(took).count());
    surfaces_pub_->publish(m, ipc::Stamp::kKeep);
  }

  void publish_affordances(std::int64_t stamp, const std::string& frame_id, std::chrono::steady_clock::duration took) {
    const auto& af = state_->affordance;
    auto& m = affordances_;
    m.Clear();
    m.mutable_header()->set_stamp_ns(stamp);
    m.mutable_header()->set_frame_id(frame_id);
    if (!af.attention.empty()) {  // the largest group first
      auto* a = m.mutable_attention();
      set_vec(a->mutable_center(), af.attention.front().sphere.center);
      a->set_radius(af.attention.front().sphere.radius);
      a->set_density(af.attention.front().alpha);
    }
    for (const att::TrackedObstacle& ob : af.obstacles) {
      auto* out = m.add_obstacles();
      out->set_id(ob.id);
      set_vec(out->mutable_position(), ob.position);
      set_vec(out->mutable_size(), ob.size);
      out->set_height(ob.height);
      out->set_first_seen_ns(ob.first_seen_ns);
    }
    if (rungs_enabled_) {
      const float age_max = rung_params_->age_max;
      for (const att::Rung& r : rungs_->rungs) {
        auto* g = m.add_grasps();
        g->set_id(r.id);
        g->set_label(v1::SURFACE_LABEL_RUNG);
        set_vec(g->mutable_axis_start(), r.start);
        set_vec(g->mutable_axis_end(), r.end);
        set_vec(g->mutable_grasp_direction(), r.grasp_direction);
        g->set_diameter(r.diameter);
        g->set_evaluation(r.evaluation);
        g->set_inliers(static_cast<std::uint32_t>(r.inliers));
        g->set_outliers(static_cast<std::uint32_t>(r.outliers));
        g->set_age(r.age);
        g->set_confidence(std::clamp(r.age / age_max, 0.0f, 1.0f));
        g->set_detected(r.detected);
        set_vec(g->mutable_safe_start(), r.safe_start);
        set_vec(g->mutable_safe_end(), r.safe_end);
        g->set_safe(r.safe);
      }
    }
    m.set_compute_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(took).count());
    affordances_pub_->publish(m, ipc::Stamp::kKeep);
  }

  void publish_neck(std::int64_t stamp) {
    auto& m = command_;
    m.Clear();
    m.mutable_header()->set_stamp_ns(stamp);
    m.set_source("attention");
    m.set_valid_for_ns(neck_valid_for_ns_);
    auto* j = m.add_joints();
    j->set_name(neck_joint_);
    j->set_mode(v1::JOINT_CONTROL_MODE_POSITION);
    j->set_position(state_->affordance.neck_target);
    command_pub_->publish(m, ipc::Stamp::kKeep);
  }

  // Executor: health from the frame flow. The message always carries the frame account (frames
  // dropped while busy are normal load shedding, not a fault; the heartbeat has no other place
  // for them).
  void update_health() {
    if (!active_.load()) return;
    const std::int64_t last = last_processed_ns_.load();
    const std::int64_t since = steady_ns() - (last == 0 ? activated_at_ns_ : last);
    const std::string account = "frames received " + std::to_string(received_.load()) + ", processed " +
                                std::to_string(processed_.load()) + ", dropped (busy) " + std::to_string(dropped_.load()) +
                                ", rejected " + std::to_string(rejected_.load());
    if (since > frame_timeout_ns_)
      set_health(v1::HEALTH_LEVEL_WARN, "no cloud on /sensors/tof/cloud for " + std::to_string(since / 1'000'000) + " ms; " + account);
    else
      set_health(v1::HEALTH_LEVEL_OK, account);
  }

  std::unique_ptr<const att::PerceptionParams> params_;
  std::unique_ptr<const att::RungParams> rung_params_;
  std::unique_ptr<att::PerceptionState> state_;  // worker thread only (while it runs)
  std::unique_ptr<att::RungState> rungs_;
  bool rungs_enabled_ = false;
  bool neck_enabled_ = true;
  std::string neck_joint_;
  std::int64_t neck_valid_for_ns_ = 0;
  std::int64_t frame_timeout_ns_ = 0;
  std::int64_t activated_at_ns_ = 0;
  std::atomic<float> neck_angle_{0};
  std::atomic<bool> active_{false};

  std::unique_ptr<Publisher<v1::TopologyGraph>> topology_pub_;
  std::unique_ptr<Publisher<v1::Surfaces>> surfaces_pub_;
  std::unique_ptr<Publisher<v1::Affordances>> affordances_pub_;
  std::unique_ptr<Publisher<v1::JointCommand>> command_pub_;
  std::unique_ptr<ipc::Subscriber<v1::JointState>> joints_sub_;
  std::unique_ptr<ipc::FrameSubscriber<ipc::PointCloudFrame>> cloud_sub_;
  std::shared_ptr<node::LoopStats> loop_stats_;
  node::TimerId health_timer_{};

  // Hand-over between the middleware thread and the worker.
  std::mutex mutex_;
  std::condition_variable cv_;
  std::condition_variable taken_cv_;  // the worker took the pending frame
  std::unique_ptr<ipc::PointCloudFrame> pending_, work_;
  bool has_pending_ = false;
  std::int64_t arrived_ns_ = 0;
  std::jthread worker_;
  std::atomic<std::uint64_t> received_{0}, processed_{0}, dropped_{0}, rejected_{0};
  std::atomic<std::int64_t> last_processed_ns_{0};

  // Worker thread only: messages reused frame to frame, slot -> index in TopologyGraph.nodes.
  std::int64_t last_stamp_ns_ = 0;
  std::vector<std::int32_t> slot_index_;
  v1::TopologyGraph topology_;
  v1::Surfaces surfaces_;
  v1::Affordances affordances_;
  v1::JointCommand command_;
};

int main(int argc, char** argv) {
  return node::run_node<Attention>(argc, argv, "attention",
                                   "Micro-scope attention service: DD-GNG over /sensors/tof/cloud with the attention "
                                   "loop closed (Alg. 7), labelled surfaces, affordances (attention, obstacles, rungs) "
                                   "and the neck law's target on /actuators/joint_commands");
}
