#pragma once
// Import of real vendor calibrations into a SensorModel.
//
// Ouster metadata JSON (legacy flat layout and the current nested one), Velodyne ROS driver
// calibration YAML and Hesai angle-correction CSV. Every fault is an InputError with one line
// "<file>: <place>: <what is wrong>".
#include <bml/sensors/sensor_model.hpp>
#include <filesystem>

namespace bml::sensors {

SensorModel load_ouster_metadata(const std::filesystem::path& file);
SensorModel load_velodyne_calibration(const std::filesystem::path& file);
SensorModel load_hesai_calibration(const std::filesystem::path& file);
// Chooses the reader by extension: .json, .yaml/.yml, .csv.
SensorModel load_calibration(const std::filesystem::path& file);

}  // namespace bml::sensors
