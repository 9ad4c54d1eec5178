#include "bml/eval/evaluate.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include <nlohmann/json.hpp>

#include "bml/bodies/body_model.hpp"
#include "bml/core/error.hpp"
#include "bml/core/npy.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace {

void write_joints(const std::filesystem::path& file, int frames, double offset) {
  std::vector<double> j(static_cast<size_t>(frames) * 72);
  for (size_t i = 0; i < j.size(); ++i) j[i] = 0.01 * static_cast<double>(i % 72);
  for (int t = 0; t < frames; ++t) j[static_cast<size_t>(t) * 72 + 3 * 4] += offset;  // left knee x
  bml::npy::save_npz(file, {{"joints", bml::npy::Array::from_double({size_t(frames), 24, 3}, j)},
                            {"fps", bml::npy::Array::from_double({}, {10.0})}});
}

// Adds three frames of poses, the root turned by `yaw` about the body's up axis, and zero betas.
void add_poses(const std::filesystem::path& file, double yaw) {
  std::vector<double> poses(3 * 72, 0.0);
  for (int f = 0; f < 3; ++f) poses[static_cast<size_t>(f) * 72 + 1] = yaw;
  auto a = bml::npy::load_npz(file);
  a["poses"] = bml::npy::Array::from_double({3, 72}, poses);
  a["betas"] = bml::npy::Array::from_double({10}, std::vector<double>(10, 0.0));
  bml::npy::save_npz(file, a);
}

TEST(Evaluate, ScoresNpzFilesAndWritesJson) {
  const auto dir = bml::test::scratch_dir();
  write_joints(dir / "gt.npz", 20, 0.0);
  write_joints(dir / "pred.npz", 20, 0.024);
  bml::eval::MetricOptions o;
  o.bootstrap_samples = 100;
  const auto r = bml::eval::evaluate_npz(dir / "pred.npz", dir / "gt.npz", o);
  EXPECT_NEAR(r.mpjpe_mm, 1.0, 1e-9);  // 24 mm on one joint of 24
  const auto j = nlohmann::json::parse(bml::eval::metrics_json(r, o));
  EXPECT_NEAR(j["mpjpe_mm"].get<double>(), 1.0, 1e-9);
  EXPECT_EQ(j["switches"]["root_align"], "joint0");
  EXPECT_EQ(j["per_joint_mm"].size(), 24u);
}

// MPVPE of a root turned by 90 degrees about the body's up axis against the rest pose: every vertex
// turns rigidly about the pelvis joint, |(R - I)(v - j0)| on average. Joints-only files have none.
TEST(Evaluate, MpvpeComparesTheMeshesOfBothPoses) {
  const auto dir = bml::test::scratch_dir();
  write_joints(dir / "gt.npz", 3, 0.0);
  write_joints(dir / "joints_only.npz", 3, 0.0);
  add_poses(dir / "gt.npz", 0.0);
  std::filesystem::copy_file(dir / "gt.npz", dir / "pred.npz");
  add_poses(dir / "pred.npz", M_PI / 2);
  bml::eval::MetricOptions o;
  o.bootstrap_samples = 0;
  const auto body = bml::bodies::load_body("open");
  const bml::bodies::Vertices v = body->rest_vertices(Eigen::VectorXd::Zero(10));
  const Eigen::RowVector3d j0 = body->rest_joints(Eigen::VectorXd::Zero(10)).row(0);
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  double expect = 0;
  for (Eigen::Index i = 0; i < v.rows(); ++i)
    expect += 1000.0 * ((turn - Eigen::Matrix3d::Identity()) * (v.row(i) - j0).transpose()).norm() / v.rows();
  const auto r = bml::eval::evaluate_npz(dir / "pred.npz", dir / "gt.npz", o);
  EXPECT_NEAR(r.mpvpe_mm, expect, 1e-6);
  EXPECT_GT(r.mpvpe_mm, 100.0);
  EXPECT_NEAR(bml::eval::evaluate_npz(dir / "gt.npz", dir / "gt.npz", o).mpvpe_mm, 0.0, 1e-12);
  EXPECT_LT(bml::eval::evaluate_npz(dir / "joints_only.npz", dir / "gt.npz", o).mpvpe_mm, 0.0);
  const auto j = nlohmann::json::parse(bml::eval::metrics_json(r, o));
  EXPECT_NEAR(j["mpvpe_mm"].get<double>(), expect, 1e-6);
  EXPECT_TRUE(nlohmann::json::parse(bml::eval::metrics_json(
                  bml::eval::evaluate_npz(dir / "joints_only.npz", dir / "gt.npz", o), o))["mpvpe_mm"]
                  .is_null());
}

