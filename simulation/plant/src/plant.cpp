// The only translation unit that includes Simbody (C++17, compiled without NDEBUG: Debian's
// libsimbody is built without it and SimTK's StateImpl changes layout with NDEBUG).
//
// Never `using namespace SimTK`: its unconstrained operator templates then capture Eigen's
// internal comparisons. SimTK names are spelled st::.
#include "felis/sim/plant.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include <Simbody.h>

#include "felis/robot/kinematics.h"
#include "felis/sim/random.h"

namespace felis::sim {

namespace st = SimTK;

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

Eigen::Vector3d E(const st::Vec3& v) { return {v[0], v[1], v[2]}; }
st::Vec3 S(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Matrix3d E(const st::Rotation& r) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m(i, j) = r[i][j];
  }
  return m;
}
st::Rotation S(const Eigen::Matrix3d& m) {
  st::Mat33 a;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) a[i][j] = m(i, j);
  }
  return st::Rotation(a);  // orthonormalizes
}
Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Spatial vectors are (angular; linear), about a point O fixed in the world that coincides with
// the torso origin at the instant of the evaluation, in world axes.
// Motion cross product v x m and force cross product v x* f (Featherstone's notation).
Vec6 cross_motion(const Vec6& v, const Vec6& m) {
  Vec6 r;
  r.head<3>() = v.head<3>().cross(m.head<3>());
  r.tail<3>() = v.head<3>().cross(m.tail<3>()) + v.tail<3>().cross(m.head<3>());
  return r;
}
Vec6 cross_force(const Vec6& v, const Vec6& f) {
  Vec6 r;
  r.head<3>() = v.head<3>().cross(f.head<3>()) + v.tail<3>().cross(f.tail<3>());
  r.tail<3>() = v.head<3>().cross(f.tail<3>());
  return r;
}

// Dormand-Prince 5(4) tableau.
constexpr double kA21 = 1.0 / 5;
constexpr double kA31 = 3.0 / 40, kA32 = 9.0 / 40;
constexpr double kA41 = 44.0 / 45, kA42 = -56.0 / 15, kA43 = 32.0 / 9;
constexpr double kA51 = 19372.0 / 6561, kA52 = -25360.0 / 2187, kA53 = 64448.0 / 6561,
                 kA54 = -212.0 / 729;
constexpr double kA61 = 9017.0 / 3168, kA62 = -355.0 / 33, kA63 = 46732.0 / 5247,
                 kA64 = 49.0 / 176, kA65 = -5103.0 / 18656;
constexpr double kB1 = 35.0 / 384, kB3 = 500.0 / 1113, kB4 = 125.0 / 192, kB5 = -2187.0 / 6784,
                 kB6 = 11.0 / 84;
// Error weights: b (5th order) - b* (4th order).
constexpr double kE1 = 71.0 / 57600, kE3 = -71.0 / 16695, kE4 = 71.0 / 1920,
                 kE5 = -17253.0 / 339200, kE6 = 22.0 / 525, kE7 = -1.0 / 40;

}  // namespace

const char* to_string(Integrator i) {
  switch (i) {
    case Integrator::kSemiImplicitEuler: return "euler";
    case Integrator::kHeun: return "heun";
    case Integrator::kRungeKutta4: return "rk4";
    case Integrator::kDormandPrince45: return "dopri45";
  }
  return "?";
}

bool parse_integrator(const std::string& name, Integrator* out) {
  for (Integrator i : {Integrator::kSemiImplicitEuler, Integrator::kHeun,
                       Integrator::kRungeKutta4, Integrator::kDormandPrince45}) {
    if (name == to_string(i)) {
      *out = i;
      return true;
    }
  }
  return false;
}

// -------------------------------------------------------------------------------------------------

class Plant::Impl {
 public:
  Impl(const robot::RobotDescription& robot, const World& world, const PlantParams& params);

  // Immutable model.
  const robot::RobotDescription desc;
  World world;  // boxes move with move_box(); the rest is fixed
  const PlantParams params;
  ContactScene scene;
  ContactLaw law;
  std::vector<ServoParams> servos;  // per joint

  // Simbody: one mobilized body per link, the torso free.
  st::MultibodySystem system;
  st::SimbodyMatterSubsystem matter;
  mutable st::State state;

  struct Body {  // per link (Simbody creates them in joint order, parents first)
    st::MobilizedBody mobod;
    int parent = -1;  // link index, -1 for the torso
    int u0 = 0;       // first generalized speed
    double mass = 0;
    Eigen::Vector3d com = Eigen::Vector3d::Zero();      // link frame
    Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the com, link frame
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();    // joint axis, link frame (pins)
  };
  std::vector<Body> bodies;
  std::vector<int> joint_q, joint_u;  // per joint

  // Per body and evaluation: the pose from Simbody's Position stage, then everything about O
  // (see cross_motion): motion subspace, spatial inertia, velocity, bias acceleration, force.
  struct Kinematics {
    Eigen::Matrix3d r;  // body to world
    Eigen::Vector3d p;  // body origin, world
    Vec6 s;             // pin: the joint's motion subspace (a; (p - O) x a)
    Mat6 inertia;       // spatial inertia about O
    Vec6 v;             // spatial velocity: (w; velocity of the body-fixed point at O)
    Vec6 a;             // spatial acceleration (bias only unless udot is given)
    Vec6 f;             // net spatial force of the subtree, RNEA backward pass
    Vec6 ext;           // applied spatial force about O (gravity, contacts)
    double u = 0;       // pin: the joint rate
    // Velocity of the body's material point at world position x.
    Eigen::Vector3d point_velocity(const Eigen::Vector3d& x, const Eigen::Vector3d& origin) const {
      return v.tail<3>() + v.head<3>().cross(x - origin);
    }
  };
  mutable std::vector<Kinematics> kin;  // per link
  std::vector<int> mobod_index;         // per link: Simbody's MobilizedBodyIndex
  int nq = 0, nu = 0, nz = 0, nx = 0;
  Eigen::VectorXd armature;  // per u

