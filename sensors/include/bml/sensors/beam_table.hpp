#pragma once
// The per-beam table of a LiDAR: where each beam points, where it starts and when it fires.
//
// Conventions (sensor frame, Z-up, metres, seconds, radians):
// - elevation: angle above the XY plane.
// - azimuth offset: counter-clockwise about +Z, added to the column (head) azimuth.
// - origin: beam origin in the head frame at head azimuth 0; it turns with the head.
// - time offset: firing time after the start of the beam's column (or firing cycle).
// - divergence: full 1/e^2 angles, horizontal and vertical.
// - ring: row in the range image, 0 = highest elevation.
#include <Eigen/Core>
#include <vector>

namespace bml::sensors {

struct Beam {
  double elevation_rad = 0.0;
  double azimuth_offset_rad = 0.0;
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();
  double time_offset_s = 0.0;
  double divergence_h_rad = 0.0;
  double divergence_v_rad = 0.0;
  int ring = 0;
};

class BeamTable {
 public:
  BeamTable() = default;
  // Takes beams in the calibration's order and assigns rings by elevation.
  explicit BeamTable(std::vector<Beam> beams);

  size_t size() const { return beams_.size(); }
  bool empty() const { return beams_.empty(); }
  const Beam& operator[](size_t i) const { return beams_[i]; }
  Beam& operator[](size_t i) { return beams_[i]; }
  const std::vector<Beam>& beams() const { return beams_; }
  auto begin() const { return beams_.begin(); }
  auto end() const { return beams_.end(); }

  // Recomputes rings from elevations (stable: equal elevations keep table order).
  void assign_rings();
  // Sets one divergence for every beam.
  void set_divergence(double h_rad, double v_rad);
  // Lowest and highest elevation.
  double min_elevation() const;
  double max_elevation() const;

 private:
  std::vector<Beam> beams_;
};

}  // namespace bml::sensors
