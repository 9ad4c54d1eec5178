#include "bml/bodies/heading.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "bml/bodies/procedural_motion.hpp"

namespace {

bml::bodies::MotionClip straight_walk(uint64_t index) {
  bml::bodies::ProceduralOptions o;
  o.duration = 3;
  o.path = bml::bodies::PathKind::kStraight;
  o.actions = {bml::bodies::Action::kWalk};
  return bml::bodies::procedural_motion(o, 11, index).clip;
}

// A straight walk set off forward travels along body +Z; turned by a quarter, along +X; every
// joint of every frame is the original's turned about the vertical through the rest pelvis.
TEST(Heading, TurnedClipTravelsAndPosesAsTheOriginalTurned) {
  const auto rest = bml::bodies::reference_rest_joints();
  for (uint64_t i = 0; i < 4; ++i) {
    const auto walk = straight_walk(i);
    const auto ahead = bml::bodies::setting_off_forward(walk);
    EXPECT_NEAR(bml::bodies::initial_heading(ahead), 0.0, 1e-9);
    const Eigen::RowVector3d d = ahead.trans.row(ahead.frames() - 1) - ahead.trans.row(0);
    EXPECT_GT(d.z(), 1.5) << "three seconds of walking";
    EXPECT_LT(std::abs(d.x()), 0.2 * d.z());

    const auto left = bml::bodies::turned(ahead, M_PI / 2);
    EXPECT_NEAR(bml::bodies::initial_heading(left), M_PI / 2, 1e-9);
    const double turn = bml::bodies::initial_heading(walk);
    const auto a = bml::bodies::clip_joints(walk, rest), b = bml::bodies::clip_joints(ahead, rest);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(-turn, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Vector3d c = rest.row(0).transpose();
    double worst = 0;
    for (size_t f = 0; f < a.size(); ++f)
      for (int k = 0; k < 24; ++k) {
        const Eigen::Vector3d expect = c + R * (a[f].row(k).transpose() - c);
        worst = std::max(worst, (expect - b[f].row(k).transpose()).norm());
      }
    EXPECT_LT(worst, 1e-9);
  }
}

// A clip that stays in place is headed by where its pelvis faces.
TEST(Heading, StandingClipIsHeadedByItsPelvis) {
  bml::bodies::MotionClip still;
  still.poses = bml::bodies::PoseSequence::Zero(10, 72);
  still.trans = bml::bodies::TransSequence::Zero(10, 3);
  for (int f = 0; f < 10; ++f) still.poses(f, 1) = 0.7;  // turned 0.7 rad about Y
  EXPECT_NEAR(bml::bodies::initial_heading(still), 0.7, 1e-9);
  EXPECT_NEAR(bml::bodies::initial_heading(bml::bodies::setting_off_forward(still)), 0.0, 1e-9);
}

}  // namespace
