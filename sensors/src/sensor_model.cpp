#include "bml/sensors/sensor_model.hpp"

#include <algorithm>
#include <bml/core/error.hpp>
#include <cmath>

namespace bml::sensors {

std::vector<int> SensorModel::destagger_shift() const {
  if (vendor_pixel_shift.size() != beams.size() || vendor_pixel_shift.empty()) return angle_destagger_shift();
  std::vector<int> shift = vendor_pixel_shift;
  const int lo = *std::min_element(shift.begin(), shift.end());
  for (int& s : shift) s -= lo;
  return shift;
}

std::vector<int> SensorModel::angle_destagger_shift() const {
  // A beam aimed at offset a (ccw) fires at the azimuth of column c - a*W/(2*pi) when the head
  // turns clockwise; shift so the smallest shift is 0.
  std::vector<int> shift(beams.size(), 0);
  if (pattern.kind != ScanPattern::Kind::Spinning || beams.empty()) return shift;
  const double per_rad = pattern.columns / (2.0 * M_PI);
  const double sign = pattern.clockwise ? -1.0 : 1.0;
  for (size_t i = 0; i < beams.size(); ++i) {
    shift[i] = static_cast<int>(std::lround(sign * beams[i].azimuth_offset_rad * per_rad));
  }
  const int lo = *std::min_element(shift.begin(), shift.end());
  for (int& s : shift) s -= lo;
  return shift;
}

void SensorModel::validate() const {
  const std::string where = source == "builtin" ? "sensor '" + name + "'" : source;
  auto fail = [&](const std::string& what) { throw InputError(where + ": " + what); };
  if (beams.empty()) fail("no beams");
  if (beams.size() > 65535) fail("more than 65535 beams");
  if (!(pattern.columns > 0 && pattern.columns <= (1 << 22))) fail("columns must be in 1..4194304");
  if (!(pattern.rate_hz > 0.0 && pattern.rate_hz <= 1000.0)) fail("rate_hz must be in (0, 1000]");
  if (!(min_range_m >= 0.0 && max_range_m > min_range_m)) fail("need 0 <= min_range < max_range");
  if (!(range_quantum_m >= 0.0)) fail("range quantum must be >= 0");
  for (size_t i = 0; i < beams.size(); ++i) {
    const Beam& b = beams[i];
    const bool finite = std::isfinite(b.elevation_rad) && std::isfinite(b.azimuth_offset_rad) &&
                        b.origin_m.allFinite() && std::isfinite(b.time_offset_s);
    if (!finite) fail("beam " + std::to_string(i) + ": non-finite value");
    if (std::abs(b.elevation_rad) > M_PI / 2)
      fail("beam " + std::to_string(i) + ": elevation beyond +-90 deg");
    if (b.time_offset_s < 0.0 || b.time_offset_s >= pattern.frame_period_s()) {
      fail("beam " + std::to_string(i) + ": time offset outside the frame");
    }
  }
}

}  // namespace bml::sensors
