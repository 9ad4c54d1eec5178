#pragma once
// Range images: rows = rings (top first), columns = azimuth, destaggered so a column is one
// azimuth for every row.
#include <bml/sensors/point_frame.hpp>
#include <bml/sensors/sensor_model.hpp>
#include <vector>

namespace bml::sensors {

struct RangeImage {
  int rows = 0;
  int cols = 0;
  // Range (m, 0 = no return), intensity and semantic class per pixel, row-major.
  std::vector<float> range;
  std::vector<float> intensity;
  std::vector<uint8_t> semantic;

  float at(int row, int col) const { return range[static_cast<size_t>(row) * cols + col]; }
};

// Fills the image with the first return of every (ring, column); destagger shifts each beam by
// the model's destagger_shift() so a column holds one azimuth.
RangeImage make_range_image(const PointFrame& frame, const SensorModel& model, bool destagger = true);

}  // namespace bml::sensors
