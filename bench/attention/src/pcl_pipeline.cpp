#include "pcl_pipeline.h"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <cstdint>
#include <stdexcept>
#include <utility>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <pcl/features/integral_image_normal.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/region_growing.h>

namespace felis::bench {
namespace {

using attention::Label;
using F = ipc::PointCloudFrame;

double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

double wall_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Stopwatch {
  double cpu = thread_cpu_ms(), wall = wall_ms();
  void lap(double& cpu_out, double& wall_out) {
    const double c = thread_cpu_ms(), w = wall_ms();
    cpu_out = c - cpu;
    wall_out = w - wall;
    cpu = c;
    wall = w;
  }
};

int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

void unite(std::vector<int>& parent, int a, int b) {
  a = find_root(parent, a);
  b = find_root(parent, b);
  if (a != b) parent[std::max(a, b)] = std::min(a, b);
}

bool finite(const pcl::PointXYZ& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

Eigen::Vector3f vec(const pcl::PointXYZ& p) { return {p.x, p.y, p.z}; }

struct RegionInfo {
  Eigen::Vector3f normal_sum = Eigen::Vector3f::Zero();
  int points = 0;
  float slope = 0;
  float min_height = std::numeric_limits<float>::infinity();
  float max_height = -std::numeric_limits<float>::infinity();
  Label label = Label::kUnspecified;
  bool wall_foot = false;  // on the group's root: the group touches a wall
  // On the group's root: the object's top and boxes (points above ground level / all points).
  float top = -std::numeric_limits<float>::infinity();
  Eigen::Vector3f high_lo, high_hi, all_lo, all_hi;
};

}  // namespace

struct PclPipeline::Impl {
  explicit Impl(const PclPipelineParams& params) : p(params) {
    p.rules.validate();
    // base_link <- optical (x right, y down, z along the ray) of each sensor: the head pitched
    // down by `pitch` about y, the sensor yawed about z (as synthetic::render_tof mounts them).
    Eigen::Matrix3f body_from_optical;
    body_from_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    const Eigen::Matrix3f pitch = Eigen::AngleAxisf(p.pitch, Eigen::Vector3f::UnitY()).toRotationMatrix();
    for (std::size_t s = 0; s < F::kSensors; ++s) {
      rot[s] = pitch * Eigen::AngleAxisf(p.yaws[s], Eigen::Vector3f::UnitZ()).toRotationMatrix() * body_from_optical;
      optical[s].reset(new pcl::PointCloud<pcl::PointXYZ>(F::kSensorWidth, F::kSensorHeight));
      optical[s]->is_dense = false;
      auto& ne = integral[s];
      ne.setNormalEstimationMethod(pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal>::COVARIANCE_MATRIX);
      ne.setMaxDepthChangeFactor(p.max_depth_change_factor);
      ne.setNormalSmoothingSize(p.smoothing_size);
      ne.setBorderPolicy(pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal>::BORDER_POLICY_MIRROR);
      ne.setViewPoint(0.0f, 0.0f, 0.0f);  // the sensor, in its optical frame
    }
    cloud.reset(new pcl::PointCloud<pcl::PointXYZ>(F::kSensorWidth, F::kSensors * F::kSensorHeight));
    cloud->is_dense = false;
    normals.reset(new pcl::PointCloud<pcl::Normal>(F::kSensorWidth, F::kSensors * F::kSensorHeight));
    omp.setNumberOfThreads(static_cast<unsigned>(p.threads));
    omp.setKSearch(p.normal_neighbours);
    omp.setViewPoint(p.rules.viewpoint.x(), p.rules.viewpoint.y(), p.rules.viewpoint.z());
    indices.reset(new pcl::Indices);
    rg.setMinClusterSize(static_cast<pcl::uindex_t>(p.min_cluster));
    rg.setMaxClusterSize(std::numeric_limits<int>::max());
    rg.setNumberOfNeighbours(static_cast<unsigned>(p.neighbours));
    rg.setSmoothModeFlag(p.smooth_mode);
    rg.setSmoothnessThreshold(p.smoothness);
    rg.setCurvatureTestFlag(true);
    rg.setCurvatureThreshold(p.curvature);
    rg.setResidualTestFlag(false);
  }

