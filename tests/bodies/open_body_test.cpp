#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <utility>

#include "bml/bodies/body_model.hpp"
#include "bml/bodies/shape_space.hpp"

namespace bml::bodies {
namespace {

double signed_volume(const Vertices& v, const Faces& f) {
  double vol = 0;
  for (Eigen::Index i = 0; i < f.rows(); ++i)
    vol += Eigen::Vector3d(v.row(f(i, 0)))
               .dot(Eigen::Vector3d(v.row(f(i, 1))).cross(Eigen::Vector3d(v.row(f(i, 2))))) /
           6.0;
  return vol;
}

class OpenBody : public ::testing::Test {
 protected:
  std::shared_ptr<const BodyModel> body = open_body();
  Eigen::VectorXd zero = Eigen::VectorXd::Zero(kNumBetas);
};

TEST_F(OpenBody, HasAHumanSizedMeshAndShapeSpace) {
  EXPECT_GE(body->num_vertices(), 5000);
  EXPECT_LE(body->num_vertices(), 15000);
  EXPECT_EQ(body->num_betas(), kNumBetas);
  EXPECT_EQ(body->name(), "open");
}

TEST_F(OpenBody, IsAClosedConsistentlyOrientedManifoldOfGenusZero) {
  const Faces& f = body->faces();
  std::map<std::pair<int, int>, int> directed;
  for (Eigen::Index i = 0; i < f.rows(); ++i)
    for (int e = 0; e < 3; ++e) ++directed[{f(i, e), f(i, (e + 1) % 3)}];
  size_t undirected = 0;
  for (const auto& [edge, n] : directed) {
    ASSERT_EQ(n, 1) << "edge " << edge.first << "-" << edge.second << " used twice in one direction";
    ASSERT_EQ(directed.count({edge.second, edge.first}), 1u)
        << "edge " << edge.first << "-" << edge.second << " has one face only";
    if (edge.first < edge.second) ++undirected;
  }
  std::set<int> used(f.data(), f.data() + f.size());
  EXPECT_EQ(int(used.size()), body->num_vertices());
  const long euler = long(body->num_vertices()) - long(undirected) + long(f.rows());
  EXPECT_EQ(euler, 2);
  // Counter-clockwise from outside: positive enclosed volume, about that of an adult.
  const double vol = signed_volume(body->rest_vertices(zero), f);
  EXPECT_GT(vol, 0.045);
  EXPECT_LT(vol, 0.095);
}

TEST_F(OpenBody, StandsInTPoseFacingForward) {
  const Vertices v = body->rest_vertices(zero);
  EXPECT_NEAR(stature(v), kMeanStature, 0.02);
  EXPECT_NEAR(v.col(1).minCoeff(), -0.95, 0.01);
  // Arms horizontal: fingertips at about shoulder height, span about the stature.
  const Joints j = body->rest_joints(zero);
  EXPECT_NEAR(v.col(0).maxCoeff() - v.col(0).minCoeff(), kMeanStature, 0.1);
  EXPECT_NEAR(j(joint_index("left_wrist"), 1), j(joint_index("left_shoulder"), 1), 0.02);
  // The nose and the toes point to +Z.
  EXPECT_GT(v.col(2).maxCoeff(), 0.1);
  EXPECT_LT(v.col(2).minCoeff(), -0.08);
  EXPECT_NEAR(j(0, 0), 0.0, 1e-6);
  EXPECT_NEAR(j(0, 1), 0.0, 1e-6);
}

TEST_F(OpenBody, JointsAreMirrorSymmetricAndOnTheRightSide) {
  const Joints j = body->rest_joints(zero);
  for (int k = 0; k < kNumJoints; ++k) {
    const std::string name(kJointNames[size_t(k)]);
    if (name.rfind("left_", 0) != 0) continue;
    const int r = joint_index("right_" + name.substr(5));
    EXPECT_GT(j(k, 0), 0.05) << name;
    EXPECT_NEAR(j(k, 0), -j(r, 0), 1e-6) << name;
    EXPECT_NEAR(j(k, 1), j(r, 1), 1e-6) << name;
  }
  EXPECT_GT(j(joint_index("head"), 1), j(joint_index("neck"), 1));
  EXPECT_LT(j(joint_index("left_ankle"), 1), j(joint_index("left_knee"), 1));
}

TEST_F(OpenBody, SkinWeightsAreSmoothSparseAndNormalised) {
  const SparseRows& w = body->weights();
  ASSERT_EQ(w.rows(), body->num_vertices());
  int blended = 0;
  for (Eigen::Index v = 0; v < w.rows(); ++v) {
    double sum = 0;
    int n = 0;
    for (SparseRows::InnerIterator it(w, v); it; ++it, ++n) {
      EXPECT_GT(it.value(), 0.0);
      sum += it.value();
    }
    EXPECT_GE(n, 1);
    EXPECT_LE(n, 4);
    EXPECT_NEAR(sum, 1.0, 1e-12);
    blended += n > 1;
  }
  // Smooth weights: a good share of vertices is shared between parts.
  EXPECT_GT(blended, body->num_vertices() / 5);
}

TEST_F(OpenBody, EveryPartIsPresentAndLiesAroundItsJoint) {
  const Vertices v = body->rest_vertices(zero);
  const Joints j = body->rest_joints(zero);
  std::vector<Eigen::Vector3d> sum(kNumJoints, Eigen::Vector3d::Zero());
  std::vector<int> count(kNumJoints, 0);
  for (int i = 0; i < body->num_vertices(); ++i) {
    const int p = body->parts()[size_t(i)];
    ASSERT_GE(p, 0);
    ASSERT_LT(p, kNumJoints);
    sum[size_t(p)] += v.row(i).transpose();
    ++count[size_t(p)];
  }
  for (int k = 0; k < kNumJoints; ++k) {
    ASSERT_GT(count[size_t(k)], 10) << kJointNames[size_t(k)];
    // The part's centre lies near its bone (joint to first child; the joint for leaves).
    const Eigen::Vector3d centre = sum[size_t(k)] / count[size_t(k)];
    const Eigen::Vector3d a = j.row(k).transpose();
    Eigen::Vector3d b = a;
    for (int c = kNumJoints - 1; c > k; --c)
      if (kParents[size_t(c)] == k) b = j.row(c).transpose();
    const double t = (b - a).squaredNorm() > 0
                         ? std::clamp((centre - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0)
                         : 0.0;
    EXPECT_LT((centre - (a + t * (b - a))).norm(), 0.1) << kJointNames[size_t(k)];
  }
}

TEST_F(OpenBody, JointRegressorFollowsTheSurface) {
  // Each joint is a weighted mean of surface vertices near it (weights sum to 1).
  const SparseRows& r = body->lbs().joint_regressor;
  const Vertices v = body->rest_vertices(zero);
  const Joints j = body->rest_joints(zero);
  for (int k = 0; k < kNumJoints; ++k) {
    double sum = 0;
    int n = 0;
    for (SparseRows::InnerIterator it(r, k); it; ++it, ++n) {
      sum += it.value();
      EXPECT_LT((v.row(it.col()) - j.row(k)).norm(), 0.25) << kJointNames[size_t(k)];
    }
    EXPECT_GE(n, 8) << kJointNames[size_t(k)];
    EXPECT_NEAR(sum, 1.0, 1e-9);
  }
  // Moving the surface moves the joints: a uniform shift shifts every joint.
  const Vertices shifted = v.rowwise() + Eigen::RowVector3d(0.1, 0.2, -0.3);
  const Joints js = regress_joints(body->lbs(), shifted);
  EXPECT_LT((js - (j.rowwise() + Eigen::RowVector3d(0.1, 0.2, -0.3))).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(LoadBody, ChoosesTheBodyBySpec) {
  EXPECT_EQ(load_body("open"), open_body());
  EXPECT_THROW(load_body("no-such-body.txt"), std::exception);
}

}  // namespace
}  // namespace bml::bodies
