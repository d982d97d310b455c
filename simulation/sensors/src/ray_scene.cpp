// The only file that includes Embree.
#include "felis/sim/ray_scene.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace felis::sim {

namespace {

constexpr unsigned kInvalid = RTC_INVALID_GEOMETRY_ID;

const char* error_name(RTCError e) {
  switch (e) {
    case RTC_ERROR_NONE: return "none";
    case RTC_ERROR_UNKNOWN: return "unknown";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "?";
}

bool same_box(const Box& a, const Box& b) {
  return a.size == b.size && a.pose.matrix() == b.pose.matrix();
}

bool same_rungs(const std::vector<Rung>& a, const std::vector<Rung>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].center != b[i].center || a[i].axis != b[i].axis || a[i].length != b[i].length ||
        a[i].radius != b[i].radius) {
      return false;
    }
  }
  return true;
}

bool same_ground(const Ground& a, const Ground& b) {
  if (a.kind != b.kind) return false;
  if (a.kind == Ground::Kind::kPlane) return a.slope == b.slope;
  const HeightField &f = a.field, &g = b.field;
  return f.x_min == g.x_min && f.y_min == g.y_min && f.resolution == g.resolution && f.nx == g.nx &&
         f.ny == g.ny && f.z == g.z;
}

}  // namespace

struct RayScene::Impl {
  Options options;
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  bool built = false;

  Ground ground;
  unsigned ground_id = kInvalid;
  struct BoxSlot {
    unsigned id = kInvalid;
    Box box;
    bool enabled = false;
  };
  std::vector<BoxSlot> boxes;
  std::vector<Rung> rungs;
  unsigned rungs_id = kInvalid;
  std::vector<std::int32_t> object_of_geometry;  // by Embree geometry id
  std::vector<std::size_t> triangles_of_geometry;
  Stats stats;

