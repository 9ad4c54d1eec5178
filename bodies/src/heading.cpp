#include "bml/bodies/heading.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace bml::bodies {
namespace {

Eigen::Matrix3d rotation(const Eigen::Vector3d& axis_angle) {
  const double a = axis_angle.norm();
  return a > 0 ? Eigen::AngleAxisd(a, axis_angle / a).toRotationMatrix() : Eigen::Matrix3d::Identity();
}

}  // namespace

double initial_heading(const MotionClip& clip) {
  if (clip.frames() < 1) return 0.0;
  const int n = std::min(clip.frames() - 1, static_cast<int>(std::lround(clip.fps)));
  Eigen::Vector3d d = (clip.trans.row(n) - clip.trans.row(0)).transpose();
  d.y() = 0;
  if (d.norm() < 0.1) {
    d = rotation(clip.poses.row(0).head<3>().transpose()) * Eigen::Vector3d::UnitZ();
    d.y() = 0;
  }
  return d.norm() > 1e-9 ? std::atan2(d.x(), d.z()) : 0.0;
}

MotionClip turned(const MotionClip& clip, double angle) {
  MotionClip out = clip;
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (int f = 0; f < clip.frames(); ++f) {
    const Eigen::AngleAxisd root(turn * rotation(clip.poses.row(f).head<3>().transpose()));
    out.poses.row(f).head<3>() = (root.angle() * root.axis()).transpose();
    out.trans.row(f) = (turn * clip.trans.row(f).transpose()).transpose();
  }
  return out;
}

MotionClip setting_off_forward(const MotionClip& clip) {
  return turned(clip, -initial_heading(clip));
}

}  // namespace bml::bodies
