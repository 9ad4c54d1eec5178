#pragma once
// Analytic two-bone leg IK for the procedural motion library.
#include <Eigen/Geometry>

namespace bml::bodies::procedural {

// Global rotations of the thigh and shin placing the ankle at a target.
struct LegPose {
  Eigen::Matrix3d thigh;
  Eigen::Matrix3d shin;
  bool reached = true;  // false when the target was out of reach (the leg then points at it)
};

// hip: hip joint position; target: wanted ankle position; forward: the way the
// knee bends; rest_thigh / rest_shin: hip->knee and knee->ankle in the rest
// pose, whose knee hinge is the rest +X axis.
LegPose solve_leg(const Eigen::Vector3d& hip, const Eigen::Vector3d& target, const Eigen::Vector3d& forward,
                  const Eigen::Vector3d& rest_thigh, const Eigen::Vector3d& rest_shin);

}  // namespace bml::bodies::procedural
