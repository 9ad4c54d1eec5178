#pragma once
// PCD files (binary_compressed, via PCL) with fields
// x y z intensity ring t label part instance, readable by pcl_viewer,
// CloudCompare and Open3D. Writes are atomic (temp file, then rename).
#include <bml/core/files.hpp>
#include <bml/dataset/point_cloud.hpp>
#include <filesystem>

namespace bml::dataset {

// Returns the size and SHA-256 of the bytes written. Not fsynced (FileSync::kNone).
FileRecord write_pcd(const std::filesystem::path& path, const PointCloud& cloud);
// Reads a PCD holding at least x y z; absent optional fields are zero (part: -1).
// InputError "file: what" for a malformed file.
PointCloud read_pcd(const std::filesystem::path& path);

}  // namespace bml::dataset