  struct Sphere {
    int link = 0;
    Eigen::Vector3d center = Eigen::Vector3d::Zero();
    double radius = 0;
  };
  std::vector<Sphere> spheres;  // per contact of the description
  std::vector<Sphere> touch;    // per leg: the hook-cavity switch sphere
  int imu_link = 0;
  Eigen::Isometry3d imu_pose = Eigen::Isometry3d::Identity();

  // Changing state.
  double t = 0;
  std::uint64_t steps = 0;
  std::uint64_t seed = 0;
  Eigen::VectorXd x;  // [q, u, z]
  double h_next = 0;
  std::vector<JointCommand> commands;
  std::vector<double> limit_scale;  // per joint
  PlantStats stats;
  mutable PlantState out;
  mutable bool out_valid = false;

  // Preallocated workspace.
  Eigen::VectorXd x0, xs, k1, k2, k3, k4, k5, k6, k7, err;
  st::Vector u_st, qdot;      // for Simbody's N(q)
  Eigen::VectorXd tau;        // applied generalized forces (servos, friction, stops), per u
  Eigen::VectorXd bias;       // RNEA with udot = 0: C(q, u) - J^T f_ext
  std::vector<Mat6> composite;
  Eigen::MatrixXd mass;           // M + armature, factored in place by factor_mass_matrix()
  std::vector<int> dof_parent;    // lambda(k): the parent dof of dof k in the tree, -1 for none
  Eigen::VectorXd rhs, udot_out;
  mutable std::vector<ContactHit> hits;

  // Where rhs() reports per-joint and per-contact figures when asked (state()).
  struct Capture {
    PlantState* s = nullptr;
    Eigen::VectorXd* udot = nullptr;
  };

  void build_model();
  void initial_state(std::uint64_t seed);
  void load_state(const Eigen::VectorXd& xv) const;
  // Inverse dynamics (RNEA) at the loaded state: generalized forces that produce `udot` (null:
  // zero) against the applied external forces kin[].ext; leaves body accelerations in kin[].a.
  void inverse_dynamics(const Eigen::VectorXd* udot, Eigen::VectorXd& forces) const;
  void assemble_mass_matrix(Eigen::MatrixXd& m) const;
  void factor_mass_matrix(Eigen::MatrixXd& m) const;
  void solve_factored(const Eigen::MatrixXd& l, Eigen::VectorXd& b) const;
  void rhs_eval(double time, const Eigen::VectorXd& xv, Eigen::VectorXd& dx,
                const Capture* capture = nullptr);
  void normalize(Eigen::VectorXd& xv) const;
  bool finite_and_sane(const Eigen::VectorXd& xv) const;
  StepStatus fixed_step(double h);
  StepStatus dopri_advance(double t_end);
  void compute_outputs() const;
  double energy() const;
};

Plant::Impl::Impl(const robot::RobotDescription& robot_, const World& world_,
                  const PlantParams& params_)
    : desc(robot_), world(world_), params(params_), scene(world_), matter(system) {
  if (!(params.step > 0 && params.step <= 0.1)) {
    throw std::invalid_argument("PlantParams.step: " + std::to_string(params.step) +
                                " s out of range (0, 0.1]");
  }
  if (!(params.tolerance > 0)) throw std::invalid_argument("PlantParams.tolerance must be > 0");
  if (!(params.gravity >= 0)) throw std::invalid_argument("PlantParams.gravity must be >= 0");
  desc.posture(params.posture);  // throws std::out_of_range naming an unknown posture
  law = make_contact_law(desc.contact_material());
  law.stribeck_velocity = params.stribeck_velocity;
  law.relaxation_time = params.friction_relaxation_time;
  for (std::size_t j = 0; j < desc.joints().size(); ++j) {
    servos.push_back(make_servo_params(desc.servo_of(static_cast<int>(j)),
                                       params.gear_coulomb_velocity));
  }
  build_model();
}

