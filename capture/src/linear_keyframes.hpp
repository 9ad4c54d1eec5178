#pragma once
// Linear keyframes: the frames at the anchors, joined by straight segments (G0).
#include "one_channel_representation.hpp"

namespace bml::capture {

class LinearKeyframes : public OneChannelRepresentation {
 public:
  std::string name() const override { return "linear"; }
  int units_for(int frames, int units) const override;
  Coded encode(const Trajectory& window, int units) const override;
  Trajectory decode(const Coded& coded) const override;
};

}  // namespace bml::capture