  explicit Impl(Options o) : options(o) {
    // One build thread: the sensor models run beside the plant on a core budget; the ray casts
    // run on the caller's threads anyway.
    device = rtcNewDevice("threads=1,set_affinity=0,verbose=0");
    if (device == nullptr) {
      throw std::runtime_error(std::string("RayScene: Embree device creation failed: ") +
                               error_name(rtcGetDeviceError(nullptr)));
    }
    scene = rtcNewScene(device);
    // Two-level (dynamic) scene: a box appearing, moving or vanishing rebuilds that box's BVH and
    // the top level only (~0.05 ms), never the ground's. Measured alternatives that trace no
    // faster: a static single-level BVH, the ground as quads in an instanced static scene.
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_DYNAMIC);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_LOW);
    check("rtcNewScene");
  }

  ~Impl() {
    if (scene != nullptr) rtcReleaseScene(scene);
    if (device != nullptr) rtcReleaseDevice(device);
  }

  void check(const char* what) const {
    const RTCError e = rtcGetDeviceError(device);
    if (e != RTC_ERROR_NONE) throw std::runtime_error(std::string("RayScene: ") + what + ": Embree error: " + error_name(e));
  }

  unsigned attach(const TriangleMesh& m, RTCBuildQuality quality, std::int32_t object) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), m.vertices.size()));
    auto* ix = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(unsigned), m.triangles.size()));
    check("rtcSetNewGeometryBuffer");
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
      v[3 * i] = m.vertices[i].x();
      v[3 * i + 1] = m.vertices[i].y();
      v[3 * i + 2] = m.vertices[i].z();
    }
    for (std::size_t i = 0; i < m.triangles.size(); ++i) {
      for (int k = 0; k < 3; ++k) ix[3 * i + k] = static_cast<unsigned>(m.triangles[i][k]);
    }
    rtcSetGeometryBuildQuality(g, quality);
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    check("rtcAttachGeometry");
    if (object_of_geometry.size() <= id) {
      object_of_geometry.resize(id + 1, std::numeric_limits<std::int32_t>::min());
      triangles_of_geometry.resize(id + 1, 0);
    }
    object_of_geometry[id] = object;
    triangles_of_geometry[id] = m.triangles.size();
    ++stats.geometry_builds;
    return id;
  }

  void detach(unsigned& id) {
    if (id == kInvalid) return;
    rtcDetachGeometry(scene, id);
    object_of_geometry[id] = std::numeric_limits<std::int32_t>::min();
    triangles_of_geometry[id] = 0;
    id = kInvalid;
  }

  // Moves a box geometry's 8 corners (the topology of a box never changes).
  void move_box(unsigned id, const Box& b) {
    TriangleMesh m;
    append_box_mesh(b, 0, m);
    RTCGeometry g = rtcGetGeometry(scene, id);
    auto* v = static_cast<float*>(rtcGetGeometryBufferData(g, RTC_BUFFER_TYPE_VERTEX, 0));
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
      v[3 * i] = m.vertices[i].x();
      v[3 * i + 1] = m.vertices[i].y();
      v[3 * i + 2] = m.vertices[i].z();
    }
    rtcUpdateGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0);
    rtcCommitGeometry(g);
    check("move box");
    ++stats.geometry_builds;
  }

  void set_enabled(unsigned id, bool on) {
    RTCGeometry g = rtcGetGeometry(scene, id);
    if (on) rtcEnableGeometry(g);
    else rtcDisableGeometry(g);
  }

  TriangleMesh ground_mesh(const Ground& g) const {
    TriangleMesh m;
    if (g.kind == Ground::Kind::kPlane) {
      append_ground_mesh(g, {0.0, 0.0}, options.plane_extent, m, -1);
    } else {
      const HeightField& f = g.field;
      const Eigen::Vector2d center(0.5 * (f.x_min + f.x_max()), 0.5 * (f.y_min + f.y_max()));
      const double half = 0.5 * std::max(f.x_max() - f.x_min, f.y_max() - f.y_min);
      append_ground_mesh(g, center, half + options.field_margin, m, -1);
    }
    return m;
  }

  bool update(const World& world, double t) {
    ++stats.updates;
    bool changed = false;
    if (!built || !same_ground(ground, world.ground)) {
      validate(world);
      detach(ground_id);
      ground = world.ground;
      ground_id = attach(ground_mesh(ground), RTC_BUILD_QUALITY_HIGH, -1);
      changed = true;
    }
    // Boxes, slot i = World::boxes[i].
    while (boxes.size() > world.boxes.size()) {
      detach(boxes.back().id);
      boxes.pop_back();
      changed = true;
    }
    for (std::size_t i = 0; i < world.boxes.size(); ++i) {
      const Box& b = world.boxes[i];
      const bool present = b.is_present(t);
      if (i >= boxes.size()) {
        if (!(b.size.array() > 0).all() || !b.pose.matrix().allFinite()) validate(world);
        TriangleMesh m;
        append_box_mesh(b, static_cast<std::int32_t>(i), m);
        BoxSlot slot;
        slot.id = attach(m, RTC_BUILD_QUALITY_MEDIUM, static_cast<std::int32_t>(i));
        slot.box = b;
        slot.enabled = true;
        boxes.push_back(slot);
        if (!present) {
          set_enabled(slot.id, false);
          boxes.back().enabled = false;
        }
        changed = true;
        continue;
      }
      BoxSlot& slot = boxes[i];
      if (!same_box(slot.box, b)) {
        if (!(b.size.array() > 0).all() || !b.pose.matrix().allFinite()) validate(world);
        move_box(slot.id, b);
        slot.box = b;
        changed = true;
      }
      if (present != slot.enabled) {
        set_enabled(slot.id, present);
        slot.enabled = present;
        changed = true;
      }
    }
    if (!built || !same_rungs(rungs, world.rungs)) {
      detach(rungs_id);
      rungs = world.rungs;
      if (!rungs.empty()) {
        TriangleMesh m;
        for (std::size_t k = 0; k < rungs.size(); ++k) {
          append_rung_mesh(rungs[k], -2 - static_cast<std::int32_t>(k), m, options.rung_sides);
        }
        rungs_id = attach(m, RTC_BUILD_QUALITY_MEDIUM, -2);
        rung_base_triangle_sides = options.rung_sides;
      }
      changed = true;
    }
    built = true;
    if (changed) {
      rtcCommitScene(scene);
      check("rtcCommitScene");
      ++stats.commits;
    }
    return changed;
  }

  int rung_base_triangle_sides = 12;

  // Object tag of a hit: the rung geometry holds all rungs, 4 * sides triangles each.
  std::int32_t object_of(unsigned geom, unsigned prim) const {
    if (geom == rungs_id) return -2 - static_cast<std::int32_t>(prim / (4u * rung_base_triangle_sides));
    return object_of_geometry[geom];
  }
};

RayScene::RayScene() : RayScene(Options{}) {}
RayScene::RayScene(Options options) : impl_(std::make_unique<Impl>(options)) {}
RayScene::~RayScene() = default;
RayScene::RayScene(RayScene&&) noexcept = default;
RayScene& RayScene::operator=(RayScene&&) noexcept = default;

bool RayScene::update(const World& world, double t) { return impl_->update(world, t); }

const RayScene::Options& RayScene::options() const { return impl_->options; }

RayScene::Stats RayScene::stats() const {
  Stats s = impl_->stats;
  s.triangles = 0;
  for (std::size_t n : impl_->triangles_of_geometry) s.triangles += n;
  return s;
}

