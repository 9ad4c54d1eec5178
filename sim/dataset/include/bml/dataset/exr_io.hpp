#pragma once
// Range images as multi-channel OpenEXR (FLOAT channels range, intensity,
// label; rows = beams top to bottom, columns = azimuth, destaggered).
#include <filesystem>
#include <vector>

namespace bml::dataset {

struct RangeImageRecord {
  int rows = 0, cols = 0;
  std::vector<float> range, intensity, label;  // row-major, rows x cols; range 0 = no return
};

void write_range_exr(const std::filesystem::path& path, const RangeImageRecord& image);
RangeImageRecord read_range_exr(const std::filesystem::path& path);

}  // namespace bml::dataset
