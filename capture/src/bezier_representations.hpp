#pragma once
// Bézier chains on `units` anchors: TAD of the fine chain, or the natural spline through the
// anchors alone ("no TAD").
#include "bml/capture/representation.hpp"
#include "bml/capture/tad.hpp"

namespace bml::capture {

class BezierRepresentation : public Representation {
 public:
  explicit BezierRepresentation(bool tad, TadOptions options = {}) : tad_(tad), options_(options) {}
  std::string name() const override { return tad_ ? "bezier_tad" : "bezier_natural"; }
  int channels() const override { return 3; }
  int units_for(int frames, int units) const override;
  int stored_points(int frames, int units) const override;
  Coded encode(const Trajectory& window, int units) const override;
  Trajectory decode(const Coded& coded) const override;

 private:
  bool tad_;
  TadOptions options_;
};

}  // namespace bml::capture