std::optional<RayScene::Hit> RayScene::cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                            double tnear, double tfar) const {
  if (!impl_->built) throw std::logic_error("RayScene::cast: update() was never called");
  const double len = direction.norm();
  if (!(len > 0)) throw std::invalid_argument("RayScene::cast: zero direction");
  const Eigen::Vector3d d = direction / len;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(origin.x());
  rh.ray.org_y = static_cast<float>(origin.y());
  rh.ray.org_z = static_cast<float>(origin.z());
  rh.ray.dir_x = static_cast<float>(d.x());
  rh.ray.dir_y = static_cast<float>(d.y());
  rh.ray.dir_z = static_cast<float>(d.z());
  rh.ray.tnear = static_cast<float>(tnear);
  rh.ray.tfar = static_cast<float>(tfar);
  rh.ray.time = 0;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = kInvalid;
  rh.hit.instID[0] = kInvalid;
  rtcIntersect1(impl_->scene, &ctx, &rh);
  if (rh.hit.geomID == kInvalid) return std::nullopt;
  Hit h;
  h.distance = rh.ray.tfar;
  const Eigen::Vector3d ng(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  h.cos_incidence = std::abs(ng.normalized().dot(d));
  h.object = impl_->object_of(rh.hit.geomID, rh.hit.primID);
  h.point = origin + h.distance * d;
  return h;
}

// Packets of 16 coherent rays; `origin` (one for all) or per-ray origins (ox, oy, oz). Embree
// writes only tfar and the hit record, so the rest of the packet is set once.
void RayScene::cast_packets(const Eigen::Vector3f* origin, const float* ox, const float* oy, const float* oz,
                            const float* dx, const float* dy, const float* dz, std::size_t n, float tnear, float tfar,
                            float* distance, float* cos_incidence, std::int32_t* object) const {
  const RTCScene scene = impl_->scene;
  const Impl& impl = *impl_;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  constexpr float kInf = std::numeric_limits<float>::infinity();
  for (int k = 0; k < 16; ++k) {
    rh.ray.org_x[k] = origin != nullptr ? origin->x() : 0.0f;
    rh.ray.org_y[k] = origin != nullptr ? origin->y() : 0.0f;
    rh.ray.org_z[k] = origin != nullptr ? origin->z() : 0.0f;
    rh.ray.tnear[k] = tnear;
    rh.ray.time[k] = 0;
    rh.ray.mask[k] = 0xFFFFFFFFu;
    rh.ray.id[k] = static_cast<unsigned>(k);
    rh.ray.flags[k] = 0;
    rh.ray.dir_x[k] = 1.0f;
    rh.ray.dir_y[k] = 0.0f;
    rh.ray.dir_z[k] = 0.0f;
  }
  for (std::size_t base = 0; base < n; base += 16) {
    const std::size_t m = std::min<std::size_t>(16, n - base);
    if (origin == nullptr) {
      std::copy(ox + base, ox + base + m, rh.ray.org_x);
      std::copy(oy + base, oy + base + m, rh.ray.org_y);
      std::copy(oz + base, oz + base + m, rh.ray.org_z);
    }
    std::copy(dx + base, dx + base + m, rh.ray.dir_x);
    std::copy(dy + base, dy + base + m, rh.ray.dir_y);
    std::copy(dz + base, dz + base + m, rh.ray.dir_z);
    for (std::size_t k = 0; k < 16; ++k) {
      valid[k] = k < m ? -1 : 0;
      rh.ray.tfar[k] = tfar;
      rh.hit.geomID[k] = kInvalid;
      rh.hit.instID[0][k] = kInvalid;
    }
    rtcIntersect16(valid, scene, &ctx, &rh);
    for (std::size_t k = 0; k < m; ++k) {
      const bool hit = rh.hit.geomID[k] != kInvalid;
      distance[base + k] = hit ? rh.ray.tfar[k] : kInf;
    }
    if (cos_incidence != nullptr) {
      for (std::size_t k = 0; k < m; ++k) {
        const float nx = rh.hit.Ng_x[k], ny = rh.hit.Ng_y[k], nz = rh.hit.Ng_z[k];
        const float dot = nx * rh.ray.dir_x[k] + ny * rh.ray.dir_y[k] + nz * rh.ray.dir_z[k];
        const float len2 = nx * nx + ny * ny + nz * nz;
        cos_incidence[base + k] = rh.hit.geomID[k] != kInvalid && len2 > 0 ? std::abs(dot) / std::sqrt(len2) : 0.0f;
      }
    }
    if (object != nullptr) {
      for (std::size_t k = 0; k < m; ++k) {
        object[base + k] = rh.hit.geomID[k] != kInvalid ? impl.object_of(rh.hit.geomID[k], rh.hit.primID[k])
                                                        : std::numeric_limits<std::int32_t>::min();
      }
    }
  }
}

void RayScene::cast_fan(const Eigen::Vector3f& origin, const float* dx, const float* dy, const float* dz,
                        std::size_t n, float tnear, float tfar, float* distance, float* cos_incidence,
                        std::int32_t* object) const {
  if (!impl_->built) throw std::logic_error("RayScene::cast_fan: update() was never called");
  cast_packets(&origin, nullptr, nullptr, nullptr, dx, dy, dz, n, tnear, tfar, distance,
            cos_incidence, object);
}

void RayScene::cast_rays(const float* ox, const float* oy, const float* oz, const float* dx, const float* dy,
                         const float* dz, std::size_t n, float tnear, float tfar, float* distance, float* cos_incidence,
                         std::int32_t* object) const {
  if (!impl_->built) throw std::logic_error("RayScene::cast_rays: update() was never called");
  cast_packets(nullptr, ox, oy, oz, dx, dy, dz, n, tnear, tfar, distance, cos_incidence, object);
}

}  // namespace felis::sim
