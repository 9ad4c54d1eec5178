#include "bml/capture/bezier_chain.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

namespace bml::capture {

Eigen::VectorXd frame_knots(int count) {
  return Eigen::VectorXd::LinSpaced(count, 0.0, static_cast<double>(count - 1));
}

SegmentPoint locate(const Eigen::VectorXd& knots, double tau, Side side) {
  const int n = static_cast<int>(knots.size()) - 1;
  if (n < 1) return {0, 0.0};
  const double* begin = knots.data();
  const double* end = begin + knots.size();
  // Right side: last knot <= tau; left side: last knot < tau.
  const double* it =
      side == Side::kRight ? std::upper_bound(begin, end, tau) : std::lower_bound(begin, end, tau);
  int i = static_cast<int>(it - begin) - 1;
  i = std::clamp(i, 0, n - 1);
  return {i, (tau - knots[i]) / (knots[i + 1] - knots[i])};
}

Eigen::Vector4d bernstein(double u) {
  const double v = 1.0 - u;
  return {v * v * v, 3.0 * v * v * u, 3.0 * v * u * u, u * u * u};
}

Eigen::Vector4d bernstein_d1(double u) {
  const double v = 1.0 - u;
  return {-3.0 * v * v, 3.0 * v * (1.0 - 3.0 * u), 3.0 * u * (2.0 - 3.0 * u), 3.0 * u * u};
}

Eigen::Vector4d bernstein_d2(double u) {
  return {6.0 * (1.0 - u), 18.0 * u - 12.0, 6.0 - 18.0 * u, 6.0 * u};
}

namespace {

// Writes b(u)·Q_i scaled by 1/h^order into `out`.
template <class Row>
void evaluate_into(const BezierChain& chain, double tau, Derivative derivative, Side side, Row&& out) {
  if (chain.segments() == 0) {
    if (derivative == Derivative::kPosition) {
      out = chain.anchors.row(0);
    } else {
      out.setZero();
    }
    return;
  }
  const SegmentPoint at = locate(chain.knots, tau, side);
  const int i = at.segment;
  const double h = chain.knots[i + 1] - chain.knots[i];
  Eigen::Vector4d b;
  switch (derivative) {
    case Derivative::kPosition:
      b = bernstein(at.u);
      break;
    case Derivative::kVelocity:
      b = bernstein_d1(at.u) / h;
      break;
    case Derivative::kAcceleration:
      b = bernstein_d2(at.u) / (h * h);
      break;
  }
  out = b[0] * chain.anchors.row(i) + b[1] * chain.out_handles.row(i) + b[2] * chain.in_handles.row(i + 1) +
        b[3] * chain.anchors.row(i + 1);
}

}  // namespace

Eigen::RowVectorXd evaluate(const BezierChain& chain, double tau, Derivative derivative, Side side) {
  Eigen::RowVectorXd out(chain.coords());
  evaluate_into(chain, tau, derivative, side, out);
  return out;
}

Trajectory evaluate(const BezierChain& chain, const Eigen::VectorXd& taus, Derivative derivative, Side side) {
  Trajectory out(taus.size(), chain.coords());
  for (Eigen::Index k = 0; k < taus.size(); ++k) {
    evaluate_into(chain, taus[k], derivative, side, out.row(k));
  }
  return out;
}

Trajectory sample_frames(const BezierChain& chain, int frames) {
  return evaluate(chain, frame_knots(frames));
}

Eigen::RowVectorXd knot_velocity(const BezierChain& chain, int i) {
  const int n = chain.size() - 1;
  if (n < 1) return Eigen::RowVectorXd::Zero(chain.coords());
  const double h_in = i > 0 ? chain.knots[i] - chain.knots[i - 1] : chain.knots[1] - chain.knots[0];
  const double h_out = i < n ? chain.knots[i + 1] - chain.knots[i] : h_in;
  return (chain.out_handles.row(i) - chain.in_handles.row(i)) * (3.0 / (h_in + h_out));
}

BezierChain fit_natural_chain(const Eigen::VectorXd& knots, const Trajectory& points) {
  const int count = static_cast<int>(knots.size());
  if (count != points.rows() || count < 1) {
    throw std::invalid_argument("fit_natural_chain: " + std::to_string(count) + " knots for " +
                                std::to_string(points.rows()) + " points");
  }
  for (int i = 0; i + 1 < count; ++i) {
    if (!(knots[i + 1] > knots[i])) {
      throw std::invalid_argument("fit_natural_chain: knots not strictly increasing at index " +
                                  std::to_string(i + 1));
    }
  }
  BezierChain chain;
  chain.knots = knots;
  chain.anchors = points;
  const Eigen::Index coords = points.cols();
  const int n = count - 1;
  chain.in_handles.resize(count, coords);
  chain.out_handles.resize(count, coords);
  if (n == 0) {
    chain.in_handles = points;
    chain.out_handles = points;
    return chain;
  }

  // Knot velocities D from the tridiagonal system of doc §3 (rows a_i D_{i-1} + b_i D_i +
  // c_i D_{i+1} = d_i), by the Thomas algorithm for all columns at once: each right-hand side
  // is built and eliminated in one pass, kept in the out-handle rows until back substitution.
  std::vector<double> h(n), b(count), c(count);
  for (int i = 0; i < n; ++i) h[i] = knots[i + 1] - knots[i];
  Trajectory& d = chain.out_handles;
  b[0] = 2.0;
  c[0] = 1.0;
  d.row(0) = (3.0 / h[0]) * (points.row(1) - points.row(0));
  for (int i = 1; i <= n; ++i) {
    double a_i;
    if (i < n) {
      a_i = h[i];
      b[i] = 2.0 * (h[i - 1] + h[i]);
      c[i] = h[i - 1];
      d.row(i) = (3.0 * h[i] / h[i - 1]) * (points.row(i) - points.row(i - 1)) +
                 (3.0 * h[i - 1] / h[i]) * (points.row(i + 1) - points.row(i));
    } else {
      a_i = 1.0;
      b[i] = 2.0;
      d.row(i) = (3.0 / h[n - 1]) * (points.row(n) - points.row(n - 1));
    }
    const double w = a_i / b[i - 1];
    b[i] -= w * c[i - 1];
    d.row(i) -= w * d.row(i - 1);
  }

  // Back substitution, writing C_{i,1} = P_i - (h_{i-1}/3) D_i and C_{i,2} = P_i + (h_i/3) D_i;
  // the unused end handles repeat the adjacent span.
  d.row(n) /= b[n];
  for (int i = n; i >= 0; --i) {
    if (i < n) d.row(i) = (d.row(i) - c[i] * d.row(i + 1)) / b[i];
    if (i + 1 <= n) {
      // D_{i+1} is final: turn it into its handles.
      const double h_in = h[i];
      const double h_out = i + 1 < n ? h[i + 1] : h[i];
      chain.in_handles.row(i + 1) = points.row(i + 1) - (h_in / 3.0) * d.row(i + 1);
      d.row(i + 1) = points.row(i + 1) + (h_out / 3.0) * d.row(i + 1);
    }
  }
  chain.in_handles.row(0) = points.row(0) - (h[0] / 3.0) * d.row(0);
  d.row(0) = points.row(0) + (h[0] / 3.0) * d.row(0);
  return chain;
}

BezierChain fit_natural_chain(const Trajectory& frames) {
  return fit_natural_chain(frame_knots(static_cast<int>(frames.rows())), frames);
}

}  // namespace bml::capture
