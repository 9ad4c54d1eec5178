#include "bml/sensors/calibration.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

#include "bml/core/limits.hpp"
#include "calibration_util.hpp"

namespace bml::sensors {
namespace detail {

std::string read_text(const std::filesystem::path& file, size_t max_bytes) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw InputError(file.string() + ": no such file");
  }
  check_file_size(file, max_bytes);
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot read");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void fail(const std::filesystem::path& file, const std::string& place, const std::string& what) {
  throw InputError(file.string() + ": " + place + ": " + what);
}

void finish(SensorModel& model, const std::filesystem::path& file) {
  model.source = file.string();
  model.validate();
}

}  // namespace detail

SensorModel load_calibration(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".json") return load_ouster_metadata(file);
  if (ext == ".yaml" || ext == ".yml") return load_velodyne_calibration(file);
  if (ext == ".csv") return load_hesai_calibration(file);
  throw InputError(file.string() +
                   ": unknown calibration type (expected Ouster .json, Velodyne .yaml or Hesai .csv)");
}

}  // namespace bml::sensors
