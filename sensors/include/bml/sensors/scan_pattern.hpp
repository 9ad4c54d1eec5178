#pragma once
// How a sensor sweeps its beams over one frame: a spinning head (columns per revolution at a
// rate) or a Risley-prism rosette (Livox-like, non-repetitive).
#include <Eigen/Core>
#include <vector>

namespace bml::sensors {

// One wedge prism of a Risley scanner: rotation rate and the deflection it adds.
struct RisleyPrism {
  double rate_hz = 0.0;
  double deflection_rad = 0.0;
  double phase_rad = 0.0;
};

// First-order Risley model: the beam deflection is the vector sum of the prisms' deflections,
// each turning at its own rate. For a "panoramic" scanner (Mid-360) the first prism is the
// spinning head and the others tilt the elevation.
struct RisleyPattern {
  std::vector<RisleyPrism> prisms;
  bool panoramic = false;
  // Elevation of the pattern's centre for panoramic scanners.
  double centre_elevation_rad = 0.0;
};

struct ScanPattern {
  enum class Kind { Spinning, Risley };
  Kind kind = Kind::Spinning;
  // Spinning: columns per revolution. Risley: firings per frame (one per emitter each).
  int columns = 1024;
  // Frames (revolutions) per second.
  double rate_hz = 10.0;
  // Spinning heads turn clockwise seen from above (+Z) on every modelled sensor.
  bool clockwise = true;
  RisleyPattern risley;

  double frame_period_s() const { return 1.0 / rate_hz; }
  double column_period_s() const { return 1.0 / (rate_hz * columns); }
};

}  // namespace bml::sensors
