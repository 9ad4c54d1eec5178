#pragma once
// KITTI velodyne .bin: float32 x, y, z, intensity per point, little-endian.
#include <bml/dataset/point_cloud.hpp>
#include <filesystem>

namespace bml::dataset {

void write_kitti_bin(const std::filesystem::path& path, const PointCloud& cloud);
PointCloud read_kitti_bin(const std::filesystem::path& path);

}  // namespace bml::dataset
