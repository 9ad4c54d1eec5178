#include "bml/sensors/beam_table.hpp"

#include <algorithm>
#include <numeric>

namespace bml::sensors {

BeamTable::BeamTable(std::vector<Beam> beams) : beams_(std::move(beams)) {
  assign_rings();
}

void BeamTable::assign_rings() {
  std::vector<size_t> order(beams_.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return beams_[a].elevation_rad > beams_[b].elevation_rad; });
  for (size_t r = 0; r < order.size(); ++r) beams_[order[r]].ring = static_cast<int>(r);
}

void BeamTable::set_divergence(double h_rad, double v_rad) {
  for (auto& b : beams_) {
    b.divergence_h_rad = h_rad;
    b.divergence_v_rad = v_rad;
  }
}

double BeamTable::min_elevation() const {
  double m = beams_.empty() ? 0.0 : beams_[0].elevation_rad;
  for (const auto& b : beams_) m = std::min(m, b.elevation_rad);
  return m;
}

double BeamTable::max_elevation() const {
  double m = beams_.empty() ? 0.0 : beams_[0].elevation_rad;
  for (const auto& b : beams_) m = std::max(m, b.elevation_rad);
  return m;
}

}  // namespace bml::sensors
