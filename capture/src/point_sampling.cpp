#include "bml/capture/point_sampling.hpp"

#include <stdexcept>
#include <string>

namespace bml::capture {

std::vector<int> farthest_point_indices(const Points& points, int count, bool skip_near_origin) {
  const int n = static_cast<int>(points.rows());
  std::vector<int> picked;
  if (n == 0 || count <= 0) return picked;
  const int target = std::min(count, n);
  picked.reserve(static_cast<size_t>(target));
  std::vector<float> dist(static_cast<size_t>(n), 1e10f);
  int last = 0;
  picked.push_back(0);
  while (static_cast<int>(picked.size()) < target) {
    const float lx = points(last, 0), ly = points(last, 1), lz = points(last, 2);
    int best = -1;
    float best_d = -1.0f;
    for (int k = 0; k < n; ++k) {
      const float x = points(k, 0), y = points(k, 1), z = points(k, 2);
      if (skip_near_origin && x * x + y * y + z * z <= 1e-3f) continue;
      const float dx = x - lx, dy = y - ly, dz = z - lz;
      const float d = std::min(dist[k], dx * dx + dy * dy + dz * dz);
      dist[k] = d;
      if (d > best_d) {
        best_d = d;
        best = k;
      }
    }
    // Every remaining candidate is already chosen (distance 0) or skipped.
    if (best < 0 || best_d <= 0.0f) break;
    picked.push_back(best);
    last = best;
  }
  return picked;
}

SampledPoints sample_points(const Points& points, const SamplingOptions& options, Stream& stream) {
  if (options.points <= 0)
    throw std::invalid_argument("sample_points: points must be positive, got " +
                                std::to_string(options.points));
  SampledPoints out;
  const int n = static_cast<int>(points.rows());
  const int want = options.points;
  out.points = Points::Zero(want, 3);
  if (n == 0) {
    out.empty = true;
    return out;
  }
  if (options.method == SamplingMethod::kRandom) {
    out.indices.resize(static_cast<size_t>(want));
    for (int i = 0; i < want; ++i) out.indices[i] = static_cast<int>(stream.below(static_cast<uint64_t>(n)));
  } else {
    const std::vector<int> order = farthest_point_indices(points, want, options.skip_near_origin);
    out.indices.resize(static_cast<size_t>(want));
    for (int i = 0; i < want; ++i) out.indices[i] = order[static_cast<size_t>(i) % order.size()];
  }
  for (int i = 0; i < want; ++i) out.points.row(i) = points.row(out.indices[i]);
  return out;
}

}  // namespace bml::capture
