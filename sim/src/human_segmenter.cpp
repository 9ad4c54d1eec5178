#include "bml/sim/human_segmenter.hpp"

#include <bml/core/config.hpp>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <bml/core/error.hpp>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

namespace bml::sim {
namespace {

// z = z0 + gx (x - rx) + gy (y - ry)
struct Plane {
  double rx = 0, ry = 0, z0 = 0, gx = 0, gy = 0;
  double rough = 0;  // median distance of the ground samples from the plane
  double at(double x, double y) const { return z0 + gx * (x - rx) + gy * (y - ry); }
};

// Weighted least-squares plane through samples, the slope pulled towards `prior` by `lambda`.
class PlaneFit {
 public:
  PlaneFit(double rx, double ry) : rx_(rx), ry_(ry) {}
  void add(double x, double y, double z, double w) {
    const Eigen::Vector3d a(1.0, x - rx_, y - ry_);
    ata_ += w * a * a.transpose();
    atz_ += w * z * a;
    weight_ += w;
    ++count_;
  }
  double weight() const { return weight_; }
  int count() const { return count_; }
  // The spread of the samples' xy (smallest eigenvalue of their weighted covariance, m^2).
  double spread() const {
    if (weight_ <= 0) return 0;
    const Eigen::Vector2d mean = ata_.block<2, 1>(1, 0) / weight_;
    const Eigen::Matrix2d cov = ata_.block<2, 2>(1, 1) / weight_ - mean * mean.transpose();
    return Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov, Eigen::EigenvaluesOnly).eigenvalues()(0);
  }
  Plane solve(const Plane& prior, double lambda) const {
    Eigen::Matrix3d a = ata_;
    Eigen::Vector3d b = atz_;
    a(1, 1) += lambda;
    a(2, 2) += lambda;
    b(1) += lambda * prior.gx;
    b(2) += lambda * prior.gy;
    Plane p;
    p.rx = rx_;
    p.ry = ry_;
    if (weight_ <= 0) {
      p.z0 = prior.at(rx_, ry_);
      p.gx = prior.gx;
      p.gy = prior.gy;
      return p;
    }
    const Eigen::Vector3d s = a.ldlt().solve(b);
    p.z0 = s(0);
    p.gx = s(1);
    p.gy = s(2);
    return p;
  }

 private:
  double rx_, ry_;
  Eigen::Matrix3d ata_ = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atz_ = Eigen::Vector3d::Zero();
  double weight_ = 0;
  int count_ = 0;
};

// A point of the scan inside the cropped region, in the world frame.
struct Kept {
  float x, y, z;
  uint32_t index;
  int32_t cell;
  bool inner;  // inside the clustered region
};

// A grid cell's lowest point.
struct Cell {
  float x = 0, y = 0, z = std::numeric_limits<float>::infinity();
  int count = 0;
  bool inner = false;  // holds points of the clustered region
};

// Weight of the prior slope in plane fits, per unit sample weight (m^2): a slope is taken from the
// samples where their spread across it is well above half a metre, from the prior where it is not.
constexpr double kSlopePrior = 0.25;
// Ground cells around the person below which the ground of an earlier frame is used.
constexpr int kMinGroundCells = 8;

struct ClusterStats {
  std::vector<int> members;  // into the non-ground points
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double bottom = 0, top = 0, width = 0;  // heights above the ground, horizontal extent
  bool truncated = false;
};

}  // namespace

void validate(const SegmenterOptions& o) {
  // The schema's per-field ranges, for options built in C++ as well as read from YAML.
  SegmenterOptions checked = o;
  try {
    cfg::read(cfg::write(checked), checked);
  } catch (const InputError& e) {
    throw InputError(std::string("segmenter: ") + e.what());
  }
  if (o.min_height_m >= o.max_height_m)
    throw InputError("segmenter: min_height_m must be below max_height_m");
  if (o.ground_tolerance_m >= o.max_height_m)
    throw InputError("segmenter: ground_tolerance_m must be below max_height_m");
  // The grid over the largest cropped region must stay a reasonable size.
  const double extent = 2.0 * (std::max(o.max_gate_m, o.start_radius_m) + o.max_width_m +
                               o.cluster_tolerance_m + o.ground_context_m);
  if (extent / o.cell_m > 4096) throw InputError("segmenter: cell_m is too small for the cropped region");
}

