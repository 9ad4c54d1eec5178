#pragma once
// The sensor section of a config: which sensor, which mode, how it is mounted and its noise.
#include <bml/core/config.hpp>
#include <bml/sensors/noise_model.hpp>
#include <bml/sensors/sensor_model.hpp>
#include <string>
#include <vector>

namespace bml::sensors {

struct SensorSpec {
  // Built-in name or calibration file (.json, .yaml, .csv).
  std::string model = "os1-128";
  // 0 = the model's own value.
  int columns = 0;
  double rate_hz = 0.0;
  double min_range_m = 0.0;
  double max_range_m = 0.0;
  // Mount in the world at t = 0: xyz (m) and roll, pitch, yaw (deg).
  std::vector<double> position_m = {0.0, 0.0, 1.5};
  std::vector<double> rpy_deg = {0.0, 0.0, 0.0};
  NoiseConfig noise;

  template <class V>
  void visit(V& v) {
    v.field("model", model, cfg::doc("built-in sensor name or calibration file").needed());
    v.field("columns", columns, cfg::doc("columns per revolution (0 = the model's)").range(0, 16384));
    v.field("rate_hz", rate_hz, cfg::doc("frames per second (0 = the model's)").in("Hz").range(0, 100));
    v.field("min_range_m", min_range_m, cfg::doc("minimum range (0 = the model's)").in("m").at_least(0));
    v.field("max_range_m", max_range_m, cfg::doc("maximum range (0 = the model's)").in("m").at_least(0));
    v.field("position_m", position_m, cfg::doc("mount position x, y, z").in("m"));
    v.field("rpy_deg", rpy_deg, cfg::doc("mount roll, pitch, yaw").in("deg"));
    v.section("noise", noise, "noise and artefacts");
  }
};

// Loads the model (built-in or file) and applies the spec's overrides.
SensorModel resolve_sensor(const SensorSpec& spec);
// Built-in name or calibration file, without overrides.
SensorModel resolve_sensor(const std::string& name_or_file);
// The mount as a world-from-sensor transform; throws InputError on a bad vector length.
Eigen::Isometry3d sensor_mount(const SensorSpec& spec);

}  // namespace bml::sensors