void Plant::Impl::build_model() {
  const auto& links = desc.links();
  bodies.resize(links.size());
  auto rigid = [&](std::size_t l) {
    const robot::Inertial& in = links[l].inertial;
    Body& b = bodies[l];
    b.mass = in.mass;
    b.com = in.com;
    b.inertia = in.inertia;
    const st::Inertia about_com(st::Vec3(in.inertia(0, 0), in.inertia(1, 1), in.inertia(2, 2)),
                                st::Vec3(in.inertia(0, 1), in.inertia(0, 2), in.inertia(1, 2)));
    return st::Body::Rigid(
        st::MassProperties(in.mass, S(in.com), about_com.shiftFromMassCenter(S(in.com), in.mass)));
  };
  bodies[0].mobod = st::MobilizedBody::Free(matter.Ground(), st::Transform(), rigid(0), st::Transform());
  // Joints are listed parent first (the loader checks it): create the child links in joint order.
  for (const robot::Joint& j : desc.joints()) {
    Body& b = bodies[j.child_link];
    const st::Body::Rigid body = rigid(j.child_link);
    b.parent = j.parent_link;
    b.axis = j.axis;
    // Pin rotates about z of F and M; align z with the joint axis, M fixed in the child at the
    // joint frame so that at q = 0 the child frame is the joint frame.
    const st::Rotation r_align(st::UnitVec3(S(j.axis)), st::ZAxis);
    const st::Transform x_pf(S(Eigen::Matrix3d(j.origin.linear())) * r_align,
                             S(Eigen::Vector3d(j.origin.translation())));
    const st::Transform x_bm(r_align, st::Vec3(0));
    b.mobod = st::MobilizedBody::Pin(bodies[j.parent_link].mobod, x_pf, body, x_bm);
  }
  state = system.realizeTopology();
  system.realizeModel(state);
  nq = state.getNQ();
  nu = state.getNU();
  for (Body& b : bodies) b.u0 = b.mobod.getFirstUIndex(state);
  kin.resize(bodies.size());
  for (const Body& b : bodies) mobod_index.push_back(b.mobod.getMobilizedBodyIndex());
  joint_q.resize(desc.joints().size());
  joint_u.resize(desc.joints().size());
  armature = Eigen::VectorXd::Zero(nu);
  for (std::size_t j = 0; j < desc.joints().size(); ++j) {
    const Body& b = bodies[desc.joints()[j].child_link];
    joint_q[j] = b.mobod.getFirstQIndex(state);
    joint_u[j] = b.u0;
    armature[joint_u[j]] = params.rotor_inertia ? servos[j].rotor_inertia : 0.0;
  }
  for (const robot::ContactSphere& c : desc.contacts()) {
    spheres.push_back({c.link_index, c.center, c.radius});
  }
  for (const robot::Leg& leg : desc.legs()) {
    const robot::FootSensor& f = desc.foot_sensors()[leg.foot_sensor];
    touch.push_back({desc.contacts()[leg.foot].link_index, f.touch_center, f.touch_radius});
  }
  const auto [imu_l, imu_mount] = desc.resolve_frame(desc.imu().parent);
  imu_link = imu_l;
  imu_pose = imu_mount * desc.imu().pose;

  nz = 3 * static_cast<int>(spheres.size());
  nx = nq + nu + nz;
  for (Eigen::VectorXd* v : {&x, &x0, &xs, &k1, &k2, &k3, &k4, &k5, &k6, &k7, &err}) {
    v->setZero(nx);
  }
  u_st.resize(nu);
  qdot.resize(nq);
  tau.setZero(nu);  // the torso's entries stay 0
  bias.setZero(nu);
  composite.resize(bodies.size());
  mass.setZero(nu, nu);
  dof_parent.assign(nu, -1);
  for (int k = 1; k < 6; ++k) dof_parent[k] = k - 1;  // the free torso: a chain of 6
  for (const robot::Joint& j : desc.joints()) {
    const Body& b = bodies[j.child_link];
    dof_parent[b.u0] = j.parent_link == 0 ? 5 : bodies[j.parent_link].u0;
  }
  rhs.setZero(nu);
  udot_out.setZero(nu);
  hits.reserve(scene.max_hits());
  out.joints.resize(desc.joints().size());
  out.contacts.resize(spheres.size());
  out.feet.resize(desc.legs().size());
  out.links.resize(desc.links().size());
}

void Plant::Impl::initial_state(std::uint64_t seed_) {
  seed = seed_;
  std::vector<double> q = desc.posture(params.posture).positions;
  if (params.initial_joint_jitter > 0) {
    Rng rng(derive_seed(seed, 0x706c616e74ull));  // stream "plant"
    for (std::size_t j = 0; j < q.size(); ++j) {
      const double unit = 2 * rng.uniform() - 1;
      const auto& lim = desc.joints()[j].limits;
      q[j] = std::clamp(q[j] + params.initial_joint_jitter * unit, lim.lower, lim.upper);
    }
  }
  // Torso aligned with the ground's mean normal under it, yawed, lowest sphere just clear.
  const double bx = params.base_xy.x(), by = params.base_xy.y();
  auto ground_z = [&](double px, double py) {
    // Height of the ground: clearance of a point sphere at z = 0 is -height * n_z.
    Eigen::Vector3d n;
    const double c = scene.ground_clearance(Eigen::Vector3d(px, py, 0), 0, &n);
    return -c / n.z();
  };
  const double dx = 0.25, dy = 0.12;
  const Eigen::Vector3d normal =
      Eigen::Vector3d(-(ground_z(bx + dx, by) - ground_z(bx - dx, by)) / (2 * dx),
                      -(ground_z(bx, by + dy) - ground_z(bx, by - dy)) / (2 * dy), 1.0)
          .normalized();
  const Eigen::Matrix3d r =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), normal).toRotationMatrix() *
      Eigen::AngleAxisd(params.base_yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::vector<Eigen::Isometry3d> poses;
  robot::link_poses(desc, q, poses);
  double z = ground_z(bx, by) + 1.0;
  for (int iter = 0; iter < 8; ++iter) {
    double lowest = std::numeric_limits<double>::infinity();
    double nz_min = 1;
    for (const Sphere& s : spheres) {
      const Eigen::Vector3d c = r * (poses[s.link] * s.center) + Eigen::Vector3d(bx, by, z);
      Eigen::Vector3d n;
      const double clear = scene.ground_clearance(c, s.radius, &n);
      if (clear < lowest) {
        lowest = clear;
        nz_min = n.z();
      }
    }
    z += (params.base_clearance - lowest) / nz_min;
  }

  x.setZero(nx);
  const Eigen::Quaterniond quat(r);
  x[0] = quat.w();
  x[1] = quat.x();
  x[2] = quat.y();
  x[3] = quat.z();
  x[4] = params.base_xy.x();
  x[5] = params.base_xy.y();
  x[6] = z;
  for (std::size_t j = 0; j < q.size(); ++j) x[joint_q[j]] = q[j];
  t = 0;
  steps = 0;
  h_next = params.step;
  commands.assign(desc.joints().size(), JointCommand{});
  for (std::size_t j = 0; j < q.size(); ++j) commands[j].position = q[j];
  limit_scale.assign(desc.joints().size(), 1.0);
  stats = PlantStats{};
  out_valid = false;
}

