// The open body: our own template, skin weights, parts, joint regressor and
// shape space, all generated here from the sculpture in body_sdf.cpp.
#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <mutex>
#include <string>
#include <vector>

#include "bml/bodies/body_model.hpp"
#include "bml/bodies/shape_space.hpp"
#include "body_sdf.hpp"
#include "joint_regressor.hpp"
#include "marching_tetrahedra.hpp"

namespace bml::bodies {
namespace {

using detail::BodySdf;
using Eigen::Matrix3d;
using Eigen::Vector3d;

// Grid step of the polygonisation (gives about 10k vertices).
constexpr double kGridStep = 0.024;
// Skin-weight falloff with the distance beyond the nearest part (metres).
constexpr double kWeightFalloff = 0.02;
constexpr int kMaxInfluences = 4;

Vector3d row(const Joints& j, int k) {
  return j.row(k).transpose();
}

bool is_torso(int k) {
  return k == 0 || k == 3 || k == 6 || k == 9 || k == 12 || k == 15;
}

// Whether part q may share skin weight with part p: p itself, or an ancestor or
// descendant at most two bones away (never a sibling: left and right legs stay apart).
bool may_blend(int p, int q) {
  if (p == q) return true;
  const auto up2 = [](int a, int b) {
    const int pa = kParents[size_t(a)];
    return pa == b || (pa >= 0 && kParents[size_t(pa)] == b);
  };
  return up2(p, q) || up2(q, p);
}

// The direction part k extends along from its joint.
Vector3d bone_direction(const Joints& j, int k) {
  if (is_torso(k)) return Vector3d::UnitY();
  const double side = j(k, 0) >= 0 ? 1.0 : -1.0;
  switch (k) {
    case 1:
    case 2:
    case 4:
    case 5:
      return (row(j, k + 3) - row(j, k)).normalized();
    case 7:
    case 8:
      return (row(j, k + 3) - row(j, k)).normalized();
    case 10:
    case 11:
      return Vector3d::UnitZ();
    default:
      return side * Vector3d::UnitX();  // collars, arms, hands
  }
}

// Moves vertices onto the zero set with a few Newton steps along the gradient.
void project_onto_surface(const BodySdf& sdf, Vertices& v) {
  tbb::parallel_for(Eigen::Index(0), v.rows(), [&](Eigen::Index i) {
    Vector3d p = v.row(i).transpose();
    for (int it = 0; it < 3; ++it) {
      const double e = 1e-4;
      Vector3d g;
      for (int c = 0; c < 3; ++c) {
        Vector3d dp = Vector3d::Zero();
        dp[c] = e;
        g[c] = (sdf.distance(p + dp) - sdf.distance(p - dp)) / (2 * e);
      }
      const double f = sdf.distance(p);
      if (g.squaredNorm() < 1e-12) break;
      const Vector3d step = f * g / g.squaredNorm();
      p -= step.norm() > 0.01 ? step * (0.01 / step.norm()) : step;
    }
    v.row(i) = p.transpose();
  });
}

// Evens out the triangles: each vertex moves halfway to the mean of its
// neighbours, then back onto the surface; repeated a few times.
void relax_on_surface(const BodySdf& sdf, const Faces& f, Vertices& v, int iterations) {
  std::vector<std::vector<int>> nbr(size_t(v.rows()));
  for (Eigen::Index t = 0; t < f.rows(); ++t)
    for (int e = 0; e < 3; ++e) nbr[size_t(f(t, e))].push_back(f(t, (e + 1) % 3));
  for (int it = 0; it < iterations; ++it) {
    Vertices next = v;
    tbb::parallel_for(Eigen::Index(0), v.rows(), [&](Eigen::Index i) {
      Eigen::RowVector3d mean = Eigen::RowVector3d::Zero();
      for (int n : nbr[size_t(i)]) mean += v.row(n);
      mean /= double(nbr[size_t(i)].size());
      next.row(i) = 0.5 * (v.row(i) + mean);
    });
    project_onto_surface(sdf, next);
    v = std::move(next);
  }
}

// Smooth skin weights from per-part distances: at most four related parts.
SparseRows skin_weights(const BodySdf& sdf, const Vertices& v) {
  std::vector<std::vector<Eigen::Triplet<double>>> rows(size_t(v.rows()));
  tbb::parallel_for(Eigen::Index(0), v.rows(), [&](Eigen::Index i) {
    const auto d = sdf.part_distances(v.row(i).transpose());
    const int nearest = int(std::min_element(d.begin(), d.end()) - d.begin());
    std::vector<std::pair<double, int>> cand;
    for (int q = 0; q < kNumJoints; ++q)
      if (may_blend(nearest, q) && d[size_t(q)] - d[size_t(nearest)] < 5 * kWeightFalloff)
        cand.emplace_back(std::exp(-(d[size_t(q)] - d[size_t(nearest)]) / kWeightFalloff), q);
    std::sort(cand.begin(), cand.end(), [](auto a, auto b) { return a.first > b.first; });
    if (cand.size() > size_t(kMaxInfluences)) cand.resize(size_t(kMaxInfluences));
    double sum = 0;
    for (auto& c : cand) sum += c.first;
    auto& out = rows[size_t(i)];
    for (auto& c : cand)
      if (c.first / sum >= 0.01) out.emplace_back(int(i), c.second, c.first);
    double kept = 0;
    for (auto& t : out) kept += t.value();
    for (auto& t : out) t = Eigen::Triplet<double>(t.row(), t.col(), t.value() / kept);
  });
  std::vector<Eigen::Triplet<double>> all;
  for (auto& r : rows) all.insert(all.end(), r.begin(), r.end());
  SparseRows w(v.rows(), kNumJoints);
  w.setFromTriplets(all.begin(), all.end());
  return w;
}

// One shape coefficient as a skeletal deformation: per joint, a linear map of
// its offset from the parent (O) and of its part's vertices about it (A).
struct ShapeMap {
  std::array<Matrix3d, kNumJoints> offset;
  std::array<Matrix3d, kNumJoints> part;
};

Matrix3d along(const Vector3d& d, double s_along, double s_across) {
  return s_along * d * d.transpose() + s_across * (Matrix3d::Identity() - d * d.transpose());
}
Matrix3d diag(double x, double y, double z) {
  return Vector3d(x, y, z).asDiagonal();
}

ShapeMap shape_map(int coefficient, double t, const Joints& j) {
  ShapeMap m;
  m.offset.fill(Matrix3d::Identity());
  m.part.fill(Matrix3d::Identity());
  const auto pairs = [](std::initializer_list<int> ks) { return std::vector<int>(ks); };
  const std::vector<int> limbs = pairs({1, 2, 4, 5, 16, 17, 18, 19});
  const std::vector<int> torso = pairs({0, 3, 6, 9});
  switch (coefficient) {
    case 0: {  // stature
      const double f = 1 + 0.055 * t, g = 1 + 0.026 * t;
      for (int k = 0; k < kNumJoints; ++k) {
        m.offset[size_t(k)] = f * Matrix3d::Identity();
        m.part[size_t(k)] = is_torso(k) ? diag(g, f, g) : along(bone_direction(j, k), f, g);
      }
      m.part[15] = (1 + 0.025 * t) * Matrix3d::Identity();
      break;
    }
    case 1:  // mass
      for (int k : torso) m.part[size_t(k)] = diag(1 + 0.10 * t, 1, 1 + 0.10 * t);
      for (int k : limbs) m.part[size_t(k)] = along(bone_direction(j, k), 1, 1 + 0.08 * t);
      for (int k : {13, 14}) m.part[size_t(k)] = along(bone_direction(j, k), 1, 1 + 0.08 * t);
      m.part[12] = along(Vector3d::UnitY(), 1, 1 + 0.06 * t);
      for (int k : {1, 2}) m.offset[size_t(k)] = diag(1 + 0.04 * t, 1, 1);
      for (int k : {13, 14}) m.offset[size_t(k)] = diag(1 + 0.03 * t, 1, 1);
      for (int k : {16, 17}) m.offset[size_t(k)] = diag(1 + 0.05 * t, 1, 1);
      break;
    case 2:  // shoulder width
      for (int k : {16, 17}) m.offset[size_t(k)] = diag(1 + 0.25 * t, 1, 1);
      for (int k : {13, 14}) {
        m.offset[size_t(k)] = diag(1 + 0.10 * t, 1, 1);
        m.part[size_t(k)] = diag(1 + 0.25 * t, 1, 1);
      }
      m.part[9] = diag(1 + 0.06 * t, 1, 1);
      break;
    case 3:  // hip width
      for (int k : {1, 2}) m.offset[size_t(k)] = diag(1 + 0.2 * t, 1, 1);
      m.part[0] = diag(1 + 0.12 * t, 1, 1);
      break;
    case 4: {  // leg/torso ratio at about equal stature
      const double legs = 1 + 0.05 * t, trunk = 1 - 0.06 * t;
      for (int k : {4, 5, 7, 8}) m.offset[size_t(k)] = legs * Matrix3d::Identity();
      for (int k : {1, 2, 4, 5}) m.part[size_t(k)] = along(bone_direction(j, k), legs, 1);
      for (int k : {1, 2, 3, 6, 9, 12, 13, 14, 15}) m.offset[size_t(k)] = diag(1, trunk, 1);
      for (int k : {0, 3, 6, 9, 12}) m.part[size_t(k)] = diag(1, trunk, 1);
      break;
    }
    case 5:  // arm length
      for (int k : {18, 19, 20, 21, 22, 23}) m.offset[size_t(k)] = (1 + 0.06 * t) * Matrix3d::Identity();
      for (int k : {16, 17, 18, 19, 20, 21, 22, 23})
        m.part[size_t(k)] = along(bone_direction(j, k), 1 + 0.06 * t, 1);
      break;
    case 6:  // head size
      m.part[15] = (1 + 0.06 * t) * Matrix3d::Identity();
      break;
    case 7:  // chest depth
      for (int k : {6, 9}) m.part[size_t(k)] = diag(1, 1, 1 + 0.10 * t);
      break;
    case 8:  // belly
      m.part[3] = diag(1 + 0.12 * t, 1, 1 + 0.12 * t);
      m.part[0] = diag(1 + 0.04 * t, 1, 1 + 0.06 * t);
      break;
    case 9:  // muscularity
      for (int k : limbs) m.part[size_t(k)] = along(bone_direction(j, k), 1, 1 + 0.10 * t);
      break;
    case 10:  // neck length
      m.offset[15] = diag(1, 1 + 0.15 * t, 1);
      m.part[12] = diag(1, 1 + 0.15 * t, 1);
      break;
    case 11:  // foot size
      for (int k : {7, 8, 10, 11}) m.part[size_t(k)] = (1 + 0.07 * t) * Matrix3d::Identity();
      for (int k : {10, 11}) m.offset[size_t(k)] = (1 + 0.07 * t) * Matrix3d::Identity();
      break;
  }
  return m;
}

// The template deformed by one shape map, blended by the skin weights.
Vertices apply_shape_map(const ShapeMap& m, const Joints& j, const Vertices& v, const SparseRows& w) {
  Joints moved = j;
  for (int k = 1; k < kNumJoints; ++k) {
    const int p = kParents[size_t(k)];
    moved.row(k) = moved.row(p) + (m.offset[size_t(k)] * (row(j, k) - row(j, p))).transpose();
  }
  Vertices out(v.rows(), 3);
  for (Eigen::Index i = 0; i < v.rows(); ++i) {
    Vector3d p = Vector3d::Zero();
    for (SparseRows::InnerIterator it(w, i); it; ++it) {
      const int k = int(it.col());
      p += it.value() * (row(moved, k) + m.part[size_t(k)] * (v.row(i).transpose() - row(j, k)));
    }
    out.row(i) = p.transpose();
  }
  return out;
}

// Linear blend shapes: the central difference of each coefficient's map (exact,
// since every map is affine in its coefficient).
Eigen::MatrixXd shape_directions(const Joints& j, const Vertices& v, const SparseRows& w) {
  Eigen::MatrixXd dirs(3 * v.rows(), kNumBetas);
  for (int c = 0; c < kNumBetas; ++c) {
    const Vertices plus = apply_shape_map(shape_map(c, 1.0, j), j, v, w);
    const Vertices minus = apply_shape_map(shape_map(c, -1.0, j), j, v, w);
    const Vertices d = 0.5 * (plus - minus);
    dirs.col(c) = Eigen::Map<const Eigen::VectorXd>(d.data(), d.size());
  }
  return dirs;
}

LbsModel build_open_body() {
  const BodySdf sdf;
  detail::TriangleMesh mesh = detail::marching_tetrahedra([&](const Vector3d& p) { return sdf.distance(p); },
                                                          sdf.bounds(), kGridStep);
  detail::keep_largest_component(mesh);
  project_onto_surface(sdf, mesh.vertices);
  relax_on_surface(sdf, mesh.faces, mesh.vertices, 4);

  LbsModel m;
  m.v_template = std::move(mesh.vertices);
  m.faces = std::move(mesh.faces);
  m.weights = skin_weights(sdf, m.v_template);
  m.parts = detail::dominant_parts(m.weights);
  m.joint_regressor = detail::ring_joint_regressor(m.v_template, m.parts, sdf.joints());
  m.shapedirs = shape_directions(sdf.joints(), m.v_template, m.weights);
  return m;
}

}  // namespace

std::shared_ptr<const BodyModel> open_body() {
  static std::once_flag once;
  static std::shared_ptr<const BodyModel> body;
  std::call_once(once, [] { body = std::make_shared<BodyModel>("open", build_open_body()); });
  return body;
}

}  // namespace bml::bodies
