#pragma once
// The multi-level motion representation (method doc §5): per stride s, a TAD chain of the
// fine chain on the P1 anchors, packed as M_s x K x 9 = [anchor, in-handle, out-handle].
// Levels run coarse to fine; Resample maps each level onto the next one's knots.
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "bml/capture/bezier_chain.hpp"
#include "bml/capture/representation.hpp"
#include "bml/capture/tad.hpp"

namespace bml::capture {

// How a level's chain is fitted on its anchors (the representation ablation): TAD of the fine
// chain (the method), the natural spline through the anchors ("no TAD"), straight segments
// between them (linear keyframes, handles at the chord's thirds; the fine level too), or the
// window as DCT truncation (k = M coefficients) or cubic B-spline least squares (n_c = M control
// points, at least 4) reconstructs it with the level's budget M = its anchor count, carried in the
// level's chain: through the reconstruction at the anchors, tangent to it there (Hermite).
enum class CoarseFit { kTad, kNatural, kLinear, kDct, kBspline };

struct LevelSchedule {
  int frames = 32;
  std::vector<int> strides = {4, 2, 1};  // strictly decreasing; 8/16/32 tokens at T = 32
  bool handles_as_offsets = false;       // store [J, C_in - J, C_out - J] instead of points
  CoarseFit fit = CoarseFit::kTad;
  TadOptions tad;
};

// Builds the levels of one window; the TAD plans and Resample maps are precomputed once.
class LevelBuilder {
 public:
  explicit LevelBuilder(LevelSchedule schedule);

  // The chains of all levels, coarse first; stride 1 is the fine chain itself.
  std::vector<BezierChain> chains(const Trajectory& window, TadStats* stats = nullptr) const;
  // The packed targets M_l (M_l x 9K), coarse first.
  std::vector<Trajectory> targets(const Trajectory& window, TadStats* stats = nullptr) const;

  int levels() const { return static_cast<int>(schedule_.strides.size()); }
  const LevelSchedule& schedule() const { return schedule_; }
  // Anchor frames and knot times of level l.
  const std::vector<int>& anchor_frames(int level) const { return plans_[level].anchors(); }
  const Eigen::VectorXd& knots(int level) const { return knots_[level]; }
  // W from level l to level l + 1 (3 M_{l+1} x 3 M_l).
  const Eigen::MatrixXd& resample_to_next(int level) const { return resample_[level]; }

 private:
  LevelSchedule schedule_;
  std::vector<TadPlan> plans_;
  std::vector<Eigen::VectorXd> knots_;
  std::vector<Eigen::MatrixXd> resample_;
  std::shared_ptr<const Representation> coarse_;  // kDct, kBspline
};

// A chain as M x 9K: joint k in columns 9k + 3c + d with c = 0 anchor, 1 in-handle,
// 2 out-handle (as offsets from the anchor when `offsets`).
Trajectory pack_level(const BezierChain& chain, bool offsets = false);
BezierChain unpack_level(const Eigen::VectorXd& knots, const Trajectory& packed, bool offsets = false);
// Loss mask for packed targets (`mask_end_handles`): ones, except the unused first in-handle and
// last out-handle of every joint, which are zero.
Trajectory end_handle_mask(int anchors, int joints);
// Straight segments through `points` at `knots`, as a chain (handles at the chords' thirds; the
// unused end handles continue the end segments).
BezierChain linear_chain(const Eigen::VectorXd& knots, const Trajectory& points);
// The chain through `points` at `knots` with velocity (per frame) `velocity` at each knot: handles
// a third of the neighbouring segment along it (the end handles continue the end tangents).
BezierChain hermite_chain(const Eigen::VectorXd& knots, const Trajectory& points, const Trajectory& velocity);

}  // namespace bml::capture
