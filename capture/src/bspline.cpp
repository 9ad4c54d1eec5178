#include "bspline.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <vector>

namespace bml::capture {

Eigen::MatrixXd bspline_basis(int frames, int controls) {
  const int p = std::min(3, controls - 1);
  const double end = frames - 1;
  // Clamped knot vector: p + 1 zeros, controls - p - 1 uniform interior knots, p + 1 ends.
  std::vector<double> knots(controls + p + 1);
  const int interior = controls - p - 1;
  for (int i = 0; i <= p; ++i) {
    knots[i] = 0.0;
    knots[controls + i] = end;
  }
  for (int i = 1; i <= interior; ++i) knots[p + i] = end * i / (interior + 1);

  Eigen::MatrixXd basis = Eigen::MatrixXd::Zero(frames, controls);
  std::vector<double> n(p + 1), left(p + 1), right(p + 1);
  for (int t = 0; t < frames; ++t) {
    const double x = t;
    // Knot span: knots[span] <= x < knots[span + 1], the last span for x = end.
    int span = controls - 1;
    if (x < end) {
      span = static_cast<int>(std::upper_bound(knots.begin() + p, knots.begin() + controls + 1, x) -
                              knots.begin()) -
             1;
    }
    // Cox-de Boor recursion for the p + 1 non-zero bases (The NURBS Book, A2.2).
    n[0] = 1.0;
    for (int j = 1; j <= p; ++j) {
      left[j] = x - knots[span + 1 - j];
      right[j] = knots[span + j] - x;
      double saved = 0.0;
      for (int r = 0; r < j; ++r) {
        const double tmp = n[r] / (right[r + 1] + left[j - r]);
        n[r] = saved + right[r + 1] * tmp;
        saved = left[j - r] * tmp;
      }
      n[j] = saved;
    }
    for (int j = 0; j <= p; ++j) basis(t, span - p + j) = n[j];
  }
  return basis;
}

int BsplineLeastSquares::units_for(int frames, int units) const {
  return std::clamp(units, std::min(4, frames), frames);
}

Coded BsplineLeastSquares::encode(const Trajectory& window, int units) const {
  const int frames = static_cast<int>(window.rows());
  const Eigen::MatrixXd basis = bspline_basis(frames, units_for(frames, units));
  Coded coded;
  coded.frames = frames;
  coded.params = basis.householderQr().solve(Eigen::MatrixXd(window));
  return coded;
}

Trajectory BsplineLeastSquares::decode(const Coded& coded) const {
  return bspline_basis(coded.frames, static_cast<int>(coded.params.rows())) * coded.params;
}

}  // namespace bml::capture
