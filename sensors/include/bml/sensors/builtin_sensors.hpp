#pragma once
// Built-in sensor presets: Ouster OS0/OS1/OS2, Velodyne, Hesai and Livox models.
//
// Names: "os0-32", "os1-64", "os2-128", ... (beams 32/64/128), optionally with a mode suffix
// "os1-128-2048x10"; "vlp-16", "vlp-32c", "hdl-32e", "hdl-64e", "vls-128", "pandar64",
// "pandar128", "avia", "mid-360". Names are case-insensitive.
#include <bml/sensors/sensor_model.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace bml::sensors {

// Every accepted name (modes not expanded).
std::vector<std::string> builtin_sensor_names();
bool is_builtin_sensor(std::string_view name);
// Throws InputError naming the unknown sensor and the known ones.
SensorModel builtin_sensor(std::string_view name);

}  // namespace bml::sensors
