#pragma once
// The open scene the sim tests measure occlusion in: no clutter, the subject 6 m from an
// untilted OS1-64 x 512 at 1 m, idling.
#include "bml/bodies/procedural_motion.hpp"
#include "bml/scenes/scene_spec.hpp"
#include "bml/sensors/sensor_spec.hpp"

namespace bml::test {

inline scenes::SceneSpec clear_view_scene() {
  scenes::SceneSpec scene;
  scene.clutter.count = 0;
  scene.subject.min_distance_m = scene.subject.max_distance_m = 6;
  scene.mount.min_height_m = scene.mount.max_height_m = 1.0;
  scene.mount.max_tilt_deg = 0;
  return scene;
}

inline sensors::SensorSpec clear_view_sensor() {
  sensors::SensorSpec sensor;
  sensor.model = "os1-64";
  sensor.columns = 512;
  return sensor;
}

// One second of the idle action.
inline bodies::MotionClip idle_motion() {
  bodies::ProceduralOptions po;
  po.duration = 1;
  po.actions = {bodies::Action::kIdle};
  return bodies::procedural_motion(po, 1, 0).clip;
}

}  // namespace bml::test
