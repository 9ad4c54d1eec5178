#pragma once
// One simulated LiDAR frame as structure-of-arrays: one entry per return.
#include <bml/sensors/triangle_mesh.hpp>
#include <cstdint>
#include <vector>

namespace bml::sensors {

struct PointFrame {
  // Point in the sensor frame at its firing time (as the sensor reports it), metres.
  std::vector<float> x, y, z;
  std::vector<float> intensity;     // rho*cos/R^2 (times atmospheric loss)
  std::vector<float> reflectivity;  // the surface's rho (range-compensated intensity)
  std::vector<uint16_t> ring;       // range image row (0 = top)
  std::vector<uint16_t> beam;       // index in the calibration's beam order
  std::vector<uint32_t> column;
  std::vector<double> t;  // firing time, s since frame start
  std::vector<uint8_t> return_index;
  std::vector<float> range;        // noisy range from the beam origin
  std::vector<float> clean_range;  // range before noise, bias and quantisation
  std::vector<float> cos_incidence;
  std::vector<uint8_t> semantic;  // SemanticClass
  std::vector<int32_t> instance;
  std::vector<int16_t> body_part;
  std::vector<int32_t> nearest_vertex;
  std::vector<int32_t> geometry;
  std::vector<uint32_t> primitive;
  std::vector<float> u, v;  // barycentrics of the hit triangle

  int columns = 0;  // of the sensor, for range images
  int rings = 0;

  size_t size() const { return x.size(); }
  void clear();
  void reserve(size_t n);
};

}  // namespace bml::sensors
