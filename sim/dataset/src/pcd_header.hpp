#pragma once
// Strict validation of a PCD file before PCL parses it (PCL's reader crashes
// on some malformed headers): header keys, field sizes and types, point
// counts, and that the data section holds what the header promises.
#include <filesystem>
#include <string>

namespace bml::dataset {

// Throws InputError "file: line N: what" / "file: what" on the first fault.
void check_pcd_file(const std::filesystem::path& path);

}  // namespace bml::dataset
