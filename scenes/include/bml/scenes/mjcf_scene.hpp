#pragma once
// The MuJoCo model of a layout: ground plane, static boxes as world geoms,
// dynamic boxes as free bodies, and the subject's kinematic proxy (a mocap
// capsule that the simulator moves with the pelvis).
#include <bml/scenes/layout.hpp>
#include <string>

namespace bml::scenes {

struct MjcfSceneOptions {
  double timestep_s = 0.002;
  double box_density = 300.0;
  double subject_height_m = 1.7;
};

std::string scene_mjcf(const Layout& layout, const MjcfSceneOptions& options = {});

}  // namespace bml::scenes
