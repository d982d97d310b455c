#include "felis/sim/contact_model.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

namespace felis::sim {

double height_field_height(const HeightField& f, double x, double y, Eigen::Vector2d* gradient) {
  if (gradient != nullptr) gradient->setZero();
  if (f.nx < 2 || f.ny < 2) return f.z.empty() ? 0.0 : f.z[0];
  const double gx = (x - f.x_min) / f.resolution;
  const double gy = (y - f.y_min) / f.resolution;
  const double cx = std::clamp(gx, 0.0, static_cast<double>(f.nx - 1));
  const double cy = std::clamp(gy, 0.0, static_cast<double>(f.ny - 1));
  const int ix = std::min(static_cast<int>(cx), f.nx - 2);
  const int iy = std::min(static_cast<int>(cy), f.ny - 2);
  const double fx = cx - ix, fy = cy - iy;
  const double* row0 = &f.z[static_cast<std::size_t>(iy) * f.nx + ix];
  const double* row1 = row0 + f.nx;
  const double z00 = row0[0], z10 = row0[1], z01 = row1[0], z11 = row1[1];
  if (gradient != nullptr) {
    // Zero slope across a clamped border: the terrain is continued flat there.
    if (gx >= 0 && gx <= f.nx - 1) {
      (*gradient)[0] = ((1 - fy) * (z10 - z00) + fy * (z11 - z01)) / f.resolution;
    }
    if (gy >= 0 && gy <= f.ny - 1) {
      (*gradient)[1] = ((1 - fx) * (z01 - z00) + fx * (z11 - z10)) / f.resolution;
    }
  }
  return (1 - fy) * ((1 - fx) * z00 + fx * z10) + fy * ((1 - fx) * z01 + fx * z11);
}

bool sphere_on_plane(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& p0,
                     const Eigen::Vector3d& n, ContactHit& hit) {
  const double d = (c - p0).dot(n);
  if (d >= r) return false;
  hit.depth = r - d;
  hit.normal = n;
  hit.point = c - r * n;
  return true;
}

bool sphere_on_height_field(const HeightField& f, const Eigen::Vector3d& c, double r,
                            ContactHit& hit) {
  // Tangent plane under the centre, then once more under the contact point it predicts.
  Eigen::Vector2d g;
  double h = height_field_height(f, c.x(), c.y(), &g);
  if (c.z() - h > r * 1.5 + 0.05) return false;  // far above: no need for the refinement
  Eigen::Vector3d n = Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
  const Eigen::Vector3d foot = c - r * n;
  h = height_field_height(f, foot.x(), foot.y(), &g);
  n = Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
  return sphere_on_plane(c, r, Eigen::Vector3d(foot.x(), foot.y(), h), n, hit);
}

namespace {

// A box that appears rises out of the ground over this time (its contact only: the sensors see
// it whole at once), so that one appearing under a foot lifts the foot rather than throwing the
// robot with the force of a sudden 4 cm penetration.
constexpr double kAppearRiseTime = 0.25;  // s

// `local`: the sphere's centre `c` in the box's frame.
bool sphere_on_box_local(const Eigen::Vector3d& local, const Eigen::Matrix3d& rot, const Eigen::Vector3d& half,
                         const Eigen::Vector3d& c, double r, ContactHit& hit) {
  const Eigen::Vector3d q = local.cwiseMax(-half).cwiseMin(half);
  const Eigen::Vector3d diff = local - q;
  const double dist2 = diff.squaredNorm();
  Eigen::Vector3d n_local;
  if (dist2 > 0) {
    if (dist2 >= r * r) return false;
    const double dist = std::sqrt(dist2);
    n_local = diff / dist;
    hit.depth = r - dist;
  } else {  // centre inside: push out through the nearest face
    const Eigen::Vector3d to_face = half - local.cwiseAbs();
    int axis = 0;
    to_face.minCoeff(&axis);
    n_local = Eigen::Vector3d::Zero();
    n_local[axis] = local[axis] >= 0 ? 1.0 : -1.0;
    hit.depth = r + to_face[axis];
  }
  hit.normal = rot * n_local;
  hit.point = c - r * hit.normal;
  return true;
}

}  // namespace

bool sphere_on_box(const Eigen::Isometry3d& inv, const Eigen::Matrix3d& rot, const Eigen::Vector3d& half,
                   const Eigen::Vector3d& c, double r, ContactHit& hit) {
  return sphere_on_box_local(inv * c, rot, half, c, r, hit);
}

bool sphere_on_rung(const Rung& rung, const Eigen::Vector3d& c, double r, ContactHit& hit) {
  const Eigen::Vector3d w = c - rung.center;
  const double s = w.dot(rung.axis);
  const Eigen::Vector3d radial = w - s * rung.axis;
  const double rho = radial.norm();
  const double half = rung.length / 2;
  Eigen::Vector3d n;
  double dist = 0;
  if (std::abs(s) <= half) {  // beside the lateral surface
    if (rho > 1e-12) {
      n = radial / rho;
    } else {  // centre on the axis: any direction across it (up where possible)
      const Eigen::Vector3d up = Eigen::Vector3d::UnitZ() - rung.axis.z() * rung.axis;
      n = up.norm() > 1e-6 ? up.normalized() : rung.axis.unitOrthogonal();
    }
    dist = rho - rung.radius;
  } else if (rho <= rung.radius) {  // beyond an end face
    n = (s > 0 ? 1.0 : -1.0) * rung.axis;
    dist = std::abs(s) - half;
  } else {  // nearest to an end rim
    const Eigen::Vector3d rim =
        rung.center + (s > 0 ? half : -half) * rung.axis + rung.radius * radial / rho;
    const Eigen::Vector3d d = c - rim;
    dist = d.norm();
    if (dist < 1e-12) return false;
    n = d / dist;
  }
  if (dist >= r) return false;
  hit.depth = r - dist;
  hit.normal = n;
  hit.point = c - r * n;
  return true;
}

ContactScene::ContactScene(const World& world)
    : mu_static_(world.ground.mu_static), mu_dynamic_(world.ground.mu_dynamic) {
  if (!(mu_static_ >= 0 && mu_dynamic_ >= 0)) {
    throw std::invalid_argument("ContactScene: friction coefficients must be >= 0");
  }
  if (world.ground.kind == Ground::Kind::kPlane) {
    plane_ = true;
    plane_normal_ = Eigen::Vector3d(-std::sin(world.ground.slope), 0, std::cos(world.ground.slope));
  } else {
    plane_ = false;
    field_ = world.ground.field;
    if (field_.nx < 2 || field_.ny < 2 || !(field_.resolution > 0) ||
        field_.z.size() != static_cast<std::size_t>(field_.nx) * field_.ny) {
      throw std::invalid_argument(
          "ContactScene: height field needs nx, ny >= 2, resolution > 0 and nx * ny samples (got " +
          std::to_string(field_.nx) + " x " + std::to_string(field_.ny) + ", " +
          std::to_string(field_.z.size()) + " samples)");
    }
  }
  for (const Box& b : world.boxes) {
    PreparedBox p;
    p.half_size = b.size / 2;
    p.bounding_radius = p.half_size.norm();
    if (b.appears_at) p.appears_at = *b.appears_at;
    boxes_.push_back(p);
    move_box(boxes_.size() - 1, b.pose);
  }
  rungs_ = world.rungs;
}

void ContactScene::move_box(std::size_t index, const Eigen::Isometry3d& pose) {
  assert(index < boxes_.size());
  PreparedBox& p = boxes_[index];
  p.inverse = pose.inverse();
  p.rotation = pose.linear();
  p.center = pose.translation();
}

void ContactScene::query(const Eigen::Vector3d& c, double r, double t,
                         std::vector<ContactHit>& hits) const {
  hits.clear();
  ContactHit h;
  const bool ground = plane_ ? sphere_on_plane(c, r, Eigen::Vector3d::Zero(), plane_normal_, h)
                             : sphere_on_height_field(field_, c, r, h);
  if (ground) {
    h.geometry = {GeometryId::Kind::kGround, -1};
    hits.push_back(h);
  }
  for (std::size_t i = 0; i < boxes_.size(); ++i) {
    const PreparedBox& b = boxes_[i];
    if (t < b.appears_at) continue;
    if ((c - b.center).squaredNorm() > (b.bounding_radius + r) * (b.bounding_radius + r)) continue;
    Eigen::Vector3d local = b.inverse * c;
    Eigen::Vector3d half = b.half_size;
    if (t < b.appears_at + kAppearRiseTime) {
      // Rising: its bottom stays, its top grows from the bottom.
      const double s = (t - b.appears_at) / kAppearRiseTime;
      local.z() += half.z() * (1 - s);
      half.z() *= s;
    }
    if (sphere_on_box_local(local, b.rotation, half, c, r, h)) {
      h.geometry = {GeometryId::Kind::kBox, static_cast<int>(i)};
      hits.push_back(h);
    }
  }
  for (std::size_t i = 0; i < rungs_.size(); ++i) {
    const Rung& g = rungs_[i];
    const double reach = g.length / 2 + g.radius + r;
    if ((c - g.center).squaredNorm() > reach * reach) continue;
    if (sphere_on_rung(g, c, r, h)) {
      h.geometry = {GeometryId::Kind::kRung, static_cast<int>(i)};
      hits.push_back(h);
    }
  }
}

double ContactScene::ground_clearance(const Eigen::Vector3d& c, double r,
                                      Eigen::Vector3d* normal) const {
  if (plane_) {
    if (normal != nullptr) *normal = plane_normal_;
    return c.dot(plane_normal_) - r;
  }
  Eigen::Vector2d g;
  const double h = height_field_height(field_, c.x(), c.y(), &g);
  const Eigen::Vector3d n = Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
  if (normal != nullptr) *normal = n;
  return (c.z() - h) * n.z() - r;
}

ContactLaw make_contact_law(const robot::ContactMaterial& m) {
  ContactLaw law;
  law.stiffness = m.stiffness;
  law.exponent = m.exponent;
  law.dissipation = m.dissipation;
  law.tangential_stiffness = m.tangential_stiffness;
  law.tangential_damping = m.tangential_damping;
  return law;
}

ContactForce contact_force(const ContactLaw& law, double mu_static, double mu_dynamic,
                           const ContactHit& hit, const Eigen::Vector3d& v,
                           const Eigen::Vector3d& z, bool with_spring, Eigen::Vector3d* z_rate) {
  ContactForce out;
  const Eigen::Vector3d& n = hit.normal;
  const double d = hit.depth;
  const double vn = v.dot(n);
  const double spring = law.exponent == 1.5 ? law.stiffness * d * std::sqrt(d)
                                            : law.stiffness * std::pow(d, law.exponent);
  const double fn = std::max(0.0, spring * (1 - 1.5 * law.dissipation * vn));  // d' = -vn
  out.normal = fn;

  const Eigen::Vector3d vt = v - vn * n;
  const double speed = vt.norm();
  const double mu = mu_dynamic + (mu_static - mu_dynamic) * std::exp(-speed / law.stribeck_velocity);
  const double cap = mu * fn;
  Eigen::Vector3d ft = -law.tangential_damping * vt;
  Eigen::Vector3d zt = Eigen::Vector3d::Zero();
  if (with_spring) {
    zt = z - z.dot(n) * n;
    ft -= law.tangential_stiffness * zt;
  }
  const double ft_norm = ft.norm();
  if (ft_norm > cap) {
    ft *= ft_norm > 0 ? cap / ft_norm : 0.0;
    out.sliding = true;
  }
  out.force = fn * n + ft;

  if (with_spring && z_rate != nullptr) {
    Eigen::Vector3d rate = vt - z.dot(n) * n / law.relaxation_time;
    const double zmax = cap / law.tangential_stiffness;
    const double m = zt.norm();
    if (m > 0 && m >= zmax) {
      const double along = zt.dot(vt);
      if (along > 0) rate -= along / (m * m) * zt;              // at the cap: slide, do not stretch
      if (m > zmax) rate -= (m - zmax) / law.relaxation_time / m * zt;  // cap shrank: give way
    }
    *z_rate = rate;
  }
  return out;
}

}  // namespace felis::sim
