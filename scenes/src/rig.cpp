#include "bml/scenes/rig.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

#include "bml/core/error.hpp"

namespace bml::scenes {
namespace {
constexpr double kDeg = M_PI / 180.0;
}  // namespace

Eigen::Isometry3d rig_mount(const RigSensorSpec& spec, const Layout& layout) {
  const Eigen::Isometry3d mount = sensors::sensor_mount(spec.sensor);
  if (spec.mount == "rig") return layout.world_from_sensor * mount;
  // In the world: on the ground at x, y, raised by z, turned towards the subject's start.
  const Eigen::Vector3d p = mount.translation();
  const auto& rpy = spec.sensor.rpy_deg;
  double yaw = rpy[2] * kDeg;
  if (spec.aim) {
    const Eigen::Vector3d to = layout.world_from_body.translation() - p;
    yaw += std::atan2(to.y(), to.x());
  }
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(p.x(), p.y(), layout.terrain.height(p.x(), p.y()) + p.z()));
  t.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy[1] * kDeg, Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(rpy[0] * kDeg, Eigen::Vector3d::UnitX()));
  return t;
}

void validate(const std::vector<RigSensorSpec>& rig) {
  std::set<std::string> names;
  for (size_t i = 0; i < rig.size(); ++i) {
    const auto& r = rig[i];
    const std::string at = fmt::format("rig.{}", i);
    if (r.name.empty() || !std::all_of(r.name.begin(), r.name.end(), [](unsigned char c) {
          return std::isalnum(c) || c == '_';
        }))
      throw InputError(fmt::format("{}.name: '{}' must be letters, digits and _", at, r.name));
    if (!names.insert(r.name).second) throw InputError(fmt::format("{}.name: '{}' is used twice", at, r.name));
    if (r.sensor.position_m.size() != 3) throw InputError(at + ".sensor.position_m: expected 3 numbers x, y, z");
    if (r.sensor.rpy_deg.size() != 3) throw InputError(at + ".sensor.rpy_deg: expected 3 numbers roll, pitch, yaw");
  }
}

}  // namespace bml::scenes
