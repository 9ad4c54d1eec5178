#include "dct.hpp"

#include <algorithm>
#include <cmath>

namespace bml::capture {

Eigen::MatrixXd dct_basis(int n, int k) {
  Eigen::MatrixXd c(k, n);
  for (int r = 0; r < k; ++r) {
    const double w = std::sqrt((r == 0 ? 1.0 : 2.0) / n);
    for (int i = 0; i < n; ++i) c(r, i) = w * std::cos(M_PI * (i + 0.5) * r / n);
  }
  return c;
}

int DctTruncation::units_for(int frames, int units) const {
  return std::clamp(units, 1, frames);
}

Coded DctTruncation::encode(const Trajectory& window, int units) const {
  const int frames = static_cast<int>(window.rows());
  Coded coded;
  coded.frames = frames;
  coded.params = dct_basis(frames, units_for(frames, units)) * window;
  return coded;
}

Trajectory DctTruncation::decode(const Coded& coded) const {
  return dct_basis(coded.frames, static_cast<int>(coded.params.rows())).transpose() * coded.params;
}

}  // namespace bml::capture
