#pragma once
// Further sensors scanning the scene beside the primary one (several sensors at once): mounted on
// the primary sensor (a rig that moves and tilts with it), or standing in the world, aimed at the
// subject. They share the primary's frame rate, so every sensor's frame covers the same interval.
#include <Eigen/Geometry>
#include <bml/core/config.hpp>
#include <bml/scenes/layout.hpp>
#include <bml/sensors/sensor_spec.hpp>
#include <string>
#include <vector>

namespace bml::scenes {

struct RigSensorSpec {
  std::string name;
  std::string mount = "rig";
  bool aim = true;
  sensors::SensorSpec sensor;

  template <class V>
  void visit(V& v) {
    v.field("name", name, cfg::doc("folder and key suffix of its data (letters, digits, _)").needed());
    v.field("mount", mount,
            cfg::doc("rig: sensor.position_m and rpy_deg in the primary sensor's frame; world: position_m x, y in "
                     "the world and z above the ground there")
                .one_of({"rig", "world"}));
    v.field("aim", aim, cfg::doc("mount world: yaw towards the subject's start, plus rpy_deg's yaw"));
    v.section("sensor", sensor, "the sensor, its mount and its noise");
  }
};

// World-from-sensor of a rig sensor in a layout.
Eigen::Isometry3d rig_mount(const RigSensorSpec& spec, const Layout& layout);

// InputError for bad names (empty, repeated, not [A-Za-z0-9_]) and mount vectors.
void validate(const std::vector<RigSensorSpec>& rig);

}  // namespace bml::scenes
