#pragma once
// Helpers shared by the calibration readers (private).
#include <bml/core/error.hpp>
#include <bml/sensors/sensor_model.hpp>
#include <filesystem>
#include <string>

namespace bml::sensors::detail {

// Reads a whole file; InputError "<file>: cannot read" when missing or unreadable.
std::string read_text(const std::filesystem::path& file, size_t max_bytes = size_t{64} << 20);

// Throws InputError "<file>: <place>: <what>".
[[noreturn]] void fail(const std::filesystem::path& file, const std::string& place, const std::string& what);

// Runs model.validate() so its messages name the file.
void finish(SensorModel& model, const std::filesystem::path& file);

}  // namespace bml::sensors::detail