struct HumanSegmenter::Impl {
  SegmenterOptions o;
  Eigen::Vector3d start;
  // Track: the last fix, its time and the velocity estimate (xy).
  bool started = false, has_fix = false, has_velocity = false, found = false;
  double t_first = 0, t_prev = 0, t_fix = 0;
  Eigen::Vector3d fix = Eigen::Vector3d::Zero();
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();
  Eigen::Vector3d estimate = Eigen::Vector3d::Zero();
  bool has_remembered_ground = false;
  Plane remembered_ground;
  // Buffers reused between frames.
  std::vector<Kept> kept;
  std::vector<Cell> cells;
  std::vector<int> occupied;
  std::vector<Plane> ground;
  std::vector<char> candidate, next_candidate;

  std::vector<uint32_t> next(const dataset::PointCloud& cloud, const Eigen::Isometry3d& world_from_sensor,
                             double t);
  // Ground cells (`candidate`) and the ground plane of each cell of the clustered region.
  void estimate_ground(const Plane& global);
  // The ground plane at `cell` fit over the ground cells around it, those closer than `exclude_m`
  // left out (0: the cell itself included).
  Plane local_plane(int cell, const Plane& global, double exclude_m) const;

  int nx = 0, ny = 0, ox = 0, oy = 0;  // grid size and origin (global lattice)
};

HumanSegmenter::HumanSegmenter(const SegmenterOptions& options, const Eigen::Vector3d& start_world)
    : impl_(std::make_unique<Impl>()) {
  validate(options);
  if (!start_world.allFinite()) throw InputError("segmenter: the start position must be finite");
  impl_->o = options;
  impl_->start = start_world;
  impl_->estimate = start_world;
}

HumanSegmenter::~HumanSegmenter() = default;
HumanSegmenter::HumanSegmenter(HumanSegmenter&&) noexcept = default;
HumanSegmenter& HumanSegmenter::operator=(HumanSegmenter&&) noexcept = default;

std::vector<uint32_t> HumanSegmenter::next(const dataset::PointCloud& cloud,
                                           const Eigen::Isometry3d& world_from_sensor, double t) {
  return impl_->next(cloud, world_from_sensor, t);
}

Eigen::Vector3d HumanSegmenter::position() const {
  return impl_->estimate;
}
bool HumanSegmenter::found() const {
  return impl_->found;
}

Plane HumanSegmenter::Impl::local_plane(int c, const Plane& global, double exclude_m) const {
  const Cell& me = cells[static_cast<size_t>(c)];
  const int cx = c % nx, cy = c / nx;
  const double exclude2 = exclude_m * exclude_m;
  // The ground cells within `radius` (but `exclude_m`), weighted down towards the edge.
  const auto each = [&](double radius, auto&& use) {
    const int reach = static_cast<int>(std::ceil(radius / o.cell_m));
    for (int y = std::max(0, cy - reach); y <= std::min(ny - 1, cy + reach); ++y)
      for (int x = std::max(0, cx - reach); x <= std::min(nx - 1, cx + reach); ++x) {
        const int d = y * nx + x;
        if (!candidate[static_cast<size_t>(d)] || (d == c && exclude_m > 0)) continue;
        const Cell& n = cells[static_cast<size_t>(d)];
        const double dx = static_cast<double>(n.x) - me.x, dy = static_cast<double>(n.y) - me.y;
        const double r2 = dx * dx + dy * dy;
        const double q = r2 / (radius * radius);
        if (q >= 1.0 || (exclude_m > 0 && r2 < exclude2)) continue;
        use(n, (1.0 - q) * (1.0 - q));
      }
  };
  // Grow the neighbourhood until it holds enough ground, spread out enough to fix a slope; where it
  // does not, the slope leans on the global plane's.
  double radius = o.ground_fit_radius_m;
  for (int grow = 0;; ++grow, radius *= 1.6) {
    PlaneFit fit(me.x, me.y);
    each(radius, [&](const Cell& n, double w) { fit.add(n.x, n.y, n.z, w); });
    const bool enough = fit.count() >= 6 && fit.spread() >= 0.03 * radius * radius;
    if (!enough && grow < 3) continue;
    Plane p = fit.solve(global, kSlopePrior * std::max(fit.weight(), 1.0));
    // Roughness: the weighted median distance of the ground cells from the plane (a foot's cell
    // among them does not count).
    std::vector<std::pair<double, double>> spread_out;
    double total = 0;
    each(radius, [&](const Cell& n, double w) {
      spread_out.emplace_back(std::abs(n.z - p.at(n.x, n.y)), w);
      total += w;
    });
    std::sort(spread_out.begin(), spread_out.end());
    double acc = 0;
    for (const auto& [r, w] : spread_out) {
      acc += w;
      if (acc >= 0.5 * total) {
        p.rough = r;
        break;
      }
    }
    return p;
  }
}