void Plant::Impl::load_state(const Eigen::VectorXd& xv) const {
  // Element access through st::Vector's operator[] is an out-of-line call: use the raw data.
  double* q = state.updQ().updContiguousScalarData();
  const double qn = std::sqrt(xv[0] * xv[0] + xv[1] * xv[1] + xv[2] * xv[2] + xv[3] * xv[3]);
  for (int i = 0; i < 4; ++i) q[i] = xv[i] / qn;
  for (int i = 4; i < nq; ++i) q[i] = xv[i];
  double* u = state.updU().updContiguousScalarData();
  for (int i = 0; i < nu; ++i) u[i] = xv[nq + i];
  // Simbody realizes the positions only; velocities and dynamics are propagated below.
  system.realize(state, st::Stage::Position);
  const Eigen::Vector3d origin = E(bodies[0].mobod.getBodyTransform(state).p());
  for (std::size_t l = 0; l < bodies.size(); ++l) {
    const Body& b = bodies[l];
    const st::Transform& xgb = b.mobod.getBodyTransform(state);
    Kinematics& k = kin[l];
    k.r = E(xgb.R());
    k.p = E(xgb.p());
    const Eigen::Vector3d a = k.r * b.axis;
    k.s << a, (k.p - origin).cross(a);
    const Eigen::Vector3d c = k.p + k.r * b.com - origin;
    const Eigen::Matrix3d cx = skew(c);
    k.inertia.topLeftCorner<3, 3>().noalias() = k.r * b.inertia * k.r.transpose();
    k.inertia.topLeftCorner<3, 3>().noalias() -= b.mass * cx * cx;
    k.inertia.topRightCorner<3, 3>() = b.mass * cx;
    k.inertia.bottomLeftCorner<3, 3>() = -b.mass * cx;
    k.inertia.bottomRightCorner<3, 3>() = b.mass * Eigen::Matrix3d::Identity();
  }
  // Velocities: the free torso's u is (w, v of its origin = O); each pin adds s u.
  kin[0].v = xv.segment<6>(nq);
  for (const robot::Joint& j : desc.joints()) {
    Kinematics& c = kin[j.child_link];
    c.u = xv[nq + bodies[j.child_link].u0];
    c.v = kin[j.parent_link].v + c.s * c.u;
  }
}

void Plant::Impl::inverse_dynamics(const Eigen::VectorXd* udot, Eigen::VectorXd& forces) const {
  // Forward: accelerations. The torso's spatial acceleration about the fixed point O is
  // (dw; dv - w x v), dv the acceleration of its origin.
  Kinematics& root = kin[0];
  root.a.setZero();
  if (udot != nullptr) root.a = udot->head<6>();
  root.a.tail<3>() -= root.v.head<3>().cross(root.v.tail<3>());
  for (const robot::Joint& j : desc.joints()) {
    Kinematics& c = kin[j.child_link];
    const int u = bodies[j.child_link].u0;
    c.a = kin[j.parent_link].a + cross_motion(c.v, c.s) * c.u;
    if (udot != nullptr) c.a += c.s * (*udot)[u];
  }
  // Net forces, then backward to the root.
  for (std::size_t l = 0; l < bodies.size(); ++l) {
    Kinematics& k = kin[l];
    k.f = k.inertia * k.a + cross_force(k.v, k.inertia * k.v) - k.ext;
  }
  const auto& joints = desc.joints();
  for (std::size_t i = joints.size(); i-- > 0;) {
    const robot::Joint& j = joints[i];
    Kinematics& c = kin[j.child_link];
    forces[bodies[j.child_link].u0] = c.s.dot(c.f);
    kin[j.parent_link].f += c.f;
  }
  forces.head<6>() = kin[0].f;
}

// Composite-rigid-body mass matrix about the torso origin O, in world axes. Spatial vectors are
// (angular; linear), a body's motion subspace column for a pin is (a; (p - O) x a); the free
// torso's six columns are the identity in these coordinates. Plus the rotor inertias.
void Plant::Impl::assemble_mass_matrix(Eigen::MatrixXd& m) const {
  auto& comp = const_cast<std::vector<Mat6>&>(composite);
  for (std::size_t l = 0; l < bodies.size(); ++l) comp[l] = kin[l].inertia;
  const auto& joints = desc.joints();
  for (std::size_t j = joints.size(); j-- > 0;) comp[joints[j].parent_link] += comp[joints[j].child_link];
  // Only the tree's sparsity pattern is written: entries between dofs of different branches are
  // zero (set once by the caller) and stay zero through factor_mass_matrix() too.
  m.topLeftCorner<6, 6>() = comp[0];
  Vec6 f;
  for (const robot::Joint& j : joints) {
    const Body& b = bodies[j.child_link];
    f.noalias() = comp[j.child_link] * kin[j.child_link].s;
    m(b.u0, b.u0) = kin[j.child_link].s.dot(f);
    for (int p = b.parent; p > 0; p = bodies[p].parent) {
      const int up = bodies[p].u0;
      m(up, b.u0) = m(b.u0, up) = kin[p].s.dot(f);
    }
    m.block<6, 1>(0, b.u0) = f;
    m.block<1, 6>(b.u0, 0) = f.transpose();
  }
  m.diagonal() += armature;
}

// M = L^T L with L lower triangular and the tree's sparsity (Featherstone, RBDA 6.5): L_ki is
// nonzero only for i an ancestor dof of k, so the cost is sum(depth^2) rather than n^3 / 3.
void Plant::Impl::factor_mass_matrix(Eigen::MatrixXd& m) const {
  const int* lambda = dof_parent.data();
  const int n = nu;
  double* h = m.data();  // column-major: h(r, c) = h[r + c * n]
  for (int k = n - 1; k >= 0; --k) {
    const double d = std::sqrt(h[k + k * n]);
    h[k + k * n] = d;
    for (int i = lambda[k]; i >= 0; i = lambda[i]) h[k + i * n] /= d;
    for (int i = lambda[k]; i >= 0; i = lambda[i]) {
      const double hki = h[k + i * n];
      for (int j = i; j >= 0; j = lambda[j]) h[i + j * n] -= hki * h[k + j * n];
    }
  }
}

