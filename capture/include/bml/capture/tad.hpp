#pragma once
// Trajectory-Aware Degradation (method doc §4): a G1 Bézier chain on a subset of the fine
// chain's knots, with unit tangents taken from the fine curve and arm lengths fitted in closed
// form (2x2 least squares) to dense samples of the fine curve.
#include <Eigen/Core>
#include <vector>

#include "bml/capture/bezier_chain.hpp"

namespace bml::capture {

struct TadOptions {
  // Samples per coarse segment of span h: Q = max(4, samples_per_frame * h) (dense), or only
  // the frames inside the segment (Q = h), which is singular for straight motion at s = 2.
  bool frame_samples_only = false;
  int samples_per_frame = 4;
  // Ridge toward the Hermite arms h|v|/3, as a fraction of S11 (0 = exact least squares).
  double ridge = 0.0;
  // Negative arms: keep the exact least-squares value, or clamp to 0 and re-solve the other arm.
  bool clamp_negative_arms = false;
  // Fine velocities at or below this norm (per frame) give a zero tangent.
  double zero_tangent = 1e-6;
  // det < det_tolerance * S11 * S22 falls back to the Hermite arms.
  double det_tolerance = 1e-12;
};

// Counts of the degeneracy rules that fired, per (segment, joint).
struct TadStats {
  long solves = 0;
  long zero_tangent = 0;
  long singular = 0;
  long negative_arms = 0;
};

// P1 anchors for stride s over T frames: i*s for i < M-1 and T-1 last, M = max(2, ceil(T/s))
// (a single frame gives {0}). Knots of strides that divide each other nest.
std::vector<int> stride_anchors(int frames, int stride);
// `count` anchors over T frames: the P1 anchors of stride ceil(T/count) when that gives exactly
// `count`, otherwise round(i*(T-1)/(count-1)). count is clamped to [min(2,T), T].
std::vector<int> count_anchors(int frames, int count);

// TAD for one set of fine knots and anchor indices into them, with the sample bases and the
// sample-to-knot weights precomputed; degrade() is then cheap and reentrant.
class TadPlan {
 public:
  TadPlan(const Eigen::VectorXd& fine_knots, std::vector<int> anchors, const TadOptions& options = {});

  // The degraded chain on the anchor knots of `fine` (which must have the plan's knots).
  BezierChain degrade(const BezierChain& fine, TadStats* stats = nullptr) const;

  const std::vector<int>& anchors() const { return anchors_; }
  const TadOptions& options() const { return options_; }

 private:
  // One fine control point's weight in the residual moments R1 = sum b1 r, R2 = sum b2 r.
  struct Term {
    int source;  // 0 = anchors, 1 = out-handles, 2 = in-handles of the fine chain
    int knot;
    double w1;
    double w2;
  };
  struct Segment {
    int first;  // fine knot index of the start anchor
    int last;   // fine knot index of the end anchor
    double h;
    double s11, s22, s12;
    std::vector<Term> terms;
  };

  Eigen::VectorXd fine_knots_;
  std::vector<int> anchors_;
  TadOptions options_;
  std::vector<Segment> segments_;
};

// One-shot TAD of `fine` onto the fine knot indices `anchors`.
BezierChain tad_degrade(const BezierChain& fine, const std::vector<int>& anchors,
                        const TadOptions& options = {}, TadStats* stats = nullptr);

}  // namespace bml::capture
