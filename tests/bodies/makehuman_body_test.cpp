// The optional sculpted body: MakeHuman's CC0 mesh from ../shared/data.
#include <gtest/gtest.h>

#include <algorithm>

#include "bml/bodies/body_model.hpp"
#include "bml/bodies/shape_space.hpp"
#include "bml/core/error.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace bml::bodies {
namespace {

// Mean distance from each vertex of a to the nearest vertex of b.
double mean_nearest(const Vertices& a, const Vertices& b) {
  double sum = 0;
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    sum += std::sqrt((b.rowwise() - a.row(i)).rowwise().squaredNorm().minCoeff());
  return sum / double(a.rows());
}

TEST(MakeHumanBody, LoadsOntoTheSmplTreeInTPose) {
  BML_REQUIRE_SHARED(dir, "body/makehuman");
  const auto body = load_makehuman(dir);
  EXPECT_EQ(body->num_vertices(), 13380);
  EXPECT_GT(body->num_faces(), 20000);
  EXPECT_EQ(body->num_betas(), 0);
  const Eigen::VectorXd none;
  const Vertices v = body->rest_vertices(none);
  const Joints j = body->rest_joints(none);
  EXPECT_GT(stature(v), 1.5);
  EXPECT_LT(stature(v), 2.0);
  EXPECT_LT(j.row(0).norm(), 1e-9);
  // T-pose: elbows and wrists level with the shoulders, left arm along +X.
  for (const char* side : {"left", "right"}) {
    const std::string s(side);
    const double shoulder = j(joint_index(s + "_shoulder"), 1);
    EXPECT_NEAR(j(joint_index(s + "_elbow"), 1), shoulder, 0.01) << side;
    EXPECT_NEAR(j(joint_index(s + "_wrist"), 1), shoulder, 0.01) << side;
  }
  EXPECT_GT(j(joint_index("left_wrist"), 0), 0.5);
  EXPECT_LT(j(joint_index("right_wrist"), 0), -0.5);
  EXPECT_GT(j(joint_index("head"), 1), j(joint_index("neck"), 1));
  // Every part is present and skin weights are normalised with at most 4 influences.
  std::vector<int> count(kNumJoints, 0);
  for (int p : body->parts()) ++count[size_t(p)];
  for (int k = 0; k < kNumJoints; ++k) EXPECT_GT(count[size_t(k)], 5) << kJointNames[size_t(k)];
  for (Eigen::Index i = 0; i < body->weights().rows(); ++i) {
    double sum = 0;
    int n = 0;
    for (SparseRows::InnerIterator it(body->weights(), i); it; ++it) sum += it.value(), ++n;
    ASSERT_LE(n, 4);
    ASSERT_NEAR(sum, 1.0, 1e-9);
  }
}

TEST(MakeHumanBody, PosesLikeAnySmplBodyAndResemblesTheOpenBody) {
  BML_REQUIRE_SHARED(dir, "body/makehuman");
  const auto mh = load_makehuman(dir);
  const Eigen::VectorXd none;
  Pose pose = Pose::Zero();
  pose.segment<3>(3 * joint_index("left_elbow")) = Eigen::Vector3d(0, -1.0, 0);
  const PosedBody posed = mh->pose(none, pose);
  const Joints rest = mh->rest_joints(none);
  const int e = joint_index("left_elbow"), w = joint_index("left_wrist");
  EXPECT_NEAR((posed.joints.row(w) - posed.joints.row(e)).norm(), (rest.row(w) - rest.row(e)).norm(), 1e-12);
  EXPECT_GT(posed.joints(w, 2), rest(w, 2) + 0.1);  // the forearm swings forward

  // Point statistics: scaled to the same stature and aligned at the pelvis,
  // the open body's surface lies close to the sculpted one.
  const auto open = open_body();
  const Vertices vo = open->rest_vertices(Eigen::VectorXd::Zero(kNumBetas));
  Vertices vm = mh->rest_vertices(none);
  vm *= stature(vo) / stature(vm);
  const double d = 0.5 * (mean_nearest(vo, vm) + mean_nearest(vm, vo));
  EXPECT_LT(d, 0.03) << "mean surface distance " << d << " m";
}

TEST(MakeHumanBody, RefusesAFolderWithoutTheMesh) {
  EXPECT_THROW(load_makehuman(test::scratch_dir()), InputError);
}

}  // namespace
}  // namespace bml::bodies
