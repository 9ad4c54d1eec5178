#pragma once
// Checks shared by the capture tests on generated windows (header-only: the tests that use it
// link bml::capture and bml::bodies themselves).
#include <gtest/gtest.h>

#include <Eigen/Core>

#include "bml/bodies/body_model.hpp"
#include "bml/bodies/frames.hpp"
#include "bml/capture/window_dataset.hpp"

namespace bml::test {

// FK of the window's poses (root sensor-aligned) rotated by R_wb is its sensor-frame skeleton
// about the pelvis, every joint within 1e-4 m.
inline void expect_poses_reproduce_joints(const capture::Window& w, const bodies::BodyModel& body,
                                          const std::string& what) {
  Eigen::VectorXd beta = Eigen::VectorXd::Zero(body.num_betas());
  for (int b = 0; b < beta.size() && b < static_cast<int>(w.betas.size()); ++b) beta[b] = w.betas[b];
  const bodies::Skinner skinner = body.skinner(beta);
  for (int t = 0; t < w.frames; ++t) {
    bodies::Pose pose;
    for (int k = 0; k < 72; ++k) pose[k] = w.poses[static_cast<size_t>(t) * 72 + k];
    const bodies::Joints j = skinner.pose(pose, Eigen::Vector3d::Zero()).joints;
    const float* g = &w.joints[static_cast<size_t>(t) * 72];
    for (int k = 1; k < 24; ++k) {
      const Eigen::Vector3d fk = bodies::body_to_world_rotation() * (j.row(k) - j.row(0)).transpose();
      const Eigen::Vector3d gt(g[3 * k] - g[0], g[3 * k + 1] - g[1], g[3 * k + 2] - g[2]);
      ASSERT_LT((fk - gt).norm(), 1e-4) << what << " frame " << t << " joint " << k;
    }
  }
}

}  // namespace bml::test