  void estimate_normals(const F& frame) {
    const std::size_t n = frame.point_count();
    for (std::size_t i = 0; i < n; ++i) {
      const auto& q = frame.points[i];
      (*cloud)[i] = pcl::PointXYZ(q.x, q.y, q.z);
    }
    if (p.normals == PclNormals::kOmp) {
      omp.setInputCloud(cloud);
      omp.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
      omp.compute(*normals);
      return;
    }
    const std::size_t block = std::size_t{F::kSensorWidth} * F::kSensorHeight;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t s = 0; s < F::kSensors; ++s) {
      const Eigen::Matrix3f& r = rot[s];
      auto& oc = *optical[s];
      for (std::size_t i = 0; i < block; ++i) {
        const pcl::PointXYZ& b = (*cloud)[s * block + i];
        if (!finite(b)) {
          oc[i] = pcl::PointXYZ(nan, nan, nan);
          continue;
        }
        const Eigen::Vector3f o = r.transpose() * (vec(b) - p.head);
        oc[i] = pcl::PointXYZ(o.x(), o.y(), o.z());
      }
      // A dropout ends PCL's smoothing window (its depth-change map treats NaN as an edge), and
      // with 2 % dropouts that leaves 3 x 3 windows: fill isolated dropouts from their finite
      // 4-neighbours for the integral images only (their normals are not used).
      for (std::size_t row = 1; row + 1 < F::kSensorHeight; ++row) {
        for (std::size_t col = 1; col + 1 < F::kSensorWidth; ++col) {
          const std::size_t i = row * F::kSensorWidth + col;
          if (finite(oc[i]) || !finite((*cloud)[s * block + i - 1]) || !finite((*cloud)[s * block + i + 1]) ||
              !finite((*cloud)[s * block + i - F::kSensorWidth]) || !finite((*cloud)[s * block + i + F::kSensorWidth])) {
            continue;
          }
          const Eigen::Vector3f m =
              0.25f * (vec(oc[i - 1]) + vec(oc[i + 1]) + vec(oc[i - F::kSensorWidth]) + vec(oc[i + F::kSensorWidth]));
          oc[i] = pcl::PointXYZ(m.x(), m.y(), m.z());
        }
      }
      integral[s].setInputCloud(optical[s]);
      integral[s].compute(optical_normals[s]);
      for (std::size_t i = 0; i < block; ++i) {
        const pcl::Normal& on = optical_normals[s][i];
        pcl::Normal& out = (*normals)[s * block + i];
        const Eigen::Vector3f nb = r * Eigen::Vector3f(on.normal_x, on.normal_y, on.normal_z);
        out.normal_x = nb.x();
        out.normal_y = nb.y();
        out.normal_z = nb.z();
        out.curvature = on.curvature;
      }
    }
  }

  void grow_regions() {
    indices->clear();
    for (std::size_t i = 0; i < cloud->size(); ++i) {
      const pcl::Normal& nm = (*normals)[i];
      if (finite((*cloud)[i]) && std::isfinite(nm.normal_x) && std::isfinite(nm.normal_y) && std::isfinite(nm.normal_z) &&
          std::isfinite(nm.curvature)) {
        indices->push_back(static_cast<pcl::index_t>(i));
      }
    }
    rg.setInputCloud(cloud);
    rg.setInputNormals(normals);
    rg.setIndices(indices);
    rg.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
    rg.extract(clusters);
  }

  float height(const Eigen::Vector3f& x) const { return ground_normal.dot(x) - ground_offset; }

