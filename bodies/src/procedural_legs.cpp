#include "procedural_legs.hpp"

#include <algorithm>
#include <cmath>

namespace bml::bodies::procedural {
namespace {

// Orthonormal frame [bone, hinge, bone x hinge] with the hinge made orthogonal to the bone.
Eigen::Matrix3d bone_frame(const Eigen::Vector3d& bone, const Eigen::Vector3d& hinge) {
  const Eigen::Vector3d b = bone.normalized();
  const Eigen::Vector3d h = (hinge - hinge.dot(b) * b).normalized();
  Eigen::Matrix3d f;
  f.col(0) = b;
  f.col(1) = h;
  f.col(2) = b.cross(h);
  return f;
}

}  // namespace

LegPose solve_leg(const Eigen::Vector3d& hip, const Eigen::Vector3d& target, const Eigen::Vector3d& forward,
                  const Eigen::Vector3d& rest_thigh, const Eigen::Vector3d& rest_shin) {
  LegPose out;
  const double l1 = rest_thigh.norm(), l2 = rest_shin.norm();
  Eigen::Vector3d to = target - hip;
  double d = to.norm();
  const Eigen::Vector3d e = d > 1e-9 ? Eigen::Vector3d(to / d) : Eigen::Vector3d(0, -1, 0);
  // Clamp the reach to what the two bones can span.
  const double lo = std::fabs(l1 - l2) + 1e-6, hi = l1 + l2 - 1e-6;
  if (d > hi || d < lo) out.reached = false;
  d = std::clamp(d, lo, hi);

  // Knee in the plane of the leg and the forward direction (law of cosines).
  Eigen::Vector3d n = forward - forward.dot(e) * e;
  if (n.norm() < 1e-9) n = Eigen::Vector3d(0, 0, 1) - e.z() * e;
  n.normalize();
  const double cos_a = std::clamp((l1 * l1 + d * d - l2 * l2) / (2 * l1 * d), -1.0, 1.0);
  const double sin_a = std::sqrt(1.0 - cos_a * cos_a);
  const Eigen::Vector3d knee = hip + l1 * (cos_a * e + sin_a * n);
  const Eigen::Vector3d ankle = hip + d * e;
  const Eigen::Vector3d hinge = n.cross(e);

  const Eigen::Vector3d rest_hinge = Eigen::Vector3d::UnitX();
  out.thigh = bone_frame(knee - hip, hinge) * bone_frame(rest_thigh, rest_hinge).transpose();
  out.shin = bone_frame(ankle - knee, hinge) * bone_frame(rest_shin, rest_hinge).transpose();
  return out;
}

}  // namespace bml::bodies::procedural