// joints_from pose scores the joints of both sides' poses through the body at zero translation:
// a root turned by 90 degrees is the rigid turn of the rest joints about the pelvis, whatever the
// files' joints say. auto picks it when both sides carry poses, the files' joints otherwise.
TEST(Evaluate, JointsFromPoseScoresTheJointsOfBothPoses) {
  const auto dir = bml::test::scratch_dir();
  for (const char* name : {"gt.npz", "pred.npz", "joints_only.npz"}) write_joints(dir / name, 3, 0.0);
  add_poses(dir / "gt.npz", 0.0);
  add_poses(dir / "pred.npz", M_PI / 2);
  const auto body = bml::bodies::load_body("open");
  const bml::bodies::Joints rest = body->rest_joints(Eigen::VectorXd::Zero(10));
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  double expect = 0;
  for (int k = 0; k < 24; ++k)
    expect += 1000.0 * ((turn - Eigen::Matrix3d::Identity()) * (rest.row(k) - rest.row(0)).transpose()).norm() / 24;
  ASSERT_GT(expect, 100.0);

  bml::eval::MetricOptions o;
  o.bootstrap_samples = 0;
  o.joints_from = "joints";
  const auto files = bml::eval::evaluate_npz(dir / "pred.npz", dir / "gt.npz", o);
  EXPECT_NEAR(files.mpjpe_mm, 0.0, 1e-12);
  EXPECT_EQ(files.joints_from, "joints");
  for (const char* mode : {"pose", "auto"}) {
    o.joints_from = mode;
    const auto r = bml::eval::evaluate_npz(dir / "pred.npz", dir / "gt.npz", o);
    EXPECT_NEAR(r.mpjpe_mm, expect, 1e-6) << mode;
    EXPECT_EQ(r.joints_from, "pose") << mode;
    EXPECT_EQ(nlohmann::json::parse(bml::eval::metrics_json(r, o))["switches"]["joints_from"], "pose");
  }
  // A side without poses: auto falls back to the files' joints, pose is refused naming the file.
  o.joints_from = "auto";
  EXPECT_EQ(bml::eval::evaluate_npz(dir / "joints_only.npz", dir / "gt.npz", o).joints_from, "joints");
  o.joints_from = "pose";
  try {
    bml::eval::evaluate_npz(dir / "joints_only.npz", dir / "gt.npz", o);
    ADD_FAILURE() << "pose without poses accepted";
  } catch (const bml::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("joints_only.npz: joints_from pose needs poses"), std::string::npos)
        << e.what();
  }
}

TEST(Evaluate, RefusesMismatchedOrMalformedFiles) {
  const auto dir = bml::test::scratch_dir();
  write_joints(dir / "a.npz", 20, 0.0);
  write_joints(dir / "b.npz", 19, 0.0);
  bml::eval::MetricOptions o;
  EXPECT_THROW(bml::eval::evaluate_npz(dir / "a.npz", dir / "b.npz", o), bml::InputError);
  bml::npy::save_npz(dir / "c.npz",
                     {{"joints", bml::npy::Array::from_double({2, 23, 3}, std::vector<double>(138))}});
  EXPECT_THROW(bml::eval::load_npz_joints(dir / "c.npz"), bml::InputError);
  bml::npy::save_npz(dir / "d.npz",
                     {{"poses", bml::npy::Array::from_double({1, 72}, std::vector<double>(72))}});
  try {
    bml::eval::load_npz_joints(dir / "d.npz");
    FAIL();
  } catch (const bml::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("joints"), std::string::npos);
  }
}

}  // namespace
