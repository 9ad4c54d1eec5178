#include "bml/capture/window_augment.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "bml/bodies/body_model.hpp"
#include "bml/sim/generator.hpp"
#include "bml/testsupport/generated_dataset.hpp"
#include "bml/testsupport/window_checks.hpp"

namespace bml::capture {
namespace {
namespace fs = std::filesystem;

// Two sequences of 16 frames from the generator: real points, joints and poses.
const fs::path& dataset_dir() {
  static const fs::path dir = [] {
    sim::GeneratorConfig c = test::small_scenario(43, 2, 16, "vlp-16");
    c.dataset.val_fraction = 0;
    c.scene.subject.actions = {"walk"};
    return test::generated_dataset(c, "window_augment_dataset");
  }();
  return dir;
}

WindowOptions options() {
  WindowOptions o;
  o.frames = o.levels.frames = 16;
  o.stride = 16;
  o.sampling.points = 64;
  o.seed = 3;
  return o;
}

Eigen::Vector3d at(const std::vector<float>& v, size_t i) {
  return Eigen::Vector3d(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
}

TEST(WindowAugment, TurnsPointsJointsAndOffsetsAboutTheSensorAxis) {
  const WindowDataset d(dataset_dir(), options());
  const LevelBuilder levels(options().levels);
  const Window w = d.load(0);
  const double yaw = 0.7;
  const Window r = turned_about_sensor(w, yaw, levels);
  const Eigen::Matrix3d rz = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  ASSERT_EQ(r.points.size(), w.points.size());
  for (size_t i = 0; i < w.points.size() / 3; i += 37)
    EXPECT_LT((at(r.points, i) - rz * at(w.points, i)).norm(), 1e-5);
  for (size_t i = 0; i < w.joints.size() / 3; i += 11)
    EXPECT_LT((at(r.joints, i) - rz * at(w.joints, i)).norm(), 1e-5);
  for (size_t t = 0; t < 16; ++t) EXPECT_LT((at(r.offset, t) - rz * at(w.offset, t)).norm(), 1e-5);
  // The sensor-frame points (centred + offset) turn about the sensor itself.
  const Eigen::Vector3d sensor_w = at(w.points, 5) + at(w.offset, 0),
                        sensor_r = at(r.points, 5) + at(r.offset, 0);
  EXPECT_NEAR(sensor_r.norm(), sensor_w.norm(), 1e-4);
  EXPECT_NEAR(sensor_r.z(), sensor_w.z(), 1e-5);
  EXPECT_GT((sensor_r - sensor_w).norm(), 0.1);
  // What is not geometry stays.
  EXPECT_EQ(r.valid, w.valid);
  EXPECT_EQ(r.betas, w.betas);
  EXPECT_EQ(r.trans, w.trans);
  for (size_t i = 3; i < w.poses.size(); ++i) {
    if (i % 72 >= 3) {
      EXPECT_EQ(r.poses[i], w.poses[i]);
    }
  }
}

// FK of the turned poses (root sensor-aligned) rotated by R_wb is the turned skeleton.
TEST(WindowAugment, TurnedRootReproducesTheTurnedSkeleton) {
  const WindowDataset d(dataset_dir(), options());
  const LevelBuilder levels(options().levels);
  const auto body = bodies::open_body();
  for (size_t wi = 0; wi < d.size(); ++wi)
    test::expect_poses_reproduce_joints(
        turned_about_sensor(d.load(wi), -2.3 + 1.9 * static_cast<double>(wi), levels), *body,
        "window " + std::to_string(wi));
}

// The canonical-azimuth windows of real generated poses: FK of their roots is their turned skeleton.
TEST(WindowAugment, CanonicalAzimuthRootReproducesTheTurnedSkeleton) {
  WindowOptions o = options();
  o.canonical_azimuth = true;
  const WindowDataset d(dataset_dir(), o);
  const auto body = bodies::open_body();
  for (size_t wi = 0; wi < d.size(); ++wi)
    test::expect_poses_reproduce_joints(d.load(wi), *body, "canonical window " + std::to_string(wi));
}

TEST(WindowAugment, TargetsAreRebuiltFromTheTurnedJoints) {
  const WindowDataset d(dataset_dir(), options());
  const LevelBuilder levels(options().levels);
  const Window w = d.load(1);
  // No turn: the loader's targets again.
  const Window same = turned_about_sensor(w, 0.0, levels);
  ASSERT_EQ(same.targets.size(), w.targets.size());
  for (size_t l = 0; l < w.targets.size(); ++l)
    EXPECT_LT((same.targets[l] - w.targets[l]).cwiseAbs().maxCoeff(), 1e-6);
  // A turn: each packed point (anchor and both handles) of each joint turns with the joints.
  const double yaw = 1.3;
  const Window r = turned_about_sensor(w, yaw, levels);
  const Eigen::Matrix3d rz = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  double worst = 0;
  for (size_t l = 0; l < w.targets.size(); ++l)
    for (Eigen::Index m = 0; m < w.targets[l].rows(); ++m)
      for (Eigen::Index c = 0; c < w.targets[l].cols(); c += 3) {
        const Eigen::Vector3d a = w.targets[l].row(m).segment<3>(c).transpose();
        const Eigen::Vector3d b = r.targets[l].row(m).segment<3>(c).transpose();
        worst = std::max(worst, (b - rz * a).norm());
      }
  EXPECT_LT(worst, 1e-4);
  // Turning back restores the window.
  const Window back = turned_about_sensor(r, -yaw, levels);
  for (size_t i = 0; i < w.points.size() / 3; i += 13)
    EXPECT_LT((at(back.points, i) - at(w.points, i)).norm(), 1e-5);
  for (size_t i = 0; i < w.poses.size(); i += 72)
    EXPECT_LT((at(back.poses, i / 3) - at(w.poses, i / 3)).norm(), 1e-5);
}

TEST(WindowAugment, YawIsAPureFunctionOfSeedEpochAndWindow) {
  EXPECT_EQ(augment_yaw(7, 2, 11), augment_yaw(7, 2, 11));
  EXPECT_NE(augment_yaw(7, 2, 11), augment_yaw(7, 3, 11));
  EXPECT_NE(augment_yaw(7, 2, 11), augment_yaw(7, 2, 12));
  EXPECT_NE(augment_yaw(7, 2, 11), augment_yaw(8, 2, 11));
  double lo = 10, hi = -10, sum = 0;
  for (uint64_t w = 0; w < 2000; ++w) {
    const double y = augment_yaw(1, 0, w);
    ASSERT_GE(y, -M_PI);
    ASSERT_LT(y, M_PI);
    lo = std::min(lo, y);
    hi = std::max(hi, y);
    sum += y;
  }
  EXPECT_LT(lo, -3.0);
  EXPECT_GT(hi, 3.0);
  EXPECT_NEAR(sum / 2000, 0.0, 0.15);
}

TEST(WindowAugment, MirrorIsAPureFunctionOfSeedEpochAndWindowAndHalfTheTime) {
  int mirrored = 0, changed = 0;
  for (uint64_t w = 0; w < 2000; ++w) {
    ASSERT_EQ(augment_mirror(7, 2, w), augment_mirror(7, 2, w));
    mirrored += augment_mirror(7, 2, w) ? 1 : 0;
    changed += augment_mirror(7, 2, w) != augment_mirror(7, 3, w) ? 1 : 0;
  }
  EXPECT_NEAR(mirrored, 1000, 100);
  // Another epoch draws afresh: about half the windows change side.
  EXPECT_NEAR(changed, 1000, 100);
}

}  // namespace
}  // namespace bml::capture
