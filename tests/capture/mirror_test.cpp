#include "bml/capture_torch/mirror.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "bml/bodies/body_model.hpp"
#include "bml/bodies/frames.hpp"
#include "bml/bodies_torch/torch_body.hpp"
#include "bml/capture/levels.hpp"
#include "bml/capture/synthetic_motion.hpp"
#include "bml/core/error.hpp"

namespace bml::capture_torch {
namespace {

// A window of `frames` frames whose subject sits at `offset` (sensor frame) in every frame.
capture::Window window_at(int frames, float x, float y, bool canonical) {
  capture::Window w;
  w.frames = frames;
  for (int t = 0; t < frames; ++t) w.offset.insert(w.offset.end(), {x, y, 1.0f});
  w.canonical_azimuth = canonical;
  return w;
}

torch::Tensor r_wb() {
  const Eigen::Matrix3d r = bodies::body_to_world_rotation();
  torch::Tensor t = torch::zeros({3, 3}, torch::kDouble);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) t[i][j] = r(i, j);
  return t;
}

TEST(Mirror, ReflectsAboutThePlaneThroughTheSensorAndTheSubject) {
  const capture::Window canonical = window_at(2, 4.0f, 3.0f, true);
  const capture::Window side = window_at(2, 0.0f, 5.0f, false);
  const torch::Tensor s = frame_reflections({&canonical, &side});
  ASSERT_EQ(s.sizes(), (std::vector<int64_t>{2, 2, 3, 3}));
  // Canonical windows put the subject on +X: the plane y = 0. A subject on +Y: the plane x = 0.
  const auto flip_y = torch::diag(torch::tensor({1.0, -1.0, 1.0}, torch::kDouble));
  const auto flip_x = torch::diag(torch::tensor({-1.0, 1.0, 1.0}, torch::kDouble));
  EXPECT_TRUE(torch::allclose(s[0][1], flip_y, 0, 1e-12));
  EXPECT_TRUE(torch::allclose(s[1][0], flip_x, 0, 1e-12));
  // The subject's own offset direction lies in the plane; the sensor is at the origin.
  const auto toward = torch::tensor({0.0, 5.0, 1.0}, torch::kDouble);
  EXPECT_TRUE(torch::allclose(s[1][0].matmul(toward), toward, 0, 1e-12));
  const capture::Window shorter = window_at(3, 1.0f, 0.0f, false);
  EXPECT_THROW(frame_reflections({&canonical, &shorter}), InputError);
}

TEST(Mirror, EveryMirrorIsItsOwnInverseAndSwapsSides) {
  torch::manual_seed(3);
  const capture::Window a = window_at(4, 3.0f, -2.0f, false), b = window_at(4, 5.0f, 1.0f, true);
  const torch::Tensor s = frame_reflections({&a, &b});
  const auto points = torch::randn({2, 4, 10, 3});
  EXPECT_TRUE(torch::allclose(mirror_points(mirror_points(points, s), s), points, 1e-6, 1e-6));
  const auto joints = torch::randn({2, 4, 24, 3});
  const auto once = mirror_joints(joints, s);
  EXPECT_TRUE(torch::allclose(mirror_joints(once, s), joints, 1e-6, 1e-6));
  // The canonical window's left hip (1) is the mirror image of its right hip (2).
  const auto right = joints[1][0][2], left = once[1][0][1];
  EXPECT_NEAR(left[0].item<double>(), right[0].item<double>(), 1e-6);
  EXPECT_NEAR(left[1].item<double>(), -right[1].item<double>(), 1e-6);
  const auto rot = bodies::axis_angle_to_rotmat(torch::randn({2, 4, 24, 3}, torch::kDouble));
  const auto mirrored = mirror_rotmats(rot, s);
  EXPECT_TRUE(torch::allclose(mirror_rotmats(mirrored, s), rot, 1e-12, 1e-12));
  // Still rotations: orthonormal with determinant +1.
  const auto eye = torch::eye(3, torch::kDouble).expand_as(mirrored);
  EXPECT_TRUE(torch::allclose(mirrored.matmul(mirrored.transpose(-1, -2)), eye, 1e-9, 1e-9));
  EXPECT_TRUE(torch::allclose(torch::det(mirrored), torch::ones({2, 4, 24}, torch::kDouble), 1e-9, 1e-9));
}

// The mirrored rotations pose the open body (left-right symmetric) as the mirror image of the
// given pose: FK of the mirrored rotations = the mirrored FK joints, in the sensor frame.
TEST(Mirror, MirroredRotationsPoseTheMirroredBody) {
  torch::manual_seed(5);
  const auto body_model = bodies::open_body();
  const bodies::TorchBody body(*body_model, torch::kDouble);
  const capture::Window a = window_at(3, 4.0f, 2.5f, false), b = window_at(3, 6.0f, -1.0f, true);
  const torch::Tensor s = frame_reflections({&a, &b});
  const auto rot = bodies::axis_angle_to_rotmat(0.6 * torch::randn({2, 3, 24, 3}, torch::kDouble));
  const auto zero = torch::zeros({6, body.num_betas()}, torch::kDouble);
  const auto sensor_joints = [&](const torch::Tensor& r) {
    return body.joints(r.reshape({6, 24, 3, 3}), zero).matmul(r_wb().transpose(0, 1)).reshape({2, 3, 24, 3});
  };
  const auto expected = mirror_joints(sensor_joints(rot), s);
  const auto got = sensor_joints(mirror_rotmats(rot, s));
  EXPECT_LT((got - expected).abs().max().item<double>(), 1e-6);
  // A real mirror image moves the joints.
  EXPECT_GT((got - sensor_joints(rot)).abs().max().item<double>(), 0.05);
}

// The level targets of the mirrored motion are the mirrored targets (TAD, the Bezier fit and the
// packing are equivariant under a reflection and a relabelling of the joints).
TEST(Mirror, MirroredTargetsAreTheTargetsOfTheMirroredMotion) {
  capture::SyntheticMotionOptions o;
  o.frames = 16;
  const capture::Trajectory motion = capture::synthetic_motion(o, 21, 3);
  ASSERT_EQ(motion.cols(), 72);
  capture::Trajectory mirrored(motion.rows(), motion.cols());
  for (int k = 0; k < 24; ++k) {
    const int from = bodies::kMirroredJoint[static_cast<size_t>(k)];
    mirrored.col(3 * k) = motion.col(3 * from);
    mirrored.col(3 * k + 1) = -motion.col(3 * from + 1);
    mirrored.col(3 * k + 2) = motion.col(3 * from + 2);
  }
  const capture::Window canonical = window_at(16, 5.0f, 0.0f, true);
  const torch::Tensor s = frame_reflections({&canonical});
  for (bool offsets : {false, true}) {
    capture::LevelSchedule schedule;
    schedule.frames = 16;
    schedule.handles_as_offsets = offsets;
    const capture::LevelBuilder builder(schedule);
    const auto targets = builder.targets(motion), expected = builder.targets(mirrored);
    ASSERT_EQ(targets.size(), expected.size());
    for (size_t l = 0; l < targets.size(); ++l) {
      auto as_tensor = [](const capture::Trajectory& t) {
        return torch::from_blob(const_cast<double*>(t.data()), {1, t.rows(), 24, 9}, torch::kDouble).clone();
      };
      const auto got = mirror_levels(as_tensor(targets[l]), s);
      EXPECT_LT((got - as_tensor(expected[l])).abs().max().item<double>(), 1e-9) << "level " << l << " offsets "
                                                                                  << offsets;
      EXPECT_TRUE(torch::allclose(mirror_levels(got, s), as_tensor(targets[l]), 1e-12, 1e-12));
    }
  }
}

}  // namespace
}  // namespace bml::capture_torch