// Solves L^T L x = b in place.
void Plant::Impl::solve_factored(const Eigen::MatrixXd& m, Eigen::VectorXd& rhs_x) const {
  const int* lambda = dof_parent.data();
  const int n = nu;
  const double* l = m.data();
  double* b = rhs_x.data();
  for (int i = n - 1; i >= 0; --i) {
    b[i] /= l[i + i * n];
    for (int j = lambda[i]; j >= 0; j = lambda[j]) b[j] -= l[i + j * n] * b[i];
  }
  for (int i = 0; i < n; ++i) {
    for (int j = lambda[i]; j >= 0; j = lambda[j]) b[i] -= l[i + j * n] * b[j];
    b[i] /= l[i + i * n];
  }
}

void Plant::Impl::rhs_eval(double time, const Eigen::VectorXd& xv, Eigen::VectorXd& dx,
                           const Capture* capture) {
  ++stats.evaluations;
  load_state(xv);
  const Eigen::Vector3d& origin = kin[0].p;
  const Eigen::Vector3d g(0, 0, -params.gravity);

  // Gravity at every body's centre of mass, as a spatial force about O.
  for (std::size_t l = 0; l < bodies.size(); ++l) {
    const Body& b = bodies[l];
    Kinematics& k = kin[l];
    const Eigen::Vector3d f = b.mass * g;
    k.ext << (k.p + k.r * b.com - origin).cross(f), f;
  }

  // Servos, gear friction and limit stops.
  for (std::size_t j = 0; j < servos.size(); ++j) {
    const double qj = xv[joint_q[j]], wj = xv[nq + joint_u[j]];
    const ServoTorque tq = servo_torque(servos[j], commands[j], qj, wj, limit_scale[j]);
    const auto& lim = desc.joints()[j].limits;
    double stop = 0;
    if (qj < lim.lower) stop = std::max(0.0, params.limit_stiffness * (lim.lower - qj) - params.limit_damping * wj);
    if (qj > lim.upper) stop = std::min(0.0, params.limit_stiffness * (lim.upper - qj) - params.limit_damping * wj);
    tau[joint_u[j]] = tq.total() + stop;
    const double ratio = std::abs(tq.motor) / servos[j].stall_torque;
    if (ratio > stats.max_effort_ratio) {
      stats.max_effort_ratio = ratio;
      stats.max_effort_joint = static_cast<int>(j);
    }
    if (capture != nullptr) {
      JointState& js = capture->s->joints[j];
      js.position = qj;
      js.velocity = wj;
      js.effort = tq.motor;
      js.friction = tq.friction;
      js.limit_scale = limit_scale[j];
    }
  }

  // Contacts: every sphere against the world; the deepest contact carries the sphere's
  // tangential spring, others get damping-only friction.
  const double mu_s = scene.mu_static(), mu_d = scene.mu_dynamic();
  for (std::size_t i = 0; i < spheres.size(); ++i) {
    const Sphere& sp = spheres[i];
    Kinematics& k = kin[sp.link];
    const Eigen::Vector3d c = k.p + k.r * sp.center;
    const auto zi = xv.segment<3>(nq + nu + 3 * static_cast<int>(i));
    auto zdot = dx.segment<3>(nq + nu + 3 * static_cast<int>(i));
    scene.query(c, sp.radius, time, hits);
    ContactState* cs = capture != nullptr ? &capture->s->contacts[i] : nullptr;
    if (cs != nullptr) *cs = ContactState{c};
    if (hits.empty()) {
      zdot = free_deflection_rate(law, zi);
      continue;
    }
    std::size_t primary = 0;
    for (std::size_t h = 1; h < hits.size(); ++h) {
      if (hits[h].depth > hits[primary].depth) primary = h;
    }
    for (std::size_t h = 0; h < hits.size(); ++h) {
      const ContactHit& hit = hits[h];
      Eigen::Vector3d rate;
      const ContactForce cf = contact_force(law, mu_s, mu_d, hit, k.point_velocity(hit.point, origin),
                                            zi, h == primary, h == primary ? &rate : nullptr);
      if (h == primary) zdot = rate;
      k.ext.head<3>() += (hit.point - origin).cross(cf.force);
      k.ext.tail<3>() += cf.force;
      stats.max_penetration = std::max(stats.max_penetration, hit.depth);
      if (cs != nullptr) {
        cs->force += cf.force;
        cs->normal_force += cf.normal;
        cs->penetration = std::max(cs->penetration, hit.depth);
        cs->in_contact = true;
        cs->sliding = cs->sliding || cf.sliding;
      }
    }
  }

  // Forward dynamics: (M + armature) udot = tau - (C - J^T f_ext).
  inverse_dynamics(nullptr, bias);
  assemble_mass_matrix(mass);
  factor_mass_matrix(mass);
  rhs = tau - bias;
  solve_factored(mass, rhs);
  dx.segment(nq, nu) = rhs;
  // qdot = N(q) u (the torso's quaternion rate), from Simbody at the realized positions.
  double* us = u_st.updContiguousScalarData();
  for (int i = 0; i < nu; ++i) us[i] = xv[nq + i];
  matter.multiplyByN(state, false, u_st, qdot);
  const double* qd = qdot.getContiguousScalarData();
  for (int i = 0; i < nq; ++i) dx[i] = qd[i];
  if (capture != nullptr && capture->udot != nullptr) *capture->udot = rhs;
}

void Plant::Impl::normalize(Eigen::VectorXd& xv) const {
  xv.head<4>().normalize();
}

bool Plant::Impl::finite_and_sane(const Eigen::VectorXd& xv) const {
  if (!xv.allFinite()) return false;
  // A runaway (exploded) state: speeds no servo or fall can produce.
  return xv.segment(nq, nu).cwiseAbs().maxCoeff() < 1e4;
}

