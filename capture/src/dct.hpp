#pragma once
// DCT truncation as in LTD: the first k coefficients of the orthonormal DCT-II per coordinate.
#include <Eigen/Core>

#include "bml/capture/representation.hpp"

namespace bml::capture {

// Orthonormal DCT-II rows 0..k-1 over n samples: C[k,i] = w_k cos(pi (i + 1/2) k / n).
Eigen::MatrixXd dct_basis(int n, int k);

class DctTruncation : public Representation {
 public:
  std::string name() const override { return "dct"; }
  int channels() const override { return 1; }
  int units_for(int frames, int units) const override;
  int stored_points(int frames, int units) const override { return units_for(frames, units); }
  Coded encode(const Trajectory& window, int units) const override;
  Trajectory decode(const Coded& coded) const override;
};

}  // namespace bml::capture
