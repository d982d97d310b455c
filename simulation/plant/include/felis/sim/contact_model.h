// Compliant contact of the robot's spheres (feet, hooks, claw tips, bumpers) against the world:
// geometry queries and the force law. Pure, Simbody-free, C++17.
//
// Geometry: a sphere against the ground (plane with slope, or height field: the tangent plane at
// the foot, refined once at the contact point), boxes present at time t (exact closest point on
// the oriented box) and rungs (exact closest point on the finite cylinder).
//
// Force law, per contact with penetration d > 0 and penetration rate d':
//   normal      Hunt-Crossley fn = k d^e (1 + 1.5 c d'), never pulling (fn >= 0)
//   tangential  a stiction spring: each sphere carries a tangential deflection z (a state the
//               integrator advances with dz/dt = v_t while sticking) and feels ft = -kt z - ct v_t,
//               capped at mu(v) fn with mu sliding from mu_static to mu_dynamic over the Stribeck
//               velocity. At the cap z stops growing (sliding); z relaxes to 0 out of contact.
// With the spring, a standing robot does not creep: a regularised Coulomb law (ft ~ v / v_eps)
// would slide it down a slope at a speed proportional to v_eps, and making v_eps small makes
// the equations stiff. All of it is continuous in the state, so fixed-step and error-controlled
// integrators integrate the same model.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "felis/robot/robot_description.h"
#include "felis/sim/world.h"

namespace felis::sim {

// Which geometry a contact is with.
struct GeometryId {
  enum class Kind : std::uint8_t { kGround, kBox, kRung };
  Kind kind = Kind::kGround;
  int index = -1;  // into World::boxes / World::rungs; -1 for the ground
};

struct ContactHit {
  GeometryId geometry;
  double depth = 0;                                 // m, penetration, > 0 when touching
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, from the geometry toward the sphere
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // m, world: the sphere's deepest point
};

// Sphere (centre c, radius r) against one shape; true and `hit` filled when they overlap.
bool sphere_on_plane(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& plane_point,
                     const Eigen::Vector3d& plane_normal, ContactHit& hit);
bool sphere_on_height_field(const HeightField& field, const Eigen::Vector3d& c, double r,
                            ContactHit& hit);
bool sphere_on_box(const Eigen::Isometry3d& box_pose_inverse, const Eigen::Matrix3d& box_rotation,
                   const Eigen::Vector3d& half_size, const Eigen::Vector3d& c, double r,
                   ContactHit& hit);
bool sphere_on_rung(const Rung& rung, const Eigen::Vector3d& c, double r, ContactHit& hit);

// Bilinear height and its gradient, clamped at the borders like HeightField::height (world.h).
// Evaluated here so that the plant does not depend on the world library's implementation.
double height_field_height(const HeightField& field, double x, double y,
                           Eigen::Vector2d* gradient = nullptr);

// The world's static and timed geometry, prepared once for fast sphere queries.
class ContactScene {
 public:
  explicit ContactScene(const World& world);

  // Fills `hits` (cleared first) with every geometry the sphere overlaps at time t, ground first.
  // Does not allocate once `hits` has capacity for all (reserve world.boxes + rungs + 1).
  void query(const Eigen::Vector3d& c, double r, double t, std::vector<ContactHit>& hits) const;
  // The ground alone (for placing the robot): signed distance of a sphere surface from the ground
  // (> 0: above), and the ground normal there.
  double ground_clearance(const Eigen::Vector3d& c, double r, Eigen::Vector3d* normal = nullptr) const;

  // Box `index` of the world (precondition: in range) at `pose` (world) from now on.
  void move_box(std::size_t index, const Eigen::Isometry3d& pose);

  double mu_static() const { return mu_static_; }
  double mu_dynamic() const { return mu_dynamic_; }
  std::size_t max_hits() const { return 1 + boxes_.size() + rungs_.size(); }

 private:
  struct PreparedBox {
    Eigen::Isometry3d inverse = Eigen::Isometry3d::Identity();
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    Eigen::Vector3d half_size = Eigen::Vector3d::Zero();
    Eigen::Vector3d center = Eigen::Vector3d::Zero();
    double bounding_radius = 0;
    double appears_at = -1e300;
  };
  bool plane_ = true;
  Eigen::Vector3d plane_normal_ = Eigen::Vector3d::UnitZ();
  HeightField field_;
  std::vector<PreparedBox> boxes_;
  std::vector<Rung> rungs_;
  double mu_static_ = 0.9, mu_dynamic_ = 0.7;
};

// The contact force law's parameters: the robot's material plus the friction model's.
struct ContactLaw {
  double stiffness = 4e5;               // k, N/m^e
  double exponent = 1.5;                // e
  double dissipation = 1.0;             // c, s/m
  double tangential_stiffness = 2e4;    // kt, N/m
  double tangential_damping = 40;       // ct, N s/m
  double stribeck_velocity = 0.01;      // m/s, mu goes from mu_static to mu_dynamic over it
  double relaxation_time = 5e-3;        // s, z's decay out of contact and back to the cap
};
ContactLaw make_contact_law(const robot::ContactMaterial& material);

struct ContactForce {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // N, world, on the sphere at hit.point
  double normal = 0;                                // N, fn
  bool sliding = false;                             // the tangential force is at its cap
};

// The force of one contact, given the velocity of the sphere's material point at hit.point
// (world) and the sphere's tangential deflection z; `z_rate` receives dz/dt. Pass
// `with_spring` false for secondary contacts of a sphere (damping-only friction, z untouched).
ContactForce contact_force(const ContactLaw& law, double mu_static, double mu_dynamic,
                           const ContactHit& hit, const Eigen::Vector3d& point_velocity,
                           const Eigen::Vector3d& z, bool with_spring, Eigen::Vector3d* z_rate);

// dz/dt of a sphere out of contact: relaxes z to 0.
inline Eigen::Vector3d free_deflection_rate(const ContactLaw& law, const Eigen::Vector3d& z) {
  return -z / law.relaxation_time;
}

}  // namespace felis::sim
