#include "bezier_representations.hpp"

#include "bml/capture/bezier_chain.hpp"
#include "bml/capture/levels.hpp"

namespace bml::capture {

int BezierRepresentation::units_for(int frames, int units) const {
  return static_cast<int>(count_anchors(frames, units).size());
}

int BezierRepresentation::stored_points(int frames, int units) const {
  const int m = units_for(frames, units);
  return m > 1 ? 3 * m - 2 : 1;
}

Coded BezierRepresentation::encode(const Trajectory& window, int units) const {
  const int frames = static_cast<int>(window.rows());
  const std::vector<int> anchors = count_anchors(frames, units);
  BezierChain chain;
  if (tad_) {
    chain = tad_degrade(fit_natural_chain(window), anchors, options_);
  } else {
    Eigen::VectorXd knots(anchors.size());
    Trajectory points(anchors.size(), window.cols());
    for (size_t i = 0; i < anchors.size(); ++i) {
      knots[i] = anchors[i];
      points.row(i) = window.row(anchors[i]);
    }
    chain = fit_natural_chain(knots, points);
  }
  return {frames, chain.knots, pack_level(chain)};
}

Trajectory BezierRepresentation::decode(const Coded& coded) const {
  return sample_frames(unpack_level(coded.knots, coded.params), coded.frames);
}

}  // namespace bml::capture
