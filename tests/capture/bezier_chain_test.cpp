#include "bml/capture/bezier_chain.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include "bml/capture/synthetic_motion.hpp"

namespace bml::capture {
namespace {

Trajectory window(int frames, uint64_t index) {
  SyntheticMotionOptions options;
  options.frames = frames;
  options.joints = 5;
  return synthetic_motion(options, 7, index);
}

// Checks interpolation, C1 and C2 at interior knots and zero end acceleration.
void expect_natural(const BezierChain& chain, const Trajectory& points, double tol) {
  const int n = chain.size() - 1;
  for (int i = 0; i <= n; ++i) {
    const double t = chain.knots[i];
    EXPECT_LT((evaluate(chain, t, Derivative::kPosition, Side::kRight) - points.row(i)).cwiseAbs().maxCoeff(),
              tol);
    EXPECT_LT((evaluate(chain, t, Derivative::kPosition, Side::kLeft) - points.row(i)).cwiseAbs().maxCoeff(),
              tol);
    if (i == 0 || i == n) continue;
    for (Derivative d : {Derivative::kVelocity, Derivative::kAcceleration}) {
      const Eigen::RowVectorXd left = evaluate(chain, t, d, Side::kLeft);
      const Eigen::RowVectorXd right = evaluate(chain, t, d, Side::kRight);
      EXPECT_LT((left - right).cwiseAbs().maxCoeff(), tol) << "knot " << i;
    }
  }
  EXPECT_LT(evaluate(chain, chain.knots[0], Derivative::kAcceleration).cwiseAbs().maxCoeff(), tol);
  EXPECT_LT(evaluate(chain, chain.knots[n], Derivative::kAcceleration, Side::kLeft).cwiseAbs().maxCoeff(),
            tol);
}

TEST(BezierChain, UniformFineChainInterpolatesAndIsC2WithNaturalEnds) {
  const Trajectory points = window(32, 0);
  const BezierChain chain = fit_natural_chain(points);
  ASSERT_EQ(chain.size(), 32);
  expect_natural(chain, points, 1e-12);
  EXPECT_LT((sample_frames(chain, 32) - points).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(BezierChain, NonUniformKnotsInterpolateAndAreC2) {
  const Trajectory points = window(9, 1);
  Eigen::VectorXd knots(9);
  knots << 0.0, 0.5, 2.0, 3.0, 3.25, 6.0, 7.5, 8.0, 11.0;
  expect_natural(fit_natural_chain(knots, points), points, 1e-11);
}

TEST(BezierChain, MatchesTheFirstControlPointForm) {
  // Doc §3 cross-check: p_i = C_{i,2} solves 2p0+p1 = J0+2J1, p_{i-1}+4p_i+p_{i+1} = 4J_i+2J_{i+1},
  // 2p_{n-2}+7p_{n-1} = 8J_{n-1}+J_n.
  const Trajectory j = window(12, 2);
  const int n = 11;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd rhs(n, j.cols());
  a(0, 0) = 2;
  a(0, 1) = 1;
  rhs.row(0) = j.row(0) + 2 * j.row(1);
  for (int i = 1; i < n - 1; ++i) {
    a(i, i - 1) = 1;
    a(i, i) = 4;
    a(i, i + 1) = 1;
    rhs.row(i) = 4 * j.row(i) + 2 * j.row(i + 1);
  }
  a(n - 1, n - 2) = 2;
  a(n - 1, n - 1) = 7;
  rhs.row(n - 1) = 8 * j.row(n - 1) + j.row(n);
  const Eigen::MatrixXd p = a.fullPivLu().solve(rhs);
  const BezierChain chain = fit_natural_chain(j);
  EXPECT_LT((chain.out_handles.topRows(n) - p).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LT((chain.in_handles.row(n) - 0.5 * (j.row(n) + p.row(n - 1))).cwiseAbs().maxCoeff(), 1e-13);
}

TEST(BezierChain, OneAndTwoPoints) {
  Trajectory one(1, 3);
  one << 1.0, 2.0, 3.0;
  const BezierChain single = fit_natural_chain(one);
  EXPECT_EQ(single.segments(), 0);
  EXPECT_EQ(evaluate(single, 0.0), one.row(0));
  EXPECT_EQ(evaluate(single, 0.0, Derivative::kVelocity).norm(), 0.0);

  Trajectory two(2, 3);
  two << 0.0, 0.0, 0.0, 3.0, -3.0, 6.0;
  const BezierChain line = fit_natural_chain(two);
  for (double t : {0.0, 0.25, 0.5, 1.0}) {
    EXPECT_LT((evaluate(line, t) - t * two.row(1)).norm(), 1e-15);
    EXPECT_LT((evaluate(line, t, Derivative::kVelocity) - two.row(1)).norm(), 1e-14);
  }
}

TEST(BezierChain, KnotVelocityIsTheFineVelocity) {
  const Trajectory points = window(16, 3);
  const BezierChain chain = fit_natural_chain(points);
  for (int i = 0; i < 16; ++i) {
    const Side side = i == 15 ? Side::kLeft : Side::kRight;
    EXPECT_LT(
        (knot_velocity(chain, i) - evaluate(chain, i, Derivative::kVelocity, side)).cwiseAbs().maxCoeff(),
        1e-12);
  }
}

TEST(BezierChain, LocatePicksTheSideAtKnots) {
  const Eigen::VectorXd knots = frame_knots(5);
  EXPECT_EQ(locate(knots, 2.0, Side::kRight).segment, 2);
  EXPECT_EQ(locate(knots, 2.0, Side::kRight).u, 0.0);
  EXPECT_EQ(locate(knots, 2.0, Side::kLeft).segment, 1);
  EXPECT_EQ(locate(knots, 2.0, Side::kLeft).u, 1.0);
  EXPECT_EQ(locate(knots, 4.0, Side::kRight).segment, 3);
  EXPECT_EQ(locate(knots, 0.0, Side::kLeft).segment, 0);
}

TEST(BezierChain, RejectsBadKnots) {
  Trajectory points = Trajectory::Zero(3, 3);
  Eigen::VectorXd knots(3);
  knots << 0.0, 1.0, 1.0;
  EXPECT_THROW(fit_natural_chain(knots, points), std::invalid_argument);
  EXPECT_THROW(fit_natural_chain(frame_knots(4), points), std::invalid_argument);
}

}  // namespace
}  // namespace bml::capture