void HumanSegmenter::Impl::estimate_ground(const Plane& global) {
  const double band = 3.0 * o.ground_reject_m;
  // Candidates: cells whose lowest point is not far above the robust global plane.
  for (int c : occupied) {
    const Cell& cell = cells[static_cast<size_t>(c)];
    candidate[static_cast<size_t>(c)] = cell.z - global.at(cell.x, cell.y) <= band;
  }
  // A cell stays ground if its lowest point fits the ground of the cells around it, a person's
  // footprint around it left out (the other cells under the same person must not vouch for it).
  for (int pass = 0; pass < 2; ++pass) {
    next_candidate = candidate;
    for (int c : occupied) {
      const Cell& cell = cells[static_cast<size_t>(c)];
      if (cell.z - global.at(cell.x, cell.y) > band) continue;
      const Plane p = local_plane(c, global, 0.5 * o.max_width_m);
      next_candidate[static_cast<size_t>(c)] = cell.z - p.at(cell.x, cell.y) <= o.ground_reject_m;
    }
    candidate.swap(next_candidate);
  }
  // The ground under the clustered region, from the ground cells around (the cell itself included).
  for (int c : occupied)
    if (cells[static_cast<size_t>(c)].inner) ground[static_cast<size_t>(c)] = local_plane(c, global, 0.0);
}

