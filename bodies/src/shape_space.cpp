#include "bml/bodies/shape_space.hpp"

#include <algorithm>

namespace bml::bodies {

Eigen::VectorXd sample_beta(Stream& stream) {
  Eigen::VectorXd beta(kNumBetas);
  for (int i = 0; i < kNumBetas; ++i) {
    const double lo = i == 0 ? -2.2 : -2.5;
    const double hi = 2.5;
    // Rejection keeps the truncated normal exact and the draw count deterministic per seed.
    double x = stream.normal();
    while (x < lo || x > hi) x = stream.normal();
    beta[i] = x;
  }
  return beta;
}

double stature(const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& rest_vertices) {
  if (rest_vertices.rows() == 0) return 0.0;
  return rest_vertices.col(1).maxCoeff() - rest_vertices.col(1).minCoeff();
}

}  // namespace bml::bodies
