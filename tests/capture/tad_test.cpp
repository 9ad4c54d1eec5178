#include "bml/capture/tad.hpp"

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <algorithm>
#include <cmath>

#include "bml/capture/synthetic_motion.hpp"

namespace bml::capture {
namespace {

Trajectory window(int frames, uint64_t index, int joints = 6) {
  SyntheticMotionOptions options;
  options.frames = frames;
  options.joints = joints;
  return synthetic_motion(options, 11, index);
}

Eigen::Vector3d unit_or_zero(const Eigen::Vector3d& v) {
  return v.norm() > 1e-6 ? Eigen::Vector3d(v / v.norm()) : Eigen::Vector3d::Zero();
}

// Arms (x, y) of segment i, joint k from a generic QR solve of the stacked 3(Q+1) x 2 system.
Eigen::Vector2d qr_arms(const BezierChain& fine, const std::vector<int>& anchors, int i, int k) {
  const double t0 = anchors[i], t1 = anchors[i + 1], h = t1 - t0;
  const int q = std::max(4, static_cast<int>(std::ceil(4 * h)));
  const Eigen::Vector3d d1 = unit_or_zero(knot_velocity(fine, anchors[i]).segment<3>(3 * k));
  const Eigen::Vector3d d2 = unit_or_zero(knot_velocity(fine, anchors[i + 1]).segment<3>(3 * k));
  const Eigen::Vector3d j0 = fine.anchors.row(anchors[i]).segment<3>(3 * k);
  const Eigen::Vector3d j1 = fine.anchors.row(anchors[i + 1]).segment<3>(3 * k);
  Eigen::MatrixXd a(3 * (q + 1), 2);
  Eigen::VectorXd r(3 * (q + 1));
  for (int m = 0; m <= q; ++m) {
    const double u = static_cast<double>(m) / q;
    const Eigen::Vector4d b = bernstein(u);
    const Eigen::Vector3d y = evaluate(fine, t0 + u * h).segment<3>(3 * k);
    a.block<3, 1>(3 * m, 0) = b[1] * d1;
    a.block<3, 1>(3 * m, 1) = -b[2] * d2;
    r.segment<3>(3 * m) = y - (b[0] + b[1]) * j0 - (b[2] + b[3]) * j1;
  }
  if (d1.isZero() || d2.isZero()) {
    // 1-D problem in the remaining arm.
    Eigen::Vector2d out = Eigen::Vector2d::Zero();
    const int col = d1.isZero() ? 1 : 0;
    if (!a.col(col).isZero()) out[col] = a.col(col).dot(r) / a.col(col).squaredNorm();
    return out;
  }
  return a.colPivHouseholderQr().solve(r);
}

// Arms of a TAD chain along its tangents.
Eigen::Vector2d chain_arms(const BezierChain& fine, const BezierChain& coarse,
                           const std::vector<int>& anchors, int i, int k) {
  const Eigen::Vector3d d1 = unit_or_zero(knot_velocity(fine, anchors[i]).segment<3>(3 * k));
  const Eigen::Vector3d d2 = unit_or_zero(knot_velocity(fine, anchors[i + 1]).segment<3>(3 * k));
  const Eigen::Vector3d x = (coarse.out_handles.row(i) - coarse.anchors.row(i)).segment<3>(3 * k);
  const Eigen::Vector3d y = (coarse.anchors.row(i + 1) - coarse.in_handles.row(i + 1)).segment<3>(3 * k);
  return {x.dot(d1), y.dot(d2)};
}

TEST(Tad, StrideAnchorsSnapTheLastAndNest) {
  EXPECT_EQ(stride_anchors(32, 8), (std::vector<int>{0, 8, 16, 31}));
  EXPECT_EQ(stride_anchors(32, 4).size(), 8u);
  EXPECT_EQ(stride_anchors(32, 4).back(), 31);
  EXPECT_EQ(stride_anchors(32, 2).size(), 16u);
  EXPECT_EQ(stride_anchors(32, 1).size(), 32u);
  EXPECT_EQ(stride_anchors(30, 4), (std::vector<int>{0, 4, 8, 12, 16, 20, 24, 29}));
  EXPECT_EQ(stride_anchors(5, 8), (std::vector<int>{0, 4}));
  EXPECT_EQ(stride_anchors(1, 4), (std::vector<int>{0}));
  for (int s : {8, 4, 2}) {
    const auto coarse = stride_anchors(32, s), finer = stride_anchors(32, s / 2);
    for (int a : coarse) EXPECT_NE(std::find(finer.begin(), finer.end(), a), finer.end());
  }
  EXPECT_EQ(count_anchors(32, 8), stride_anchors(32, 4));
  EXPECT_EQ(count_anchors(32, 22).size(), 22u);
  EXPECT_EQ(count_anchors(32, 22).back(), 31);
  EXPECT_EQ(count_anchors(32, 1).size(), 2u);
}

TEST(Tad, ClosedFormMatchesQrLeastSquares) {
  for (int frames : {32, 30, 16, 17}) {
    const Trajectory points = window(frames, frames);
    const BezierChain fine = fit_natural_chain(points);
    for (int stride : {2, 3, 4, 8}) {
      const std::vector<int> anchors = stride_anchors(frames, stride);
      const BezierChain coarse = tad_degrade(fine, anchors);
      ASSERT_EQ(coarse.size(), static_cast<int>(anchors.size()));
      for (size_t i = 0; i + 1 < anchors.size(); ++i) {
        for (int k = 0; k < 6; ++k) {
          const Eigen::Vector2d want = qr_arms(fine, anchors, static_cast<int>(i), k);
          const Eigen::Vector2d got = chain_arms(fine, coarse, anchors, static_cast<int>(i), k);
          EXPECT_NEAR(got[0], want[0], 1e-10) << "T=" << frames << " s=" << stride;
          EXPECT_NEAR(got[1], want[1], 1e-10) << "T=" << frames << " s=" << stride;
        }
      }
      // Handles lie on the fine tangents: G1 at the anchors.
      for (size_t i = 0; i < anchors.size(); ++i) {
        EXPECT_EQ(coarse.anchors.row(i), fine.anchors.row(anchors[i]));
      }
    }
  }
}

TEST(Tad, StrideOneReproducesTheFineChain) {
  const Trajectory points = window(32, 1);
  const BezierChain fine = fit_natural_chain(points);
  const BezierChain same = tad_degrade(fine, stride_anchors(32, 1));
  EXPECT_LT((same.in_handles - fine.in_handles).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((same.out_handles - fine.out_handles).cwiseAbs().maxCoeff(), 1e-12);
}

// A joint moving along one line: constant velocity for joint 0, accelerating for joint 1.
Trajectory straight_motion(int frames) {
  Trajectory points(frames, 6);
  const Eigen::RowVector3d dir = Eigen::RowVector3d(1.0, -2.0, 0.5).normalized();
  for (int t = 0; t < frames; ++t) {
    points.row(t).segment<3>(0) = Eigen::RowVector3d(0.1, 0.2, 1.0) + 0.03 * t * dir;
    points.row(t).segment<3>(3) = Eigen::RowVector3d(-0.4, 0.0, 0.9) + 0.002 * t * t * dir;
  }
  return points;
}

TEST(Tad, StraightLineMotionIsExactAndStaysOnTheLine) {
  const int frames = 32;
  const Trajectory points = straight_motion(frames);
  const BezierChain fine = fit_natural_chain(points);
  const Eigen::RowVector3d dir = Eigen::RowVector3d(1.0, -2.0, 0.5).normalized();
  for (int stride : {2, 4, 8}) {
    for (double ridge : {0.0, 1e-3}) {
      TadOptions options;
      options.ridge = ridge;
      TadStats stats;
      const BezierChain coarse = tad_degrade(fine, stride_anchors(frames, stride), options, &stats);
      EXPECT_EQ(stats.singular, 0);
      const Trajectory rec = sample_frames(coarse, frames);
      // Constant velocity: exact.
      EXPECT_LT((rec.leftCols(3) - points.leftCols(3)).cwiseAbs().maxCoeff(), 1e-12);
      // Accelerating: every point stays on the line.
      for (int t = 0; t < frames; ++t) {
        const Eigen::RowVector3d off = rec.row(t).segment<3>(3) - points.row(0).segment<3>(3);
        EXPECT_LT((off - off.dot(dir) * dir).norm(), 1e-12);
      }
    }
  }
}

TEST(Tad, FrameOnlySamplesAreSingularForStraightMotionAndFallBack) {
  const Trajectory points = straight_motion(32);
  TadOptions options;
  options.frame_samples_only = true;
  TadStats stats;
  const BezierChain coarse = tad_degrade(fit_natural_chain(points), stride_anchors(32, 2), options, &stats);
  EXPECT_GT(stats.singular, 0);
  // The Hermite fallback h|v|/3 is exact for constant velocity.
  EXPECT_LT((sample_frames(coarse, 32).leftCols(3) - points.leftCols(3)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Tad, StationaryJointsGiveZeroTangentsAndOneSidedArms) {
  const int frames = 32;
  Trajectory points = window(frames, 5, 2);
  // Joint 0 never moves; joint 1 rests for the first 9 frames, then moves.
  points.leftCols(3).rowwise() = Eigen::RowVector3d(0.3, 0.1, 1.2);
  for (int t = 0; t < frames; ++t) {
    const double s = t < 9 ? 0.0 : (t - 8) * (t - 8) * 0.001;
    points.row(t).segment<3>(3) = Eigen::RowVector3d(0.0, 0.0, 1.0) + s * Eigen::RowVector3d(1, 1, 0);
  }
  const BezierChain fine = fit_natural_chain(points);
  const std::vector<int> anchors = stride_anchors(frames, 4);
  TadStats stats;
  const BezierChain coarse = tad_degrade(fine, anchors, {}, &stats);
  EXPECT_GT(stats.zero_tangent, 0);
  const Trajectory rec = sample_frames(coarse, frames);
  EXPECT_LT((rec.leftCols(3) - points.leftCols(3)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_TRUE(rec.allFinite());
  for (size_t i = 0; i + 1 < anchors.size(); ++i) {
    const Eigen::Vector2d want = qr_arms(fine, anchors, static_cast<int>(i), 1);
    const Eigen::Vector2d got = chain_arms(fine, coarse, anchors, static_cast<int>(i), 1);
    EXPECT_NEAR(got[0], want[0], 1e-10) << "segment " << i;
    EXPECT_NEAR(got[1], want[1], 1e-10) << "segment " << i;
  }
}

TEST(Tad, NegativeArmsAreKeptOrClamped) {
  TadStats kept_stats, clamped_stats;
  TadOptions clamp;
  clamp.clamp_negative_arms = true;
  long negatives_after_clamp = 0;
  for (uint64_t index = 0; index < 20; ++index) {
    const BezierChain fine = fit_natural_chain(window(32, 100 + index));
    const std::vector<int> anchors = stride_anchors(32, 8);
    tad_degrade(fine, anchors, {}, &kept_stats);
    const BezierChain clamped = tad_degrade(fine, anchors, clamp, &clamped_stats);
    for (size_t i = 0; i + 1 < anchors.size(); ++i) {
      for (int k = 0; k < 6; ++k) {
        const Eigen::Vector2d arms = chain_arms(fine, clamped, anchors, static_cast<int>(i), k);
        negatives_after_clamp += (arms.array() < -1e-15).count();
      }
    }
  }
  EXPECT_GT(kept_stats.negative_arms, 0);
  EXPECT_EQ(kept_stats.negative_arms, clamped_stats.negative_arms);
  EXPECT_EQ(negatives_after_clamp, 0);
}

TEST(Tad, ShortLastSegmentAndTinyWindows) {
  // Anchors with a one-frame last segment, and windows of 2 and 3 frames.
  const Trajectory points = window(12, 9);
  const BezierChain fine = fit_natural_chain(points);
  const std::vector<int> anchors = {0, 5, 10, 11};
  const BezierChain coarse = tad_degrade(fine, anchors);
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector2d want = qr_arms(fine, anchors, 2, k);
    const Eigen::Vector2d got = chain_arms(fine, coarse, anchors, 2, k);
    EXPECT_NEAR(got[0], want[0], 1e-10);
    EXPECT_NEAR(got[1], want[1], 1e-10);
  }
  for (int frames : {2, 3}) {
    const Trajectory tiny = window(frames, 10);
    const BezierChain c = tad_degrade(fit_natural_chain(tiny), stride_anchors(frames, 4));
    const Trajectory rec = sample_frames(c, frames);
    EXPECT_LT((rec.row(0) - tiny.row(0)).norm(), 1e-15);
    EXPECT_LT((rec.row(frames - 1) - tiny.row(frames - 1)).norm(), 1e-15);
  }
}

TEST(Tad, DegradedChainBeatsTheNaturalSplineThroughTheAnchors) {
  double tad = 0.0, natural = 0.0;
  for (uint64_t index = 0; index < 10; ++index) {
    const Trajectory points = window(32, 200 + index);
    const std::vector<int> anchors = stride_anchors(32, 4);
    const BezierChain coarse = tad_degrade(fit_natural_chain(points), anchors);
    Eigen::VectorXd knots(anchors.size());
    Trajectory sub(anchors.size(), points.cols());
    for (size_t i = 0; i < anchors.size(); ++i) {
      knots[i] = anchors[i];
      sub.row(i) = points.row(anchors[i]);
    }
    tad += (sample_frames(coarse, 32) - points).norm();
    natural += (sample_frames(fit_natural_chain(knots, sub), 32) - points).norm();
  }
  EXPECT_LT(tad, natural);
}

}  // namespace
}  // namespace bml::capture
