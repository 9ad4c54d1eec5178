#include "bml/bodies/skinning.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "bml/bodies/body_model.hpp"
#include "bml/bodies/shape_space.hpp"
#include "bml/core/rng.hpp"

namespace bml::bodies {
namespace {

Pose random_pose(Stream& s, double scale) {
  Pose p;
  for (int i = 0; i < p.size(); ++i) p[i] = s.normal(0.0, scale);
  return p;
}

TEST(Skinning, AxisAngleRoundTrip) {
  Stream s(7, 0, "test");
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d aa(s.uniform(-2, 2), s.uniform(-2, 2), s.uniform(-2, 2));
    if (aa.norm() >= M_PI) continue;
    const Eigen::Matrix3d r = axis_angle_to_matrix(aa);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
    EXPECT_TRUE(matrix_to_axis_angle(r).isApprox(aa, 1e-9));
  }
  EXPECT_TRUE(axis_angle_to_matrix(Eigen::Vector3d::Zero()).isIdentity());
}

TEST(Skinning, ZeroPoseGivesTheRestMeshShiftedByTrans) {
  const auto body = open_body();
  const Eigen::VectorXd beta = Eigen::VectorXd::Zero(kNumBetas);
  const Eigen::Vector3d trans(0.5, -0.2, 1.0);
  const PosedBody posed = body->pose(beta, Pose::Zero(), trans);
  const Vertices rest = body->rest_vertices(beta);
  EXPECT_LT((posed.vertices - (rest.rowwise() + trans.transpose())).cwiseAbs().maxCoeff(), 1e-12);
  const Joints rj = body->rest_joints(beta);
  EXPECT_LT((posed.joints - (rj.rowwise() + trans.transpose())).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Skinning, ElbowRotationMovesTheForearmAboutTheElbow) {
  const auto body = open_body();
  const Eigen::VectorXd beta = Eigen::VectorXd::Zero(kNumBetas);
  const Joints rest = body->rest_joints(beta);
  Pose pose = Pose::Zero();
  const int elbow = joint_index("left_elbow"), wrist = joint_index("left_wrist");
  pose.segment<3>(3 * elbow) = Eigen::Vector3d(0, -M_PI / 2, 0);  // forearm to the front
  const Joints j = posed_joints(rest, pose, Eigen::Vector3d::Zero());
  const Eigen::Vector3d forearm = (j.row(wrist) - j.row(elbow)).transpose();
  const double len = (rest.row(wrist) - rest.row(elbow)).norm();
  EXPECT_NEAR(forearm.norm(), len, 1e-12);
  // +X turned by -90 deg about Y points to +Z.
  const Eigen::Vector3d rest_dir = (rest.row(wrist) - rest.row(elbow)).transpose().normalized();
  const Eigen::Vector3d expected = Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()) * rest_dir;
  EXPECT_TRUE(forearm.normalized().isApprox(expected, 1e-9));
  EXPECT_GT(forearm.z(), 0.9 * len);
  // Joints above the elbow do not move.
  for (int k : {0, 3, 6, 9, 13, 16}) EXPECT_TRUE(j.row(k).isApprox(rest.row(k)));
}

TEST(Skinning, BoneLengthsStayFixedUnderRandomPoses) {
  const auto body = open_body();
  Stream s(3, 0, "pose");
  const Eigen::VectorXd beta = sample_beta(s);
  const Joints rest = body->rest_joints(beta);
  for (int t = 0; t < 10; ++t) {
    const Joints j = posed_joints(rest, random_pose(s, 0.5), Eigen::Vector3d(s.normal(), 0, 0));
    for (int k = 1; k < kNumJoints; ++k) {
      const int p = kParents[size_t(k)];
      EXPECT_NEAR((j.row(k) - j.row(p)).norm(), (rest.row(k) - rest.row(p)).norm(), 1e-12);
    }
  }
}

TEST(Skinning, SkinnerMatchesTheDenseReference) {
  const auto body = open_body();
  Stream s(11, 0, "pose");
  const Eigen::VectorXd beta = sample_beta(s);
  const Pose pose = random_pose(s, 0.4);
  const Eigen::Vector3d trans(0.1, 0.9, -0.3);
  const Vertices fast = body->pose(beta, pose, trans).vertices;
  const Vertices ref = reference_lbs(body->lbs(), beta, pose, trans);
  EXPECT_LT((fast - ref).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Skinning, SequenceEqualsFrameByFrame) {
  const auto body = open_body();
  Stream s(5, 0, "seq");
  const Eigen::VectorXd beta = sample_beta(s);
  PoseSequence poses(8, 72);
  TransSequence trans(8, 3);
  for (int t = 0; t < 8; ++t) {
    poses.row(t) = random_pose(s, 0.3).transpose();
    trans.row(t) << s.normal(), s.normal(), s.normal();
  }
  const auto seq = body->pose_sequence(beta, poses, trans);
  ASSERT_EQ(seq.size(), 8u);
  for (int t = 0; t < 8; ++t) {
    const PosedBody one = body->pose(beta, poses.row(t).transpose(), trans.row(t).transpose());
    EXPECT_EQ((seq[size_t(t)].vertices - one.vertices).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((seq[size_t(t)].joints - one.joints).cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(Skinning, RejectsMismatchedSequenceAndOverlongBeta) {
  const auto body = open_body();
  const Eigen::VectorXd beta = Eigen::VectorXd::Zero(kNumBetas);
  EXPECT_THROW(body->pose_sequence(beta, PoseSequence::Zero(3, 72), TransSequence::Zero(2, 3)),
               std::exception);
  Eigen::VectorXd longer = Eigen::VectorXd::Zero(kNumBetas + 3);
  EXPECT_NO_THROW(body->rest_vertices(longer));
  longer[kNumBetas + 1] = 0.5;
  EXPECT_THROW(body->rest_vertices(longer), std::exception);
}

}  // namespace
}  // namespace bml::bodies
