#pragma once
// Base of the competitors that store one 3-D point per unit and joint
// (keyframes, DCT coefficients, B-spline control points).
#include "bml/capture/representation.hpp"

namespace bml::capture {

class OneChannelRepresentation : public Representation {
 public:
  int channels() const final { return 1; }
  int stored_points(int frames, int units) const final { return units_for(frames, units); }
};

}  // namespace bml::capture
