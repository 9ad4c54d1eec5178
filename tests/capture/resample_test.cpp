#include "bml/capture/resample.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "bml/capture/synthetic_motion.hpp"
#include "bml/capture/tad.hpp"

namespace bml::capture {
namespace {

Eigen::VectorXd knots_of(const std::vector<int>& frames) {
  Eigen::VectorXd k(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) k[i] = frames[i];
  return k;
}

BezierChain tad_chain(int frames, int stride, uint64_t index) {
  SyntheticMotionOptions options;
  options.frames = frames;
  options.joints = 4;
  const Trajectory points = synthetic_motion(options, 3, index);
  return tad_degrade(fit_natural_chain(points), stride_anchors(frames, stride));
}

// Max difference of two chains' positions and one-sided velocities on a dense grid.
double curve_distance(const BezierChain& a, const BezierChain& b, double t_end) {
  double worst = 0.0;
  for (double t = 0.0; t <= t_end + 1e-12; t += 0.125) {
    for (Side side : {Side::kLeft, Side::kRight}) {
      worst = std::max(
          worst, (evaluate(a, t, Derivative::kPosition, side) - evaluate(b, t, Derivative::kPosition, side))
                     .cwiseAbs()
                     .maxCoeff());
      worst = std::max(
          worst, (evaluate(a, t, Derivative::kVelocity, side) - evaluate(b, t, Derivative::kVelocity, side))
                     .cwiseAbs()
                     .maxCoeff());
    }
  }
  return worst;
}

TEST(Resample, NestedKnotsReproduceTheCoarseCurve) {
  for (int frames : {32, 16, 30}) {
    for (auto [coarse, fine] : {std::pair{8, 4}, {4, 2}, {2, 1}, {8, 1}}) {
      const BezierChain c = tad_chain(frames, coarse, frames + coarse);
      const Eigen::VectorXd target = knots_of(stride_anchors(frames, fine));
      const BezierChain f = resample(c, target);
      EXPECT_LT(curve_distance(c, f, frames - 1), 1e-12) << frames << ": " << coarse << "->" << fine;
      // Coincident knots keep their anchors.
      for (int i = 0; i < c.size(); ++i) {
        const int j = static_cast<int>(std::find(target.data(), target.data() + target.size(), c.knots[i]) -
                                       target.data());
        ASSERT_LT(j, target.size());
        EXPECT_LT((f.anchors.row(j) - c.anchors.row(i)).cwiseAbs().maxCoeff(), 1e-14);
      }
      // Unused end handles scale the coarse end arms.
      const double scale0 = (target[1] - target[0]) / (c.knots[1] - c.knots[0]);
      EXPECT_LT((f.in_handles.row(0) - f.anchors.row(0) - scale0 * (c.in_handles.row(0) - c.anchors.row(0)))
                    .cwiseAbs()
                    .maxCoeff(),
                1e-14);
    }
  }
}

TEST(Resample, MatrixRowsReproduceConstantsAndNonNestedKnotsDiffer) {
  const Eigen::VectorXd coarse = knots_of(stride_anchors(32, 4));
  Eigen::VectorXd uniform = Eigen::VectorXd::LinSpaced(16, 0.0, 31.0);
  const Eigen::MatrixXd w = resample_matrix(coarse, uniform);
  ASSERT_EQ(w.rows(), 48);
  ASSERT_EQ(w.cols(), 24);
  // Affine invariance: every row sums to one.
  EXPECT_LT((w.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-13);
  // Real-valued uniform knots are not nested: the curve changes.
  const BezierChain c = tad_chain(32, 4, 77);
  EXPECT_GT(curve_distance(c, resample(c, uniform), 31.0), 1e-6);
}

TEST(Resample, StackingRoundTrips) {
  const BezierChain c = tad_chain(16, 4, 5);
  const BezierChain back = unstack_points(c.knots, stack_points(c));
  EXPECT_EQ(back.anchors, c.anchors);
  EXPECT_EQ(back.in_handles, c.in_handles);
  EXPECT_EQ(back.out_handles, c.out_handles);
  EXPECT_THROW(unstack_points(c.knots, stack_points(c).topRows(3)), std::invalid_argument);
}

}  // namespace
}  // namespace bml::capture
