#pragma once
// Motion representations behind one interface, so the pipeline and the compression study can
// swap them (paper's representation ablation): Bézier + TAD, natural spline through the anchors,
// linear keyframes, DCT truncation (LTD) and clamped cubic B-spline least squares.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "bml/capture/trajectory.hpp"

namespace bml::capture {

// A window coded with `units` rows of `channels` 3-D points per joint: joint k in columns
// 3*channels*k + 3c + d (for Bézier: c = 0 anchor, 1 in-handle, 2 out-handle).
struct Coded {
  int frames = 0;
  Eigen::VectorXd knots;  // the units' frame times where they have one (anchors, keyframes)
  Trajectory params;      // units x (3 * channels * K)
};

class Representation {
 public:
  virtual ~Representation() = default;
  // "bezier_tad", "bezier_natural", "linear", "dct" or "bspline".
  virtual std::string name() const = 0;
  // 3-D points per unit and joint in Coded::params.
  virtual int channels() const = 0;
  // The units actually used for a request of `units` over `frames` (clamped to what fits).
  virtual int units_for(int frames, int units) const = 0;
  // 3-D points per joint that `units` units store (Bézier: 3M - 2).
  virtual int stored_points(int frames, int units) const = 0;
  virtual Coded encode(const Trajectory& window, int units) const = 0;
  // All frames 0..frames-1 of the coded window.
  virtual Trajectory decode(const Coded& coded) const = 0;

  Trajectory reconstruct(const Trajectory& window, int units) const { return decode(encode(window, units)); }
};

// The representation called `name`; throws std::invalid_argument naming the known ones.
std::unique_ptr<Representation> make_representation(std::string_view name);
// All names make_representation accepts.
std::vector<std::string> representation_names();

}  // namespace bml::capture
