#pragma once
// A complete sensor: beam table, scan pattern, range limits and the lidar-to-sensor mount.
#include <Eigen/Geometry>
#include <bml/sensors/beam_table.hpp>
#include <bml/sensors/scan_pattern.hpp>
#include <string>
#include <vector>

namespace bml::sensors {

struct SensorModel {
  std::string name;
  // Where the table came from: "builtin" or the calibration file path.
  std::string source = "builtin";
  BeamTable beams;
  ScanPattern pattern;
  double min_range_m = 0.5;
  double max_range_m = 120.0;
  // Range resolution of the output (0 = continuous).
  double range_quantum_m = 0.001;
  // 10 % Lambertian target range: sets the detection threshold of the SNR model.
  double range_at_10pct_m = 40.0;
  // Maps lidar-frame points (where the beams are defined) to the sensor frame.
  Eigen::Isometry3d lidar_to_sensor = Eigen::Isometry3d::Identity();
  // Vendor destagger shifts by beam, when the calibration gives them (else empty).
  std::vector<int> vendor_pixel_shift;

  // Column shift of each beam that destaggers the range image: the vendor's when given,
  // else from the azimuth offsets. The smallest shift is 0.
  std::vector<int> destagger_shift() const;
  std::vector<int> angle_destagger_shift() const;
  // Throws InputError("<source>: <what>") when the model is unusable.
  void validate() const;
};

}  // namespace bml::sensors
