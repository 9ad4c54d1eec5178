#include "bml/bodies/procedural_motion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "bml/core/error.hpp"

namespace {

using namespace bml::bodies;

struct FootStats {
  double penetration = 0.0;  // deepest sole below the ground (m, positive = below)
  double sliding = 0.0;      // largest drift of a planted foot (ball) within one contact
  double contact_gap = 0.0;  // highest sole while planted (m)
  double max_speed = 0.0;    // fastest joint (m/s)
  int contact_frames = 0;
};

FootStats foot_stats(const ProceduralMotion& m, const Joints& rest,
                     double foot_joint_height = kFootJointHeight) {
  FootStats s;
  const auto joints = clip_joints(m.clip, rest);
  const auto soles = sole_heights(joints, foot_clearance(rest, foot_joint_height));
  s.penetration = std::max(0.0, -soles.minCoeff());
  for (int side = 0; side < 2; ++side) {
    const int foot = 10 + side;
    Eigen::Vector3d anchor = Eigen::Vector3d::Zero();
    for (int t = 0; t < m.clip.frames(); ++t) {
      if (!m.contact(t, side)) continue;
      ++s.contact_frames;
      if (t == 0 || !m.contact(t - 1, side)) anchor = joints[t].row(foot).transpose();
      Eigen::Vector3d d = joints[t].row(foot).transpose() - anchor;
      d.y() = 0;
      s.sliding = std::max(s.sliding, d.norm());
      s.contact_gap = std::max(s.contact_gap, soles(t, side));
    }
  }
  for (int t = 1; t < m.clip.frames(); ++t)
    s.max_speed = std::max(s.max_speed, (joints[t] - joints[t - 1]).rowwise().norm().maxCoeff() * m.clip.fps);
  return s;
}

TEST(ProceduralMotion, FeetStayOnTheGroundForEveryAction) {
  const Joints rest = reference_rest_joints();
  for (int a = 0; a < kNumActions; ++a) {
    const Action action = static_cast<Action>(a);
    for (uint64_t seed : {1u, 2u, 3u}) {
      SCOPED_TRACE(std::string(action_name(action)) + " seed " + std::to_string(seed));
      ProceduralOptions o;
      o.actions = {Action::kIdle, action, Action::kWalk};
      o.duration = 9.0;
      const ProceduralMotion m = procedural_motion(o, seed, 0);
      ASSERT_EQ(m.clip.frames(), 271);
      const FootStats s = foot_stats(m, rest);
      EXPECT_LT(s.penetration, 0.01);
      EXPECT_LT(s.sliding, 0.02);
      EXPECT_LT(s.contact_gap, 0.01);
      EXPECT_GT(s.contact_frames, m.clip.frames() / 2);
      EXPECT_LT(s.max_speed, 15.0);
    }
  }
}

TEST(ProceduralMotion, DrawnSequencesOnEveryPathKeepFootPlants) {
  const Joints rest = reference_rest_joints();
  for (PathKind path : {PathKind::kStraight, PathKind::kCurved, PathKind::kRandomWalk}) {
    for (uint64_t index = 0; index < 4; ++index) {
      SCOPED_TRACE(std::string(path_name(path)) + " index " + std::to_string(index));
      ProceduralOptions o;
      o.path = path;
      o.duration = 20.0;
      o.fps = 20.0;
      const ProceduralMotion m = procedural_motion(o, 7, index);
      const FootStats s = foot_stats(m, rest);
      EXPECT_LT(s.penetration, 0.01);
      EXPECT_LT(s.sliding, 0.02);
      EXPECT_LT(s.max_speed, 15.0);
      // Random walks stay near their area.
      if (path == PathKind::kRandomWalk) {
        EXPECT_LT(m.clip.trans.leftCols<1>().cwiseAbs().maxCoeff(), 2.0 * o.area_radius);
      }
    }
  }
}

TEST(ProceduralMotion, PlantsHoldOnAnotherSkeleton) {
  // A shorter person (0.85 x) whose foot joints sit 2 cm above the sole.
  ProceduralOptions o;
  o.rest_joints = 0.85 * reference_rest_joints();
  o.foot_joint_height = 0.02;
  o.duration = 20.0;
  for (uint64_t index = 0; index < 3; ++index) {
    SCOPED_TRACE(index);
    const ProceduralMotion m = procedural_motion(o, 9, index);
    const FootStats s = foot_stats(m, o.rest_joints, o.foot_joint_height);
    EXPECT_LT(s.penetration, 0.01);
    EXPECT_LT(s.sliding, 0.02);
    EXPECT_LT(s.contact_gap, 0.01);
  }
}

TEST(ProceduralMotion, WalkingGoesWhereTheBodyFaces) {
  ProceduralOptions o;
  o.actions = {Action::kWalk};
  o.path = PathKind::kStraight;
  o.duration = 6.0;
  const ProceduralMotion m = procedural_motion(o, 11, 0);
  const auto& s = m.segments.front();
  const Eigen::Vector3d facing =
      axis_angle_to_matrix(m.clip.poses.row(0).head<3>().transpose()) * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d moved = (m.clip.trans.bottomRows<1>() - m.clip.trans.topRows<1>()).transpose();
  EXPECT_GT(moved.dot(facing.normalized()), 0.9 * moved.norm());
  // Average speed matches the drawn parameter (start from standing costs a little).
  EXPECT_NEAR(moved.norm() / m.clip.duration(), s.params.speed, 0.25 * s.params.speed);
  EXPECT_NEAR(s.params.step_length, s.params.speed / s.params.cadence, 1e-12);
}

TEST(ProceduralMotion, IsAPureFunctionOfOptionsSeedAndIndex) {
  ProceduralOptions o;
  o.duration = 8.0;
  const ProceduralMotion a = procedural_motion(o, 5, 3);
  const ProceduralMotion b = procedural_motion(o, 5, 3);
  const ProceduralMotion c = procedural_motion(o, 5, 4);
  EXPECT_EQ(a.clip.poses, b.clip.poses);
  EXPECT_EQ(a.clip.trans, b.clip.trans);
  EXPECT_NE(a.clip.poses, c.clip.poses);
}

TEST(ProceduralMotion, RefusesBadOptions) {
  ProceduralOptions o;
  o.fps = 0;
  EXPECT_THROW(procedural_motion(o, 0, 0), bml::InputError);
  o = ProceduralOptions{};
  o.duration = -1;
  EXPECT_THROW(procedural_motion(o, 0, 0), bml::InputError);
  EXPECT_THROW(parse_action("moonwalk"), bml::InputError);
  EXPECT_EQ(parse_action("sit_stand"), Action::kSitStand);
  EXPECT_EQ(parse_path("curved"), PathKind::kCurved);
}

}  // namespace
