#pragma once
// Resampling one frame's human points to exactly N points (method doc §10: 512 points per frame),
// by farthest-point sampling or by random draws with replacement (evaluation protocol §1,
// `npoints`, `sampling`). Coordinates are passed through unchanged, whatever their frame.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "bml/core/rng.hpp"

namespace bml::capture {

// One point per row: x, y, z.
using Points = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;

enum class SamplingMethod {
  kFarthest,  // FPS from index 0 (pointnet2_ops); deterministic, the stream is unused
  kRandom,    // N uniform draws with replacement (LiDARCap's np.random.choice(n, N))
};

struct SamplingOptions {
  int points = 512;  // N
  SamplingMethod method = SamplingMethod::kFarthest;
  // pointnet2_ops quirk: after index 0, points with |x|^2 <= 1e-3 are never picked by FPS.
  bool skip_near_origin = false;
};

struct SampledPoints {
  Points points;             // N x 3; all zeros when the frame had no points
  std::vector<int> indices;  // N source rows (empty when the frame had no points)
  bool empty = false;        // the frame had no points
};

// FPS indices (method doc §10): start at 0 with dist = 1e10, then repeatedly take the argmax (first
// on ties) of the running minimum squared distance to the chosen set. Returns min(count, rows)
// distinct indices, or fewer when every remaining point coincides with a chosen one (or, with
// skip_near_origin, lies near the origin).
std::vector<int> farthest_point_indices(const Points& points, int count, bool skip_near_origin = false);

// Exactly options.points rows. More points than N: FPS picks or N random draws. Fewer: FPS takes
// them all (FPS order) and repeats that order cyclically; random draws repeat naturally. No points:
// zeros and `empty`. Random draws come from `stream` only (cursor starts where it is).
SampledPoints sample_points(const Points& points, const SamplingOptions& options, Stream& stream);

}  // namespace bml::capture
