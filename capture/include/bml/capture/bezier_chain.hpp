#pragma once
// Cubic Bézier chains (method doc §2-3): evaluation of position, velocity and
// acceleration, and the natural C2 fine chain through every sample (Thomas algorithm).
#include <Eigen/Core>

#include "bml/capture/trajectory.hpp"

namespace bml::capture {

// A chain over knots t_0 < ... < t_n for C coordinates at once. Segment i is
// [P_i, C_{i,2}, C_{i+1,1}, P_{i+1}]; C_{i,1} is the in-handle, C_{i,2} the out-handle.
// The unused C_{0,1} and C_{n,2} continue the end tangents (J -/+ (h_adj/3) v).
struct BezierChain {
  Eigen::VectorXd knots;   // (n+1) times in frames
  Trajectory anchors;      // (n+1) x C: P_i
  Trajectory in_handles;   // (n+1) x C: C_{i,1}
  Trajectory out_handles;  // (n+1) x C: C_{i,2}

  int size() const { return static_cast<int>(knots.size()); }
  int segments() const { return size() > 0 ? size() - 1 : 0; }
  int coords() const { return static_cast<int>(anchors.cols()); }
};

enum class Derivative { kPosition = 0, kVelocity = 1, kAcceleration = 2 };

// Which segment a time exactly on an interior knot belongs to (chains may be only G1).
enum class Side { kRight, kLeft };

// Segment index (clamped to [0, n-1]) and local parameter u = (tau - t_i) / h_i.
struct SegmentPoint {
  int segment = 0;
  double u = 0.0;
};
SegmentPoint locate(const Eigen::VectorXd& knots, double tau, Side side = Side::kRight);

// Cubic Bernstein bases b, b' and b'' at u (doc §2).
Eigen::Vector4d bernstein(double u);
Eigen::Vector4d bernstein_d1(double u);
Eigen::Vector4d bernstein_d2(double u);

// Position, velocity (per frame) or acceleration (per frame^2) at tau.
Eigen::RowVectorXd evaluate(const BezierChain& chain, double tau,
                            Derivative derivative = Derivative::kPosition, Side side = Side::kRight);
// The same at many times, one row per time.
Trajectory evaluate(const BezierChain& chain, const Eigen::VectorXd& taus,
                    Derivative derivative = Derivative::kPosition, Side side = Side::kRight);
// Positions at the integer frames 0..frames-1.
Trajectory sample_frames(const BezierChain& chain, int frames);

// Velocity at knot i from its handles: (C_{i,2} - C_{i,1}) / ((h_i^- + h_i^+) / 3), one-sided
// lengths repeated at the ends. Exact for C1 chains.
Eigen::RowVectorXd knot_velocity(const BezierChain& chain, int i);

// The natural cubic spline through `points` at strictly increasing `knots` (C1, C2 at interior
// knots, zero acceleration at both ends), solved with the Thomas algorithm for all columns at
// once. One point gives zero velocity; two give a straight line.
BezierChain fit_natural_chain(const Eigen::VectorXd& knots, const Trajectory& points);
// The fine chain: uniform knots 0..T-1 through every frame.
BezierChain fit_natural_chain(const Trajectory& frames);

// Knots 0, 1, ..., count-1.
Eigen::VectorXd frame_knots(int count);

}  // namespace bml::capture
