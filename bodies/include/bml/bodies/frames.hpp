#pragma once
// THE one conversion between the SMPL body frame and the world frame.
//
// Body frame (SMPL, every pose and mesh in bodies/): Y up, +X towards the
// subject's left, +Z forward (the way the subject faces in the rest pose).
// World frame (sensors, scenes, sim): Z up, metres, right-handed.
//
// The body frame's axes map onto the world's as
//   x_world = z_body  (forward becomes +X),
//   y_world = x_body  (the subject's left becomes +Y),
//   z_world = y_body  (up stays up),
// i.e. x_world = R_wb * x_body with R_wb the cyclic permutation below (det +1).
// A subject in the rest pose therefore faces +X of the world, with its left
// hand towards +Y. Placing a body somewhere (yaw, position) is a world-frame
// transform applied after this one.
#include <Eigen/Geometry>

namespace bml::bodies {

// R_wb: rotation taking body-frame coordinates to world-frame coordinates.
inline Eigen::Matrix3d body_to_world_rotation() {
  Eigen::Matrix3d r;
  r << 0, 0, 1,  //
      1, 0, 0,   //
      0, 1, 0;
  return r;
}

// The body-to-world transform as an isometry (no translation).
inline Eigen::Isometry3d body_to_world() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = body_to_world_rotation();
  return t;
}

// The inverse: world-frame coordinates to body-frame coordinates.
inline Eigen::Isometry3d world_to_body() {
  return body_to_world().inverse();
}

// One point or direction from the body frame to the world frame.
inline Eigen::Vector3d body_to_world(const Eigen::Vector3d& p_body) {
  return body_to_world_rotation() * p_body;
}

// One point or direction from the world frame to the body frame.
inline Eigen::Vector3d world_to_body(const Eigen::Vector3d& p_world) {
  return body_to_world_rotation().transpose() * p_world;
}

// The capture networks see points in the sensor frame, so their SMPL root rotation lives in the
// sensor-aligned body frame: the body frame whose axes relate to the sensor's as the body
// frame's relate to the world's (x_sensor = z, y_sensor = x, z_sensor = y). With R_sb the
// rotation of sensor_from_body, a dataset root rotation R becomes R' = R_wb^T R_sb R; FK with
// R' then gives joints whose R_wb image is the sensor-frame skeleton about the pelvis.
inline Eigen::Matrix3d root_to_sensor_aligned(const Eigen::Matrix3d& sensor_from_body,
                                              const Eigen::Matrix3d& root) {
  return body_to_world_rotation().transpose() * sensor_from_body * root;
}

// The inverse: a sensor-aligned root rotation back in the dataset's body frame.
inline Eigen::Matrix3d root_from_sensor_aligned(const Eigen::Matrix3d& sensor_from_body,
                                                const Eigen::Matrix3d& aligned_root) {
  return sensor_from_body.transpose() * body_to_world_rotation() * aligned_root;
}

}  // namespace bml::bodies
