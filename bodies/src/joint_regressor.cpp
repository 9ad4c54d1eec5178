#include "joint_regressor.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "bml/core/error.hpp"

namespace bml::bodies::detail {
namespace {

bool is_axial(int k) {
  return k == 0 || k == 3 || k == 6 || k == 9 || k == 12 || k == 15;
}

Eigen::Vector3d at(const Joints& j, int k) {
  return j.row(k).transpose();
}

// The direction across which a joint's ring is cut.
Eigen::Vector3d ring_axis(const Joints& j, int k) {
  if (k == 1 || k == 2) return (at(j, k + 3) - at(j, k)).normalized();    // along the thigh
  if (k == 13 || k == 14) return (at(j, k + 3) - at(j, k)).normalized();  // towards the shoulder
  if (is_axial(k)) return Eigen::Vector3d::UnitY();
  return (at(j, k) - at(j, kParents[size_t(k)])).normalized();
}

}  // namespace

SparseRows ring_joint_regressor(const Vertices& v, const std::vector<int>& parts, const Joints& joints) {
  std::vector<Eigen::Triplet<double>> trips;
  for (int k = 0; k < kNumJoints; ++k) {
    const Eigen::Vector3d jk = at(joints, k);
    const int p = kParents[size_t(k)];
    const Eigen::Vector3d axis = ring_axis(joints, k);
    const auto related = [&](int q) { return q == k || q == p || (q >= 0 && kParents[size_t(q)] == k); };
    double near = 1e9;
    for (Eigen::Index i = 0; i < v.rows(); ++i) near = std::min(near, (v.row(i).transpose() - jk).norm());
    // Widen the slab until the ring has enough vertices.
    std::vector<int> ring;
    for (double band = 0.015; ring.size() < 12 && band < 0.3; band *= 1.5) {
      ring.clear();
      for (Eigen::Index i = 0; i < v.rows(); ++i) {
        const Eigen::Vector3d r = v.row(i).transpose() - jk;
        if (std::abs(r.dot(axis)) < band && r.norm() < 1.8 * near + band && related(parts[size_t(i)]))
          ring.push_back(int(i));
      }
    }
    if (ring.size() < 4)
      throw RuntimeError("joint regressor: no surface ring around joint " +
                         std::string(kJointNames[size_t(k)]));
    // min |w - w0|^2 subject to sum w = 1 and sum w v = J.
    const int n = int(ring.size());
    Eigen::MatrixXd c(4, n);
    for (int q = 0; q < n; ++q) c.col(q) << v.row(ring[size_t(q)]).transpose(), 1.0;
    const Eigen::VectorXd w0 = Eigen::VectorXd::Constant(n, 1.0 / n);
    const Eigen::Vector4d target(jk.x(), jk.y(), jk.z(), 1.0);
    const Eigen::Matrix4d cct = c * c.transpose();
    const Eigen::VectorXd w = w0 + c.transpose() * cct.ldlt().solve(target - c * w0);
    for (int q = 0; q < n; ++q) trips.emplace_back(k, ring[size_t(q)], w[q]);
  }
  SparseRows r(kNumJoints, v.rows());
  r.setFromTriplets(trips.begin(), trips.end());
  return r;
}

std::vector<int> dominant_parts(const SparseRows& w) {
  std::vector<int> parts(size_t(w.rows()), 0);
  for (Eigen::Index v = 0; v < w.rows(); ++v) {
    double best = -1;
    for (SparseRows::InnerIterator it(w, v); it; ++it)
      if (it.value() > best) best = it.value(), parts[size_t(v)] = int(it.col());
  }
  return parts;
}

}  // namespace bml::bodies::detail
