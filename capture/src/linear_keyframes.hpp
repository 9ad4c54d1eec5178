#pragma once
// Linear keyframes: the frames at the anchors, joined by straight segments (G0).
#include "bml/capture/representation.hpp"

namespace bml::capture {

class LinearKeyframes : public Representation {
 public:
  std::string name() const override { return "linear"; }
  int channels() const override { return 1; }
  int units_for(int frames, int units) const override;
  int stored_points(int frames, int units) const override { return units_for(frames, units); }
  Coded encode(const Trajectory& window, int units) const override;
  Trajectory decode(const Coded& coded) const override;
};

}  // namespace bml::capture
