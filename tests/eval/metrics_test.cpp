#include "bml/eval/metrics.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "bml/core/error.hpp"
#include "bml/core/rng.hpp"

namespace {

using bml::eval::JointSequence;

// F frames of a random 24-joint skeleton moving along +x at `speed` m/frame.
JointSequence walking_skeleton(int frames, double speed = 0.0, uint64_t seed = 1) {
  bml::Stream s(seed, 0, "skeleton");
  JointSequence base(1, 72);
  for (int i = 0; i < 72; ++i) base(0, i) = s.uniform(-0.5, 0.5);
  JointSequence seq(frames, 72);
  for (int t = 0; t < frames; ++t) {
    seq.row(t) = base.row(0);
    for (int k = 0; k < 24; ++k) seq(t, 3 * k) += speed * t;
  }
  return seq;
}

TEST(Metrics, MpjpeOfOneDisplacedJoint) {
  const JointSequence gt = walking_skeleton(10, 0.05);
  JointSequence pred = gt;
  for (int t = 0; t < 10; ++t) {
    pred(t, 3 * 5 + 0) += 0.03;
    pred(t, 3 * 5 + 1) += 0.04;
  }
  bml::eval::MetricOptions o;
  o.bootstrap_samples = 0;
  const auto r = bml::eval::evaluate_joints(pred, gt, o);
  EXPECT_NEAR(r.mpjpe_mm, 50.0 / 24.0, 1e-9);
  EXPECT_NEAR(r.per_joint_mm[5], 50.0, 1e-9);
  EXPECT_NEAR(r.per_joint_mm[4], 0.0, 1e-12);
  EXPECT_EQ(r.frames, 10);
  EXPECT_EQ(r.joints, 24);
}

TEST(Metrics, RootAlignmentRemovesGlobalOffset) {
  const JointSequence gt = walking_skeleton(5);
  JointSequence pred = gt;
  for (int k = 0; k < 24; ++k) pred.col(3 * k + 2).array() += 0.7;
  bml::eval::MetricOptions o;
  o.bootstrap_samples = 0;
  EXPECT_NEAR(bml::eval::evaluate_joints(pred, gt, o).mpjpe_mm, 0.0, 1e-9);
  o.root_align = "hips_mean";
  EXPECT_NEAR(bml::eval::evaluate_joints(pred, gt, o).mpjpe_mm, 0.0, 1e-9);
  o.root_align = "none";
  EXPECT_NEAR(bml::eval::evaluate_joints(pred, gt, o).mpjpe_mm, 700.0, 1e-9);
}

TEST(Metrics, PaMpjpeIsZeroForASimilarityTransform) {
  const JointSequence gt = walking_skeleton(4);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  JointSequence pred = gt;
  for (int t = 0; t < 4; ++t)
    for (int k = 0; k < 24; ++k)
      pred.block<1, 3>(t, 3 * k) =
          (1.3 * R * gt.block<1, 3>(t, 3 * k).transpose() + Eigen::Vector3d(1, -2, 0.5)).transpose();
  bml::eval::MetricOptions o;
  o.bootstrap_samples = 0;
  const auto r = bml::eval::evaluate_joints(pred, gt, o);
  EXPECT_NEAR(r.pa_mpjpe_mm, 0.0, 1e-6);
  EXPECT_GT(r.mpjpe_mm, 10.0);
}

TEST(Metrics, PaMpjpeNeverExceedsRootAlignedError) {
  const JointSequence gt = walking_skeleton(6, 0.01, 2);
  JointSequence pred = gt + 0.05 * walking_skeleton(6, 0.0, 3);
  bml::eval::MetricOptions o;
  o.bootstrap_samples = 0;
  const auto r = bml::eval::evaluate_joints(pred, gt, o);
  EXPECT_LE(r.pa_mpjpe_mm, r.mpjpe_mm + 1e-9);
}

TEST(Metrics, PckAtTorsoFractions) {
  const JointSequence gt = walking_skeleton(3);
  JointSequence pred = gt;
  pred.col(3 * 7).array() += 0.2;  // 0.2 m: beyond 0.3 * 0.5127, within 0.5 * 0.5127
  bml::eval::MetricOptions o;
  o.bootstrap_samples = 0;
  const auto r = bml::eval::evaluate_joints(pred, gt, o);
  ASSERT_EQ(r.pck.size(), 2u);
  EXPECT_NEAR(r.pck[0], 23.0 / 24.0, 1e-12);
  EXPECT_NEAR(r.pck[1], 1.0, 1e-12);
}

TEST(Metrics, AccelErrorOfOneBumpedFrame) {
  const int F = 12;
  const JointSequence gt = walking_skeleton(F, 0.05);
  JointSequence pred = gt;
  pred(6, 3 * 9 + 1) += 0.01;  // second differences at frames 5, 6, 7: +d, -2d, +d
  bml::eval::MetricOptions o;
  o.bootstrap_samples = 0;
  o.fps = 10;
  const auto r = bml::eval::evaluate_joints(pred, gt, o);
  EXPECT_NEAR(r.accel_mm_frame2, 1000.0 * 4 * 0.01 / ((F - 2) * 24), 1e-9);
  EXPECT_NEAR(r.accel_m_s2, r.accel_mm_frame2 * 1e-3 * 100, 1e-12);
}

TEST(Metrics, JitterOfACubic) {
  JointSequence pred = JointSequence::Zero(8, 6);
  for (int t = 0; t < 8; ++t) pred(t, 3) = 0.001 * t * t * t;  // third difference 0.006 m/frame^3
  EXPECT_NEAR(bml::eval::jitter(pred, 10.0), 0.5 * 0.006 * 1000 / 100.0, 1e-9);
}

TEST(Metrics, Smpl15SelectsTheDocumentedJoints) {
  JointSequence s(1, 72);
  for (int k = 0; k < 24; ++k) s.block<1, 3>(0, 3 * k).setConstant(k);
  const JointSequence j15 = bml::eval::select_joints(s, "smpl15");
  ASSERT_EQ(j15.cols(), 45);
  EXPECT_EQ(j15(0, 3 * 3), 4.0);
  EXPECT_EQ(j15(0, 3 * 14), 21.0);
}

TEST(Metrics, BootstrapIsDeterministicAndBracketsTheMean) {
  Eigen::VectorXd v(50);
  bml::Stream s(3, 0, "values");
  for (int i = 0; i < 50; ++i) v[i] = s.normal(10, 2);
  const auto a = bml::eval::bootstrap_mean_ci(v, 500, 9), b = bml::eval::bootstrap_mean_ci(v, 500, 9);
  EXPECT_EQ(a.low, b.low);
  EXPECT_EQ(a.high, b.high);
  EXPECT_LT(a.low, v.mean());
  EXPECT_GT(a.high, v.mean());
  EXPECT_NEAR(a.high - a.low, 2 * 1.96 * 2 / std::sqrt(50.0), 0.5);
}

TEST(Metrics, ShapeMismatchAndNanAreInputErrors) {
  bml::eval::MetricOptions o;
  EXPECT_THROW(bml::eval::evaluate_joints(JointSequence::Zero(3, 72), JointSequence::Zero(4, 72), o),
               bml::InputError);
  JointSequence bad = JointSequence::Zero(3, 72);
  bad(1, 5) = std::nan("");
  EXPECT_THROW(bml::eval::evaluate_joints(bad, JointSequence::Zero(3, 72), o), bml::InputError);
}

TEST(Metrics, MpvpeIsMeanVertexDistance) {
  JointSequence a = JointSequence::Zero(2, 9), b = a;
  b(0, 0) = 0.003;
  b(1, 4) = 0.006;
  EXPECT_NEAR(bml::eval::mpvpe_mm(a, b), (1.0 + 2.0) / 2.0, 1e-12);
}

}  // namespace
