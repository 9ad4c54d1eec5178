#pragma once
// DCT truncation as in LTD: the first k coefficients of the orthonormal DCT-II per coordinate.
#include <Eigen/Core>

#include "one_channel_representation.hpp"

namespace bml::capture {

// Orthonormal DCT-II rows 0..k-1 over n samples: C[k,i] = w_k cos(pi (i + 1/2) k / n).
Eigen::MatrixXd dct_basis(int n, int k);

class DctTruncation : public OneChannelRepresentation {
 public:
  std::string name() const override { return "dct"; }
  int units_for(int frames, int units) const override;
  Coded encode(const Trajectory& window, int units) const override;
  Trajectory decode(const Coded& coded) const override;
};

}  // namespace bml::capture