StepStatus Plant::Impl::fixed_step(double h) {
  x0 = x;
  switch (params.integrator) {
    case Integrator::kSemiImplicitEuler: {
      rhs_eval(t, x0, k1);
      xs = x0;
      xs.segment(nq, nu) += h * k1.segment(nq, nu);         // u first
      xs.tail(nz) += h * k1.tail(nz);
      // q at t (Position stage still valid), u at t + h.
      double* u = u_st.updContiguousScalarData();
      for (int i = 0; i < nu; ++i) u[i] = xs[nq + i];
      matter.multiplyByN(state, false, u_st, qdot);
      const double* qd = qdot.getContiguousScalarData();
      for (int i = 0; i < nq; ++i) xs[i] += h * qd[i];
      x = xs;
      break;
    }
    case Integrator::kHeun:
      rhs_eval(t, x0, k1);
      xs = x0 + h * k1;
      rhs_eval(t + h, xs, k2);
      x = x0 + (h / 2) * (k1 + k2);
      break;
    case Integrator::kRungeKutta4:
      rhs_eval(t, x0, k1);
      xs = x0 + (h / 2) * k1;
      rhs_eval(t + h / 2, xs, k2);
      xs = x0 + (h / 2) * k2;
      rhs_eval(t + h / 2, xs, k3);
      xs = x0 + h * k3;
      rhs_eval(t + h, xs, k4);
      x = x0 + (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4);
      break;
    case Integrator::kDormandPrince45:
      return dopri_advance(t + h);
  }
  normalize(x);
  if (!finite_and_sane(x)) {
    x = x0;
    return StepStatus::kDiverged;
  }
  t += h;
  ++steps;
  return StepStatus::kOk;
}

StepStatus Plant::Impl::dopri_advance(double t_end) {
  const double tol = params.tolerance;
  bool have_k1 = false;
  bool last = false;
  while (t < t_end) {
    double h = std::min({h_next, params.step, t_end - t});
    x0 = x;
    if (!have_k1) rhs_eval(t, x0, k1);
    for (;;) {
      xs = x0 + h * (kA21 * k1);
      rhs_eval(t + h / 5, xs, k2);
      xs = x0 + h * (kA31 * k1 + kA32 * k2);
      rhs_eval(t + 3 * h / 10, xs, k3);
      xs = x0 + h * (kA41 * k1 + kA42 * k2 + kA43 * k3);
      rhs_eval(t + 4 * h / 5, xs, k4);
      xs = x0 + h * (kA51 * k1 + kA52 * k2 + kA53 * k3 + kA54 * k4);
      rhs_eval(t + 8 * h / 9, xs, k5);
      xs = x0 + h * (kA61 * k1 + kA62 * k2 + kA63 * k3 + kA64 * k4 + kA65 * k5);
      rhs_eval(t + h, xs, k6);
      xs = x0 + h * (kB1 * k1 + kB3 * k3 + kB4 * k4 + kB5 * k5 + kB6 * k6);
      rhs_eval(t + h, xs, k7);
      err = h * (kE1 * k1 + kE3 * k3 + kE4 * k4 + kE5 * k5 + kE6 * k6 + kE7 * k7);
      double e = 0;
      for (int i = 0; i < nx; ++i) {
        const double scale = tol * (1 + std::max(std::abs(x0[i]), std::abs(xs[i])));
        e = std::max(e, std::abs(err[i]) / scale);
      }
      const bool ok = std::isfinite(e) && e <= 1;
      last = h >= t_end - t;
      const double factor =
          std::isfinite(e) ? std::clamp(0.9 * std::pow(std::max(e, 1e-10), -0.2), 0.2, 5.0) : 0.2;
      if (ok) {
        if (!(last && factor < 1)) h_next = h * factor;  // a shortened last step says little
        break;
      }
      ++stats.rejected_steps;
      h *= factor;
      if (h < 1e-10) return StepStatus::kDiverged;
    }
    x = xs;
    normalize(x);
    if (!finite_and_sane(x)) {
      x = x0;
      return StepStatus::kDiverged;
    }
    t = last ? t_end : t + h;
    ++steps;
    k1 = k7;  // first same as last (x was only renormalized, a change within round-off)
    have_k1 = true;
  }
  return StepStatus::kOk;
}

void Plant::Impl::compute_outputs() const {
  auto* self = const_cast<Impl*>(this);
  Eigen::VectorXd& dx = self->k6;  // scratch: the stage vectors are free between steps
  Eigen::VectorXd& udot = self->udot_out;
  Capture cap{&out, &udot};
  const PlantStats keep = stats;  // outputs do not count as integration work
  self->rhs_eval(t, x, dx, &cap);
  self->stats.evaluations = keep.evaluations;
  out.time = t;
  out.steps = steps;

  const Kinematics& torso = kin[0];  // O is the torso origin: v.tail is its velocity
  out.base.position = torso.p;
  out.base.orientation = Eigen::Quaterniond(torso.r);
  out.base.linear_velocity = torso.v.tail<3>();
  out.base.angular_velocity = torso.v.head<3>();
  for (std::size_t l = 0; l < bodies.size(); ++l) {
    out.links[l].linear() = kin[l].r;
    out.links[l].translation() = kin[l].p;
  }

  for (std::size_t l = 0; l < desc.legs().size(); ++l) {
    const robot::Leg& leg = desc.legs()[l];
    const ContactState& c = out.contacts[leg.foot];
    FootState& f = out.feet[l];
    f.position = c.center;
    f.force = c.force;
    f.normal_force = c.normal_force;
    f.penetration = c.penetration;
    f.in_contact = c.in_contact;
    const Kinematics& k = kin[touch[l].link];
    f.sensor_force = std::max(0.0, c.force.dot(k.r * desc.foot_sensors()[leg.foot_sensor].axis));
    scene.query(k.p + k.r * touch[l].center, touch[l].radius, t, hits);
    f.touch = !hits.empty();
  }

  // IMU: the station's classical acceleration from the spatial accelerations under udot,
  // a_P = a_O + alpha x (P - O) + w x v_P, as specific force in the IMU frame.
  inverse_dynamics(&udot, self->bias);
  const Kinematics& k = kin[imu_link];
  const Eigen::Vector3d station = k.p + k.r * imu_pose.translation();
  const Eigen::Vector3d w = k.v.head<3>();
  const Eigen::Vector3d acc = k.a.tail<3>() + k.a.head<3>().cross(station - torso.p) +
                              w.cross(k.point_velocity(station, torso.p));
  const Eigen::Matrix3d r_gi = k.r * imu_pose.linear();
  out.imu.specific_force = r_gi.transpose() * (acc - Eigen::Vector3d(0, 0, -params.gravity));
  out.imu.angular_velocity = r_gi.transpose() * w;
  out.imu.orientation = Eigen::Quaterniond(r_gi);
  out_valid = true;
}

