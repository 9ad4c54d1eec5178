#include "linear_keyframes.hpp"

#include "bml/capture/bezier_chain.hpp"
#include "bml/capture/tad.hpp"

namespace bml::capture {

int LinearKeyframes::units_for(int frames, int units) const {
  return static_cast<int>(count_anchors(frames, units).size());
}

Coded LinearKeyframes::encode(const Trajectory& window, int units) const {
  const std::vector<int> anchors = count_anchors(static_cast<int>(window.rows()), units);
  Coded coded;
  coded.frames = static_cast<int>(window.rows());
  coded.knots.resize(anchors.size());
  coded.params.resize(anchors.size(), window.cols());
  for (size_t i = 0; i < anchors.size(); ++i) {
    coded.knots[i] = anchors[i];
    coded.params.row(i) = window.row(anchors[i]);
  }
  return coded;
}

Trajectory LinearKeyframes::decode(const Coded& coded) const {
  Trajectory out(coded.frames, coded.params.cols());
  for (int t = 0; t < coded.frames; ++t) {
    if (coded.knots.size() < 2) {
      out.row(t) = coded.params.row(0);
      continue;
    }
    const SegmentPoint at = locate(coded.knots, t);
    out.row(t) = (1.0 - at.u) * coded.params.row(at.segment) + at.u * coded.params.row(at.segment + 1);
  }
  return out;
}

}  // namespace bml::capture
