#include "bml/dataset/kitti_io.hpp"

#include <cstring>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"

namespace bml::dataset {

void write_kitti_bin(const std::filesystem::path& path, const PointCloud& cloud) {
  cloud.validate(path.string());
  std::string bytes(cloud.size() * 16, '\0');
  for (size_t i = 0; i < cloud.size(); ++i) {
    const float v[4] = {cloud.x[i], cloud.y[i], cloud.z[i], cloud.intensity[i]};
    std::memcpy(bytes.data() + 16 * i, v, 16);
  }
  write_file_atomic(path, bytes);
}

PointCloud read_kitti_bin(const std::filesystem::path& path) {
  const std::string bytes = read_file(path);
  if (bytes.size() % 16 != 0)
    throw InputError(path.string() + ": size " + std::to_string(bytes.size()) +
                     " is not a multiple of 16 bytes");
  PointCloud c;
  c.resize(bytes.size() / 16);
  for (size_t i = 0; i < c.size(); ++i) {
    float v[4];
    std::memcpy(v, bytes.data() + 16 * i, 16);
    c.x[i] = v[0];
    c.y[i] = v[1];
    c.z[i] = v[2];
    c.intensity[i] = v[3];
  }
  c.validate(path.string());
  return c;
}

}  // namespace bml::dataset
