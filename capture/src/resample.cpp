#include "bml/capture/resample.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace bml::capture {

namespace {

constexpr int kJ = 0;
constexpr int kIn = 1;
constexpr int kOut = 2;

// True when two knot times are the same up to rounding.
bool same_time(double a, double b) {
  return std::abs(a - b) <= 1e-12 * std::max(1.0, std::max(std::abs(a), std::abs(b)));
}

// Adds weights `b` on the control points (J_i, C_{i,2}, C_{i+1,1}, J_{i+1}) of segment i.
void scatter(Eigen::MatrixXd& w, int row, int i, const Eigen::Vector4d& b) {
  w(row, 3 * i + kJ) += b[0];
  w(row, 3 * i + kOut) += b[1];
  w(row, 3 * (i + 1) + kIn) += b[2];
  w(row, 3 * (i + 1) + kJ) += b[3];
}

}  // namespace

Eigen::MatrixXd resample_matrix(const Eigen::VectorXd& coarse_knots, const Eigen::VectorXd& target_knots) {
  const int mc = static_cast<int>(coarse_knots.size());
  const int mf = static_cast<int>(target_knots.size());
  if (mc < 2 || mf < 2) {
    throw std::invalid_argument("resample_matrix: need at least 2 coarse and 2 target knots, got " +
                                std::to_string(mc) + " and " + std::to_string(mf));
  }
  const int nc = mc - 1;
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(3 * mf, 3 * mc);
  for (int j = 0; j < mf; ++j) {
    const double tau = target_knots[j];
    const double h_minus = j > 0 ? tau - target_knots[j - 1] : target_knots[1] - target_knots[0];
    const double h_plus = j + 1 < mf ? target_knots[j + 1] - tau : h_minus;

    // Right-sided: position and out-handle from the segment starting at or before tau.
    const SegmentPoint right = locate(coarse_knots, tau, Side::kRight);
    const int i = right.segment;
    const double h = coarse_knots[i + 1] - coarse_knots[i];
    const Eigen::Vector4d b = bernstein(right.u);
    scatter(w, 3 * j + kJ, i, b);
    if (j + 1 == mf && same_time(tau, coarse_knots[nc])) {
      // Last knot on the coarse end: scale the coarse end arm.
      const double scale = h_plus / (coarse_knots[nc] - coarse_knots[nc - 1]);
      w(3 * j + kOut, 3 * nc + kJ) += 1.0 - scale;
      w(3 * j + kOut, 3 * nc + kOut) += scale;
    } else {
      scatter(w, 3 * j + kOut, i, b + (h_plus / (3.0 * h)) * bernstein_d1(right.u));
    }

    // Left-sided in-handle: from the segment ending at or after tau.
    if (j == 0 && same_time(tau, coarse_knots[0])) {
      const double scale = h_minus / (coarse_knots[1] - coarse_knots[0]);
      w(kIn, kJ) += 1.0 - scale;
      w(kIn, kIn) += scale;
    } else {
      const SegmentPoint left = locate(coarse_knots, tau, Side::kLeft);
      const double hl = coarse_knots[left.segment + 1] - coarse_knots[left.segment];
      scatter(w, 3 * j + kIn, left.segment,
              bernstein(left.u) - (h_minus / (3.0 * hl)) * bernstein_d1(left.u));
    }
  }
  return w;
}

Trajectory stack_points(const BezierChain& chain) {
  Trajectory stacked(3 * chain.size(), chain.coords());
  for (int i = 0; i < chain.size(); ++i) {
    stacked.row(3 * i + kJ) = chain.anchors.row(i);
    stacked.row(3 * i + kIn) = chain.in_handles.row(i);
    stacked.row(3 * i + kOut) = chain.out_handles.row(i);
  }
  return stacked;
}

BezierChain unstack_points(const Eigen::VectorXd& knots, const Trajectory& stacked) {
  const int count = static_cast<int>(knots.size());
  if (stacked.rows() != 3 * count) {
    throw std::invalid_argument("unstack_points: " + std::to_string(stacked.rows()) + " rows for " +
                                std::to_string(count) + " knots");
  }
  BezierChain chain;
  chain.knots = knots;
  chain.anchors.resize(count, stacked.cols());
  chain.in_handles.resize(count, stacked.cols());
  chain.out_handles.resize(count, stacked.cols());
  for (int i = 0; i < count; ++i) {
    chain.anchors.row(i) = stacked.row(3 * i + kJ);
    chain.in_handles.row(i) = stacked.row(3 * i + kIn);
    chain.out_handles.row(i) = stacked.row(3 * i + kOut);
  }
  return chain;
}

BezierChain resample(const BezierChain& coarse, const Eigen::MatrixXd& w,
                     const Eigen::VectorXd& target_knots) {
  if (w.cols() != 3 * coarse.size() || w.rows() != 3 * target_knots.size()) {
    throw std::invalid_argument("resample: W is " + std::to_string(w.rows()) + "x" +
                                std::to_string(w.cols()) + " for " + std::to_string(coarse.size()) + " -> " +
                                std::to_string(target_knots.size()) + " knots");
  }
  const Trajectory stacked = w * stack_points(coarse);
  return unstack_points(target_knots, stacked);
}

BezierChain resample(const BezierChain& coarse, const Eigen::VectorXd& target_knots) {
  return resample(coarse, resample_matrix(coarse.knots, target_knots), target_knots);
}

}  // namespace bml::capture
