#pragma once
// Clamped cubic B-spline least squares over all frames (cf. SciPy make_lsq_spline): n_c control
// points on uniform knots over [0, T-1], end knots repeated degree + 1 times.
#include <Eigen/Core>

#include "one_channel_representation.hpp"

namespace bml::capture {

// Basis matrix (frames x controls) of the clamped uniform spline of degree min(3, controls - 1),
// by Cox-de Boor.
Eigen::MatrixXd bspline_basis(int frames, int controls);

class BsplineLeastSquares : public OneChannelRepresentation {
 public:
  std::string name() const override { return "bspline"; }
  // At least 4 control points (a cubic), at most one per frame.
  int units_for(int frames, int units) const override;
  Coded encode(const Trajectory& window, int units) const override;
  Trajectory decode(const Coded& coded) const override;
};

}  // namespace bml::capture
