#include "bml/capture/window_augment.hpp"

#include <Eigen/Geometry>
#include <bml/bodies/frames.hpp>
#include <cmath>

#include "bml/core/rng.hpp"

namespace bml::capture {

namespace {

constexpr int kJoints = 24;

// Every consecutive (x, y, z) of `v` turned by `r`.
void turn_vectors(std::vector<float>& v, const Eigen::Matrix3d& r) {
  for (size_t i = 0; i + 2 < v.size(); i += 3) {
    const Eigen::Vector3d p(v[i], v[i + 1], v[i + 2]);
    const Eigen::Vector3d q = r * p;
    for (int c = 0; c < 3; ++c) v[i + static_cast<size_t>(c)] = static_cast<float>(q[c]);
  }
}

}  // namespace

Window turned_about_sensor(const Window& window, double yaw, const LevelBuilder& levels) {
  Window w = window;
  const Eigen::Matrix3d rz = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  // Centred coordinates turn like the sensor-frame ones: Rz p - Rz c = Rz (p - c).
  turn_vectors(w.points, rz);
  turn_vectors(w.offset, rz);
  turn_vectors(w.joints, rz);

  // The sensor-aligned root: FK gives R_wb^T times the sensor-frame skeleton, so the turn acts as
  // R_wb^T Rz R_wb on the left.
  const Eigen::Matrix3d r_wb = bodies::body_to_world_rotation();
  const Eigen::Matrix3d turn_body = r_wb.transpose() * rz * r_wb;
  const size_t t_count = static_cast<size_t>(w.frames);
  for (size_t t = 0; t < t_count; ++t) {
    float* root = &w.poses[t * kJoints * 3];
    const Eigen::Vector3d aa(root[0], root[1], root[2]);
    const double angle = aa.norm();
    const Eigen::Matrix3d r =
        angle > 0 ? Eigen::AngleAxisd(angle, aa / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
    const Eigen::AngleAxisd turned(turn_body * r);
    for (int c = 0; c < 3; ++c) root[c] = static_cast<float>(turned.angle() * turned.axis()[c]);
  }

  // Targets from the turned joints, as the window loader builds them.
  Trajectory joints(w.frames, 3 * kJoints);
  for (int t = 0; t < w.frames; ++t)
    for (int k = 0; k < 3 * kJoints; ++k)
      joints(t, k) = w.joints[static_cast<size_t>(t) * kJoints * 3 + static_cast<size_t>(k)];
  w.targets = levels.targets(joints);
  return w;
}

double augment_yaw(uint64_t seed, uint64_t epoch, uint64_t window) {
  Stream s = Stream(seed, window, "capture/augment_yaw").sub(epoch);
  return s.uniform(-M_PI, M_PI);
}

bool augment_mirror(uint64_t seed, uint64_t epoch, uint64_t window) {
  Stream s = Stream(seed, window, "capture/augment_mirror").sub(epoch);
  return s.uniform(0.0, 1.0) < 0.5;
}

}  // namespace bml::capture