double Plant::Impl::energy() const {
  load_state(x);
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(nu, nu);
  assemble_mass_matrix(m);
  const Eigen::VectorXd u = x.segment(nq, nu);
  double e = 0.5 * u.dot(m * u);
  for (const Body& b : bodies) {
    const st::Transform& xgb = b.mobod.getBodyTransform(state);
    e += b.mass * params.gravity * (E(xgb.p()) + E(xgb.R()) * b.com).z();
  }
  // Elastic energy in the contact springs and the limit stops.
  for (std::size_t i = 0; i < spheres.size(); ++i) {
    const Sphere& sp = spheres[i];
    const st::Transform& xgb = bodies[sp.link].mobod.getBodyTransform(state);
    scene.query(E(xgb.p()) + E(xgb.R()) * sp.center, sp.radius, t, hits);
    for (const ContactHit& h : hits) {
      e += law.stiffness * std::pow(h.depth, law.exponent + 1) / (law.exponent + 1);
    }
    if (!hits.empty()) {
      const Eigen::Vector3d z = x.segment<3>(nq + nu + 3 * static_cast<int>(i));
      e += 0.5 * law.tangential_stiffness * z.squaredNorm();
    }
  }
  for (std::size_t j = 0; j < joint_q.size(); ++j) {
    const double q = x[joint_q[j]];
    const auto& lim = desc.joints()[j].limits;
    const double pen = q < lim.lower ? lim.lower - q : (q > lim.upper ? q - lim.upper : 0.0);
    e += 0.5 * params.limit_stiffness * pen * pen;
  }
  return e;
}

// -------------------------------------------------------------------------------------------------
// Plant