std::vector<uint32_t> HumanSegmenter::Impl::next(const dataset::PointCloud& cloud,
                                                 const Eigen::Isometry3d& world_from_sensor, double t) {
  // Prediction (constant velocity from the last fix) and gate, widened while the person is lost.
  if (!started) {
    started = true;
    t_first = t_prev = t;
  }
  const double dt = std::max(0.0, t - t_prev);
  Eigen::Vector2d predicted = start.head<2>();
  double gate = o.start_radius_m + o.lost_gate_growth_mps * std::max(0.0, t - t_first);
  double z_estimate = start.z();
  if (has_fix) {
    predicted = fix.head<2>() + velocity * std::max(0.0, t - t_fix);
    gate = o.max_speed_mps * dt + o.gate_margin_m + o.lost_gate_growth_mps * std::max(0.0, t_prev - t_fix);
    z_estimate = fix.z();
  }
  gate = std::min(gate, std::max(o.max_gate_m, o.start_radius_m));
  t_prev = std::max(t_prev, t);
  estimate = Eigen::Vector3d(predicted.x(), predicted.y(), z_estimate);
  found = false;
  if (cloud.size() == 0) return {};

  // Crop: the clustered region (the gate plus a person's extent) and the ground context around it.
  const double inner_r = gate + o.max_width_m + o.cluster_tolerance_m;
  const double outer_r = inner_r + o.ground_context_m;
  const double inner2 = inner_r * inner_r, outer2 = outer_r * outer_r;
  ox = static_cast<int>(std::floor((predicted.x() - outer_r) / o.cell_m));
  oy = static_cast<int>(std::floor((predicted.y() - outer_r) / o.cell_m));
  nx = static_cast<int>(std::floor((predicted.x() + outer_r) / o.cell_m)) - ox + 1;
  ny = static_cast<int>(std::floor((predicted.y() + outer_r) / o.cell_m)) - oy + 1;
  cells.assign(static_cast<size_t>(nx) * static_cast<size_t>(ny), Cell{});
  kept.clear();
  const Eigen::Matrix3d r = world_from_sensor.linear();
  const Eigen::Vector3d tr = world_from_sensor.translation();
  for (size_t i = 0; i < cloud.size(); ++i) {
    const double sx = cloud.x[i], sy = cloud.y[i], sz = cloud.z[i];
    const double wx = r(0, 0) * sx + r(0, 1) * sy + r(0, 2) * sz + tr.x();
    const double wy = r(1, 0) * sx + r(1, 1) * sy + r(1, 2) * sz + tr.y();
    const double dx = wx - predicted.x(), dy = wy - predicted.y();
    const double d2 = dx * dx + dy * dy;
    if (!(d2 <= outer2)) continue;
    const double wz = r(2, 0) * sx + r(2, 1) * sy + r(2, 2) * sz + tr.z();
    const int ix = std::clamp(static_cast<int>(std::floor(wx / o.cell_m)) - ox, 0, nx - 1);
    const int iy = std::clamp(static_cast<int>(std::floor(wy / o.cell_m)) - oy, 0, ny - 1);
    const int c = iy * nx + ix;
    const bool inner = d2 <= inner2;
    kept.push_back({static_cast<float>(wx), static_cast<float>(wy), static_cast<float>(wz),
                    static_cast<uint32_t>(i), c, inner});
    Cell& cell = cells[static_cast<size_t>(c)];
    ++cell.count;
    cell.inner = cell.inner || inner;
    if (wz < cell.z) {
      cell.x = static_cast<float>(wx);
      cell.y = static_cast<float>(wy);
      cell.z = static_cast<float>(wz);
    }
  }
  occupied.clear();
  for (size_t c = 0; c < cells.size(); ++c)
    if (cells[c].count > 0) occupied.push_back(static_cast<int>(c));
  if (occupied.empty()) return {};

  // Ground removal: per-cell lowest points, local plane fits over the neighbouring ground cells (no PMF).
  // First a robust global plane over the cells' lowest points, the prior of the local fits.
  Plane global;
  {
    // Cells around the prediction (the person stands there) stay out of the global plane.
    const double keep_out2 = std::pow(0.5 * o.max_width_m + o.gate_margin_m, 2);
    std::vector<int> around;
    for (int c : occupied) {
      const Cell& cell = cells[static_cast<size_t>(c)];
      const double dx = cell.x - predicted.x(), dy = cell.y - predicted.y();
      if (dx * dx + dy * dy > keep_out2) around.push_back(c);
    }
    const bool hidden = around.size() < 3;
    if (hidden) around = occupied;
    double mx = 0, my = 0;
    std::vector<float> levels;
    for (int c : around) {
      mx += cells[static_cast<size_t>(c)].x;
      my += cells[static_cast<size_t>(c)].y;
      levels.push_back(cells[static_cast<size_t>(c)].z);
    }
    mx /= static_cast<double>(around.size());
    my /= static_cast<double>(around.size());
    // Start: a low level, slope 0; refit over the cells not far above the current plane.
    const size_t q = levels.size() * 3 / 10;
    std::nth_element(levels.begin(), levels.begin() + static_cast<std::ptrdiff_t>(q), levels.end());
    global.rx = mx;
    global.ry = my;
    global.z0 = levels[q];
    const Plane flat = global;
    int support = 0;
    for (int it = 0; it < 4; ++it) {
      PlaneFit fit(mx, my);
      for (int c : around) {
        const Cell& cell = cells[static_cast<size_t>(c)];
        if (cell.z - global.at(cell.x, cell.y) <= o.ground_reject_m) fit.add(cell.x, cell.y, cell.z, 1.0);
      }
      support = fit.count();
      if (fit.count() < 3) break;
      global = fit.solve(flat, kSlopePrior * fit.weight());
    }
    // Too little ground around the person (all of it hidden): the ground last seen well.
    if (hidden) support = 0;
    if (support >= kMinGroundCells) {
      remembered_ground = global;
      has_remembered_ground = true;
    } else if (has_remembered_ground) {
      global = remembered_ground;
    }
  }
  candidate.assign(cells.size(), 0);
  ground.assign(cells.size(), Plane{});
  estimate_ground(global);

  // Non-ground points of the clustered region.
  pcl::PointCloud<pcl::PointXYZ>::Ptr above(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<float> height;
  std::vector<size_t> source;  // into kept
  std::vector<size_t>
      low;  // into kept: ground points above the floor (foot_floor_m, or the ground's roughness)
  for (size_t k = 0; k < kept.size(); ++k) {
    const Kept& p = kept[k];
    if (!p.inner) continue;
    const float h = static_cast<float>(p.z - ground[static_cast<size_t>(p.cell)].at(p.x, p.y));
    if (h < o.ground_tolerance_m) {
      if (h >= std::max(o.foot_floor_m, 2.0 * ground[static_cast<size_t>(p.cell)].rough)) low.push_back(k);
      continue;
    }
    above->push_back(pcl::PointXYZ(p.x, p.y, p.z));
    height.push_back(h);
    source.push_back(k);
  }
  if (above->empty()) return {};

  // Extent of a set of non-ground points: heights above the ground, horizontal width, truncation.
  const double edge2 = std::pow(std::max(0.0, inner_r - o.cluster_tolerance_m), 2);
  const auto measure = [&](std::vector<int> members) {
    ClusterStats s;
    std::sort(members.begin(), members.end());
    s.members = std::move(members);
    s.bottom = std::numeric_limits<double>::infinity();
    s.top = -std::numeric_limits<double>::infinity();
    for (int m : s.members) {
      const pcl::PointXYZ& p = (*above)[static_cast<size_t>(m)];
      s.centroid += Eigen::Vector3d(p.x, p.y, p.z);
      s.bottom = std::min(s.bottom, static_cast<double>(height[static_cast<size_t>(m)]));
      s.top = std::max(s.top, static_cast<double>(height[static_cast<size_t>(m)]));
      const double dx = p.x - predicted.x(), dy = p.y - predicted.y();
      s.truncated = s.truncated || dx * dx + dy * dy > edge2;
    }
    s.centroid /= static_cast<double>(s.members.size());
    const Eigen::Vector2d mean = s.centroid.head<2>();
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (int m : s.members) {
      const pcl::PointXYZ& p = (*above)[static_cast<size_t>(m)];
      const Eigen::Vector2d d = Eigen::Vector2d(p.x, p.y) - mean;
      cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    for (int axis = 0; axis < 2; ++axis) {
      const Eigen::Vector2d u = eig.eigenvectors().col(axis);
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (int m : s.members) {
        const pcl::PointXYZ& p = (*above)[static_cast<size_t>(m)];
        const double v = u.dot(Eigen::Vector2d(p.x, p.y));
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
      s.width = std::max(s.width, hi - lo);
    }
    return s;
  };
  const auto person_like = [&](const ClusterStats& s) {
    return !s.truncated && s.top <= o.max_height_m && s.top - s.bottom >= o.min_height_m &&
           s.width <= o.max_width_m;
  };
  // Euclidean clusters of some of the non-ground points, small ones kept as pieces the person's
  // cluster may take in; ordered by their first point.
  const auto euclidean = [&](const std::vector<int>& points, double tolerance) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr part(new pcl::PointCloud<pcl::PointXYZ>);
    part->reserve(points.size());
    for (int m : points) part->push_back((*above)[static_cast<size_t>(m)]);
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    tree->setInputCloud(part);
    std::vector<pcl::PointIndices> found_clusters;
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> extraction;
    extraction.setClusterTolerance(tolerance);
    extraction.setMinClusterSize(1);
    extraction.setMaxClusterSize(std::numeric_limits<int>::max());
    extraction.setSearchMethod(tree);
    extraction.setInputCloud(part);
    extraction.extract(found_clusters);
    std::vector<ClusterStats> out;
    for (const auto& ci : found_clusters) {
      std::vector<int> members;
      for (int j : ci.indices) members.push_back(points[static_cast<size_t>(j)]);
      out.push_back(measure(std::move(members)));
    }
    std::sort(out.begin(), out.end(), [](const ClusterStats& x, const ClusterStats& y) {
      return x.members.front() < y.members.front();
    });
    return out;
  };
  // The person-like cluster nearest to the prediction, within the gate; -1 if none.
  const auto nearest_person = [&](const std::vector<ClusterStats>& list) {
    int pick = -1;
    double pick_d = gate;
    for (size_t k = 0; k < list.size(); ++k) {
      if (static_cast<int>(list[k].members.size()) < o.min_cluster_points || !person_like(list[k])) continue;
      const double d = (list[k].centroid.head<2>() - predicted).norm();
      if (d <= pick_d) {
        pick_d = d;
        pick = static_cast<int>(k);
      }
    }
    return pick;
  };
  std::vector<int> all(above->size());
  for (size_t k = 0; k < all.size(); ++k) all[k] = static_cast<int>(k);
  std::vector<ClusterStats> clusters = euclidean(all, o.cluster_tolerance_m);
  int best = nearest_person(clusters);

  // A person touching something (a wall, a box) shares its cluster: split the clusters reaching
  // into the gate at half the distance and look again.
  if (best < 0) {
    std::vector<ClusterStats> split;
    for (auto& c : clusters) {
      bool reaches = false;
      for (int m : c.members) {
        const pcl::PointXYZ& p = (*above)[static_cast<size_t>(m)];
        reaches = reaches || (Eigen::Vector2d(p.x, p.y) - predicted).norm() <= gate;
      }
      if (!reaches || c.members.size() < 2 * static_cast<size_t>(o.min_cluster_points)) {
        split.push_back(std::move(c));
        continue;
      }
      for (auto& piece : euclidean(c.members, 0.5 * o.cluster_tolerance_m)) split.push_back(std::move(piece));
    }
    std::sort(split.begin(), split.end(), [](const ClusterStats& x, const ClusterStats& y) {
      return x.members.front() < y.members.front();
    });
    clusters = std::move(split);
    best = nearest_person(clusters);
  }
  if (best < 0) return {};

  // Pieces of the same person split off by a gap (an occluded band, a limb): clusters whose
  // centroid lies within half a person's width, kept while the union stays person-like.
  ClusterStats person = clusters[static_cast<size_t>(best)];
  std::vector<std::pair<double, size_t>> near;
  for (size_t k = 0; k < clusters.size(); ++k) {
    if (static_cast<int>(k) == best || clusters[k].truncated) continue;
    const double d = (clusters[k].centroid.head<2>() - person.centroid.head<2>()).norm();
    if (d <= 0.5 * o.max_width_m) near.emplace_back(d, k);
  }
  std::sort(near.begin(), near.end());
  for (const auto& [d, k] : near) {
    std::vector<int> members = person.members;
    members.insert(members.end(), clusters[k].members.begin(), clusters[k].members.end());
    ClusterStats merged = measure(std::move(members));
    if (person_like(merged)) person = std::move(merged);
  }

  // Feet: ground points above the floor within the clustering distance of the person's points.
  std::vector<size_t> feet;
  if (!low.empty()) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr body(new pcl::PointCloud<pcl::PointXYZ>);
    for (int m : person.members) body->push_back((*above)[static_cast<size_t>(m)]);
    pcl::search::KdTree<pcl::PointXYZ> body_tree;
    body_tree.setInputCloud(body);
    std::vector<int> hit(1);
    std::vector<float> d2(1);
    const double reach = 0.5 * o.max_width_m + o.cluster_tolerance_m;
    const float tol2 = static_cast<float>(o.cluster_tolerance_m * o.cluster_tolerance_m);
    for (size_t k : low) {
      const Kept& p = kept[k];
      if ((Eigen::Vector2d(p.x, p.y) - person.centroid.head<2>()).norm() > reach) continue;
      if (body_tree.nearestKSearch(pcl::PointXYZ(p.x, p.y, p.z), 1, hit, d2) == 1 && d2[0] <= tol2)
        feet.push_back(k);
    }
  }

  // Track update: the fix, and the velocity smoothed over fixes, bounded by the speed limit.
  const Eigen::Vector3d centroid = person.centroid;
  if (has_fix && t - t_fix > 1e-6) {
    Eigen::Vector2d v = (centroid.head<2>() - fix.head<2>()) / (t - t_fix);
    if (v.norm() > o.max_speed_mps) v *= o.max_speed_mps / v.norm();
    velocity = has_velocity ? Eigen::Vector2d(0.5 * (velocity + v)) : v;
    has_velocity = true;
  }
  fix = centroid;
  t_fix = t;
  has_fix = true;
  found = true;
  estimate = centroid;

  std::vector<uint32_t> out;
  out.reserve(person.members.size());
  for (int m : person.members) out.push_back(kept[source[static_cast<size_t>(m)]].index);
  for (size_t k : feet) out.push_back(kept[k].index);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace bml::sim
