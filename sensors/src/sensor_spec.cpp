#include "bml/sensors/sensor_spec.hpp"

#include <bml/core/error.hpp>

#include "bml/sensors/builtin_sensors.hpp"
#include "bml/sensors/calibration.hpp"

namespace bml::sensors {

SensorModel resolve_sensor(const std::string& name_or_file) {
  if (is_builtin_sensor(name_or_file)) return builtin_sensor(name_or_file);
  const std::filesystem::path p(name_or_file);
  if (p.has_extension()) return load_calibration(p);
  return builtin_sensor(name_or_file);  // throws with the list of known names
}

SensorModel resolve_sensor(const SensorSpec& spec) {
  SensorModel m = resolve_sensor(spec.model);
  if (spec.columns > 0) m.pattern.columns = spec.columns;
  if (spec.rate_hz > 0.0) m.pattern.rate_hz = spec.rate_hz;
  if (spec.min_range_m > 0.0) m.min_range_m = spec.min_range_m;
  if (spec.max_range_m > 0.0) m.max_range_m = spec.max_range_m;
  if (spec.columns > 0 && !m.vendor_pixel_shift.empty()) m.vendor_pixel_shift.clear();
  m.validate();
  return m;
}

Eigen::Isometry3d sensor_mount(const SensorSpec& spec) {
  if (spec.position_m.size() != 3) throw InputError("sensor.position_m: expected 3 numbers x, y, z");
  if (spec.rpy_deg.size() != 3) throw InputError("sensor.rpy_deg: expected 3 numbers roll, pitch, yaw");
  constexpr double kDeg = M_PI / 180.0;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(spec.rpy_deg[2] * kDeg, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(spec.rpy_deg[1] * kDeg, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(spec.rpy_deg[0] * kDeg, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(spec.position_m[0], spec.position_m[1], spec.position_m[2]);
  return t;
}

}  // namespace bml::sensors
