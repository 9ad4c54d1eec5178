#include "bml/bodies/motion_clip.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "bml/core/error.hpp"

namespace {

using namespace bml::bodies;

MotionClip two_frames() {
  MotionClip c;
  c.fps = 10;
  c.poses = PoseSequence::Zero(2, 72);
  c.trans = TransSequence::Zero(2, 3);
  c.poses(1, 3 * 4) = 1.0;  // left knee 1 rad about x
  c.trans(1, 2) = 0.5;
  return c;
}

std::string input_error(const MotionClip& c) {
  try {
    validate_clip(c, "clip");
  } catch (const bml::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(MotionClip, ValidateRefusesBrokenClips) {
  MotionClip c = two_frames();
  EXPECT_EQ(input_error(c), "");
  c.fps = 0.0;
  EXPECT_NE(input_error(c).find("clip: absurd frame rate"), std::string::npos);
  c = two_frames();
  c.trans = TransSequence::Zero(1, 3);
  EXPECT_EQ(input_error(c), "clip: 2 pose frames but 1 translation frames");
  c = two_frames();
  c.poses(1, 5) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(input_error(c), "clip: frame 1: non-finite pose or translation");
  c.poses = PoseSequence::Zero(0, 72);
  c.trans = TransSequence::Zero(0, 3);
  EXPECT_EQ(input_error(c), "clip: motion has no frames");
}

TEST(MotionClip, ResampleSlerpsRotationsAndLerpsTranslation) {
  const MotionClip c = two_frames();
  const MotionClip r = resample(c, 40.0);
  ASSERT_EQ(r.frames(), 5);
  EXPECT_EQ(r.fps, 40.0);
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(r.poses(i, 12), 0.25 * i, 1e-12);
    EXPECT_NEAR(r.trans(i, 2), 0.125 * i, 1e-12);
  }
  EXPECT_THROW(resample(c, -1.0), bml::InputError);
  const MotionClip one = slice(c, 1, 1);
  EXPECT_EQ(one.frames(), 1);
  EXPECT_EQ(resample(one, 30.0).frames(), 1);
  EXPECT_THROW(slice(c, 1, 2), bml::InputError);
}

TEST(MotionClip, JointsAndSolesOfTheRestPose) {
  MotionClip c = two_frames();
  const Joints rest = reference_rest_joints();
  const auto j = clip_joints(c, rest);
  EXPECT_LT((j[0] - rest).cwiseAbs().maxCoeff(), 1e-12);
  // The bent knee keeps the shin length.
  EXPECT_NEAR((j[1].row(7) - j[1].row(4)).norm(), (rest.row(7) - rest.row(4)).norm(), 1e-12);
  // Standing in the rest pose on a ground at the (mean) sole: both soles within the
  // few-mm left/right asymmetry of the rest skeleton.
  const FootClearance fc = foot_clearance(rest);
  c.trans.setZero();
  c.trans.col(1).setConstant(-(0.5 * (rest(10, 1) + rest(11, 1)) - kFootJointHeight));
  c.poses.setZero();
  const auto soles = sole_heights(clip_joints(c, rest), fc);
  EXPECT_LT(soles.cwiseAbs().maxCoeff(), 2e-3);
  // A mesh whose lowest vertex is 4 cm under the mean foot joint.
  Vertices mesh(2, 3);
  mesh << 0, 0.5 * (rest(10, 1) + rest(11, 1)) - 0.04, 0, 0, 0.3, 0;
  EXPECT_NEAR(foot_joint_height(rest, mesh), 0.04, 1e-12);
}

}  // namespace