Plant::Plant(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Plant::Plant(Plant&&) noexcept = default;
Plant& Plant::operator=(Plant&&) noexcept = default;
Plant::~Plant() = default;

Plant Plant::create(const robot::RobotDescription& robot, const World& world,
                    const PlantParams& params) {
  validate(world);  // the world library's checks: sizes, finite heights, extents, friction
  auto impl = std::make_unique<Impl>(robot, world, params);
  impl->initial_state(0);
  return Plant(std::move(impl));
}

const robot::RobotDescription& Plant::robot() const { return impl_->desc; }
const World& Plant::world() const { return impl_->world; }
const PlantParams& Plant::params() const { return impl_->params; }
const std::vector<JointCommand>& Plant::commands() const { return impl_->commands; }
double Plant::time() const { return impl_->t; }
const PlantStats& Plant::stats() const { return impl_->stats; }
int Plant::dof() const { return impl_->nu; }

CommandResult Plant::set_commands(const std::vector<JointCommand>& commands) {
  Impl& m = *impl_;
  if (commands.size() != m.commands.size()) return {CommandStatus::kWrongSize, -1};
  for (std::size_t j = 0; j < commands.size(); ++j) {
    if (!std::isfinite(commands[j].position) || !std::isfinite(commands[j].torque)) {
      return {CommandStatus::kNotFinite, static_cast<int>(j)};
    }
  }
  for (std::size_t j = 0; j < commands.size(); ++j) {
    m.commands[j] = commands[j];
    const auto& lim = m.desc.joints()[j].limits;
    m.commands[j].position = std::clamp(commands[j].position, lim.lower, lim.upper);
  }
  m.out_valid = false;  // efforts depend on the commands
  return {};
}

StepStatus Plant::advance(double dt) {
  Impl& m = *impl_;
  if (!(dt > 0)) throw std::invalid_argument("Plant::advance: dt must be > 0");
  m.out_valid = false;
  if (m.params.integrator == Integrator::kDormandPrince45) return m.dopri_advance(m.t + dt);
  const int n = std::max(1, static_cast<int>(std::ceil(dt / m.params.step - 1e-9)));
  const double h = dt / n;
  for (int i = 0; i < n; ++i) {
    if (m.fixed_step(h) != StepStatus::kOk) return StepStatus::kDiverged;
  }
  return StepStatus::kOk;
}

StepStatus Plant::step() { return advance(impl_->params.step); }

const PlantState& Plant::state() const {
  if (!impl_->out_valid) impl_->compute_outputs();
  return impl_->out;
}

void Plant::injure(int leg, InjuryMode mode, double factor) {
  Impl& m = *impl_;
  if (leg < 0 || leg >= static_cast<int>(m.desc.legs().size())) {
    throw std::out_of_range("Plant::injure: no leg " + std::to_string(leg));
  }
  double scale = 1;
  if (mode == InjuryMode::kLimp) scale = 0;
  if (mode == InjuryMode::kWeak) {
    if (!(factor > 0 && factor < 1)) {
      throw std::invalid_argument("Plant::injure: kWeak needs a factor in (0, 1), got " +
                                  std::to_string(factor));
    }
    scale = factor;
  }
  const robot::Leg& l = m.desc.legs()[leg];
  for (int j : {l.hip_y, l.hip_x, l.hip_z, l.knee, l.claw}) m.limit_scale[j] = scale;
  m.out_valid = false;
}

void Plant::move_box(std::size_t index, const Eigen::Isometry3d& pose) {
  if (index >= impl_->world.boxes.size()) {
    throw std::out_of_range("Plant::move_box: no box " + std::to_string(index) + " (the world has " +
                            std::to_string(impl_->world.boxes.size()) + ")");
  }
  impl_->world.boxes[index].pose = pose;
  impl_->scene.move_box(index, pose);
}

void Plant::injure(const std::string& leg, InjuryMode mode, double factor) {
  const auto& legs = impl_->desc.legs();
  for (std::size_t i = 0; i < legs.size(); ++i) {
    if (legs[i].name == leg) return injure(static_cast<int>(i), mode, factor);
  }
  throw std::out_of_range("Plant::injure: no leg '" + leg + "' (legs: lf, rf, lh, rh)");
}

void Plant::reset(std::uint64_t seed) { impl_->initial_state(seed); }

PlantSnapshot Plant::snapshot() const {
  const Impl& m = *impl_;
  PlantSnapshot s;
  s.time = m.t;
  s.steps = m.steps;
  s.x.assign(m.x.data(), m.x.data() + m.x.size());
  s.next_step = m.h_next;
  s.commands = m.commands;
  s.limit_scale = m.limit_scale;
  s.seed = m.seed;
  return s;
}

void Plant::restore(const PlantSnapshot& s) {
  Impl& m = *impl_;
  if (s.x.size() != static_cast<std::size_t>(m.nx) || s.commands.size() != m.commands.size() ||
      s.limit_scale.size() != m.limit_scale.size()) {
    throw std::invalid_argument("Plant::restore: snapshot of a different model (state size " +
                                std::to_string(s.x.size()) + ", expected " + std::to_string(m.nx) + ")");
  }
  m.t = s.time;
  m.steps = s.steps;
  m.x = Eigen::Map<const Eigen::VectorXd>(s.x.data(), m.nx);
  m.h_next = s.next_step;
  m.commands = s.commands;
  m.limit_scale = s.limit_scale;
  m.seed = s.seed;
  m.out_valid = false;
}

Eigen::MatrixXd Plant::mass_matrix() const {
  impl_->load_state(impl_->x);
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(impl_->nu, impl_->nu);
  impl_->assemble_mass_matrix(m);
  return m;
}

Eigen::MatrixXd Plant::simbody_mass_matrix() const {
  impl_->load_state(impl_->x);
  st::Matrix ms;
  impl_->matter.calcM(impl_->state, ms);
  Eigen::MatrixXd m(ms.nrow(), ms.ncol());
  for (int i = 0; i < ms.nrow(); ++i) {
    for (int j = 0; j < ms.ncol(); ++j) m(i, j) = ms(i, j);
  }
  return m;
}

double Plant::mechanical_energy() const { return impl_->energy(); }

namespace {
// The plant's applied forces in Simbody's form: body forces about the body origins.
void simbody_forces(const Plant::Impl& m, st::Vector& mobility, st::Vector_<st::SpatialVec>& body);
}  // namespace

double Plant::forward_dynamics_discrepancy() const {
  Impl& m = *impl_;
  Eigen::VectorXd dx(m.nx);
  m.rhs_eval(m.t, m.x, dx);
  st::Vector mobility, udot;
  st::Vector_<st::SpatialVec> body, a;
  simbody_forces(m, mobility, body);
  m.system.realize(m.state, st::Stage::Dynamics);  // articulated-body inertias
  m.matter.calcAccelerationIgnoringConstraints(m.state, mobility, body, udot, a);
  double worst = 0;
  for (int i = 0; i < m.nu; ++i) worst = std::max(worst, std::abs(udot[i] - dx[m.nq + i]));
  return worst;
}

double Plant::inverse_dynamics_discrepancy() const {
  Impl& m = *impl_;
  Eigen::VectorXd dx(m.nx);
  m.rhs_eval(m.t, m.x, dx);
  Eigen::VectorXd udot(m.nu), mine(m.nu);
  for (int i = 0; i < m.nu; ++i) udot[i] = std::sin(1.0 + 3.7 * i);  // any accelerations
  m.inverse_dynamics(&udot, mine);
  mine -= m.tau;
  st::Vector mobility, known(m.nu), residual;
  st::Vector_<st::SpatialVec> body;
  simbody_forces(m, mobility, body);
  for (int i = 0; i < m.nu; ++i) known[i] = udot[i];
  m.system.realize(m.state, st::Stage::Velocity);
  m.matter.calcResidualForceIgnoringConstraints(m.state, mobility, body, known, residual);
  double worst = 0;
  for (int i = 0; i < m.nu; ++i) worst = std::max(worst, std::abs(residual[i] - mine[i]));
  return worst;
}

namespace {
void simbody_forces(const Plant::Impl& m, st::Vector& mobility, st::Vector_<st::SpatialVec>& body) {
  mobility.resize(m.nu);
  for (int i = 0; i < m.nu; ++i) mobility[i] = m.tau[i];
  body.resize(m.matter.getNumBodies());
  body = st::SpatialVec(st::Vec3(0), st::Vec3(0));
  const Eigen::Vector3d& origin = m.kin[0].p;
  for (std::size_t l = 0; l < m.bodies.size(); ++l) {
    const auto& k = m.kin[l];
    const Eigen::Vector3d f = k.ext.tail<3>();
    const Eigen::Vector3d n = k.ext.head<3>() - (k.p - origin).cross(f);
    body[m.mobod_index[l]] = st::SpatialVec(S(n), S(f));
  }
}
}  // namespace

}  // namespace felis::sim