  // The felis rules (Eq. 3.4, attention::classify_surface / classify_object) over the regions.
  PclFrameStats label(std::vector<Label>& labels) {
    const auto& rules = p.rules;
    const std::size_t n = cloud->size();
    const int n_regions = static_cast<int>(clusters.size());
    PclFrameStats stats;
    stats.regions = n_regions;
    labels.assign(n, Label::kUnspecified);
    point_region.assign(n, -1);
    regions.assign(static_cast<std::size_t>(n_regions), RegionInfo{});
    for (int r = 0; r < n_regions; ++r) {
      RegionInfo& info = regions[r];
      for (const auto i : clusters[r].indices) {
        point_region[i] = r;
        const pcl::Normal& nm = (*normals)[i];
        info.normal_sum += Eigen::Vector3f(nm.normal_x, nm.normal_y, nm.normal_z);
      }
      info.points = static_cast<int>(clusters[r].indices.size());
      info.slope = std::acos(std::clamp(info.normal_sum.normalized().dot(rules.up), -1.0f, 1.0f));
    }
    // Ground plane: fitted to the largest walkable region, as felis fits it to its largest
    // walkable surface.
    const float walkable = rules.slope_limit + rules.slope_tolerance;
    int base = -1;
    for (int r = 0; r < n_regions; ++r) {
      if (regions[r].slope <= walkable && (base < 0 || regions[r].points > regions[base].points)) base = r;
    }
    if (base >= 0 && regions[base].points >= 3) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (const auto i : clusters[base].indices) mean += vec((*cloud)[i]).cast<double>();
      mean /= static_cast<double>(regions[base].points);
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (const auto i : clusters[base].indices) {
        const Eigen::Vector3d d = vec((*cloud)[i]).cast<double>() - mean;
        cov += d * d.transpose();
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
      Eigen::Vector3f nrm = eig.eigenvectors().col(0).cast<float>();
      if (nrm.dot(rules.up) < 0) nrm = -nrm;
      ground_normal = nrm;
      ground_offset = nrm.dot(mean.cast<float>());
      has_ground = true;
    } else {
      float lowest = std::numeric_limits<float>::infinity();
      for (std::size_t i = 0; i < n; ++i) {
        if (finite((*cloud)[i])) lowest = std::min(lowest, rules.up.dot(vec((*cloud)[i])));
      }
      ground_normal = rules.up;
      ground_offset = std::isfinite(lowest) ? lowest : 0.0f;
      has_ground = false;
    }
    for (int r = 0; r < n_regions; ++r) {
      RegionInfo& info = regions[r];
      for (const auto i : clusters[r].indices) {
        const float h = height(vec((*cloud)[i]));
        info.min_height = std::min(info.min_height, h);
        info.max_height = std::max(info.max_height, h);
      }
    }
    // Points in no region (in regions below min_cluster, or without a normal) join the region of
    // the nearest region point in the image (breadth-first over image neighbours that are close
    // in space), as felis' nodes without facets take the nearest node's region by hops; their
    // regions' geometry above is from the region points only.
    const float gate2 = p.adjacency_gate * p.adjacency_gate;
    const auto neighbours = [&](std::size_t a, std::size_t b) {
      return (vec((*cloud)[a]) - vec((*cloud)[b])).squaredNorm() <= gate2;
    };
    queue.clear();
    for (std::size_t i = 0; i < n; ++i) {
      if (point_region[i] >= 0) queue.push_back(static_cast<int>(i));
    }
    filled.assign(n, 0);
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const auto i = static_cast<std::size_t>(queue[q]);
      const std::size_t row = (i / F::kSensorWidth) % F::kSensorHeight, col = i % F::kSensorWidth;
      const auto visit = [&](std::size_t j) {
        if (point_region[j] >= 0 || !finite((*cloud)[j]) || !neighbours(i, j)) return;
        point_region[j] = point_region[i];
        filled[j] = 1;
        queue.push_back(static_cast<int>(j));
      };
      if (col > 0) visit(i - 1);
      if (col + 1 < F::kSensorWidth) visit(i + 1);
      if (row > 0) visit(i - F::kSensorWidth);
      if (row + 1 < F::kSensorHeight) visit(i + F::kSensorWidth);
    }
    // Region adjacency from image neighbours (right, down) in each sensor's block that are close
    // in space (a depth jump does not join surfaces).
    adjacency.clear();
    for (std::size_t s = 0; s < F::kSensors; ++s) {
      for (std::size_t row = 0; row < F::kSensorHeight; ++row) {
        for (std::size_t col = 0; col < F::kSensorWidth; ++col) {
          const std::size_t i = (s * F::kSensorHeight + row) * F::kSensorWidth + col;
          const int a = point_region[i];
          if (a < 0) continue;
          const std::size_t right = i + 1, down = i + F::kSensorWidth;
          if (col + 1 < F::kSensorWidth && point_region[right] >= 0 && point_region[right] != a && neighbours(i, right)) {
            adjacency.emplace_back(std::min(a, point_region[right]), std::max(a, point_region[right]));
          }
          if (row + 1 < F::kSensorHeight && point_region[down] >= 0 && point_region[down] != a && neighbours(i, down)) {
            adjacency.emplace_back(std::min(a, point_region[down]), std::max(a, point_region[down]));
          }
        }
      }
    }
    std::sort(adjacency.begin(), adjacency.end());
    adjacency.erase(std::unique(adjacency.begin(), adjacency.end()), adjacency.end());
    // Safe ground reachable over walkable surfaces, walls, and candidate parts of objects.
    parent.resize(static_cast<std::size_t>(n_regions));
    for (int r = 0; r < n_regions; ++r) parent[r] = r;
    const auto is_walkable = [&](int r) { return regions[r].slope <= walkable; };
    for (const auto& [a, b] : adjacency) {
      if (is_walkable(a) && is_walkable(b)) unite(parent, a, b);
    }
    const int base_root = base >= 0 ? find_root(parent, base) : -1;
    for (int r = 0; r < n_regions; ++r) {
      RegionInfo& info = regions[r];
      info.label = attention::classify_surface(rules, info.slope, info.min_height, info.max_height,
                                               find_root(parent, r) == base_root);
    }
    // Candidate parts that touch form one object; one touching a wall is the wall's foot.
    for (int r = 0; r < n_regions; ++r) parent[r] = r;
    for (const auto& [a, b] : adjacency) {
      if (regions[a].label == Label::kObstacle && regions[b].label == Label::kObstacle) unite(parent, a, b);
    }
    for (const auto& [a, b] : adjacency) {
      const Label la = regions[a].label, lb = regions[b].label;
      if (la == Label::kObstacle && lb == Label::kWall) regions[find_root(parent, a)].wall_foot = true;
      if (lb == Label::kObstacle && la == Label::kWall) regions[find_root(parent, b)].wall_foot = true;
    }
    constexpr float kInf = std::numeric_limits<float>::infinity();
    for (RegionInfo& info : regions) {
      info.high_lo = info.all_lo = Eigen::Vector3f::Constant(kInf);
      info.high_hi = info.all_hi = Eigen::Vector3f::Constant(-kInf);
    }
    const float lift = 0.5f * rules.obstacle_min_height;
    for (int r = 0; r < n_regions; ++r) {
      if (regions[r].label != Label::kObstacle) continue;
      RegionInfo& root = regions[find_root(parent, r)];
      if (root.wall_foot) continue;
      for (const auto i : clusters[r].indices) {
        const Eigen::Vector3f x = vec((*cloud)[i]);
        const float h = height(x);
        root.top = std::max(root.top, h);
        root.all_lo = root.all_lo.cwiseMin(x);
        root.all_hi = root.all_hi.cwiseMax(x);
        if (h >= lift) {
          root.high_lo = root.high_lo.cwiseMin(x);
          root.high_hi = root.high_hi.cwiseMax(x);
        }
      }
    }
    for (int r = 0; r < n_regions; ++r) {
      if (find_root(parent, r) != r || regions[r].label != Label::kObstacle || regions[r].wall_foot) continue;
      RegionInfo& root = regions[r];
      const bool high = root.high_lo.allFinite();
      Eigen::Vector3f lo = high ? root.high_lo : root.all_lo, hi = high ? root.high_hi : root.all_hi;
      const Eigen::Vector2f c((lo.x() + hi.x()) / 2, (lo.y() + hi.y()) / 2);
      const Eigen::Vector3f& gn = ground_normal;
      const float ground_z =
          std::abs(gn.z()) > 1e-3f ? (ground_offset - gn.x() * c.x() - gn.y() * c.y()) / gn.z() : lo.z();
      lo.z() = std::min(lo.z(), ground_z);
      root.label = attention::classify_object(rules, root.top, lo, hi);  // the group's label, on its root
      if (root.label != Label::kSafeGround) {
        ++stats.objects;
        stats.obstacles += root.label == Label::kObstacle;
      }
    }
    for (int r = 0; r < n_regions; ++r) {
      if (regions[r].label != Label::kObstacle) continue;
      const RegionInfo& root = regions[find_root(parent, r)];
      if (root.wall_foot) {
        regions[r].label = Label::kWall;
      } else if (find_root(parent, r) != r) {
        regions[r].label = root.label;
      }
    }
    // Points: their region's label; points that no region reached: safe ground when at ground
    // level, else unknown.
    for (std::size_t i = 0; i < n; ++i) {
      if (point_region[i] >= 0) labels[i] = regions[point_region[i]].label;
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!finite((*cloud)[i])) continue;
      ++stats.points;
      if (point_region[i] < 0 || filled[i]) ++stats.unassigned;
      if (labels[i] != Label::kUnspecified) continue;
      const bool level = has_ground && std::abs(height(vec((*cloud)[i]))) <= rules.obstacle_min_height;
      labels[i] = level ? Label::kSafeGround : Label::kUnknown;
    }
    return stats;
  }

  PclPipelineParams p;
  std::array<Eigen::Matrix3f, F::kSensors> rot;
  std::array<pcl::PointCloud<pcl::PointXYZ>::Ptr, F::kSensors> optical;
  std::array<pcl::PointCloud<pcl::Normal>, F::kSensors> optical_normals;
  std::array<pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal>, F::kSensors> integral;
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> omp;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud;
  pcl::PointCloud<pcl::Normal>::Ptr normals;
  pcl::IndicesPtr indices;
  pcl::RegionGrowing<pcl::PointXYZ, pcl::Normal> rg;
  std::vector<pcl::PointIndices> clusters;
  std::vector<int> point_region, parent, queue;
  std::vector<std::uint8_t> filled;  // per point: region from the image fill, not from RegionGrowing
  std::vector<RegionInfo> regions;
  std::vector<std::pair<int, int>> adjacency;
  Eigen::Vector3f ground_normal = Eigen::Vector3f::UnitZ();
  float ground_offset = 0;
  bool has_ground = false;
};

PclPipeline::PclPipeline(const PclPipelineParams& params) : impl_(std::make_unique<Impl>(params)) {}
PclPipeline::~PclPipeline() = default;

PclFrameStats PclPipeline::run(const ipc::PointCloudFrame& frame, std::vector<attention::Label>& labels,
                               PclStageTimes& times) {
  if (frame.width != F::kSensorWidth || frame.point_count() != F::kMaxPoints) {
    throw std::invalid_argument("PclPipeline: needs a full 4 x 224 x 171 frame");
  }
  Stopwatch sw;
  impl_->estimate_normals(frame);
  sw.lap(times.normals, times.normals_wall);
  impl_->grow_regions();
  sw.lap(times.regions, times.regions_wall);
  const PclFrameStats stats = impl_->label(labels);
  sw.lap(times.labels, times.labels_wall);
  return stats;
}

}  // namespace felis::bench
