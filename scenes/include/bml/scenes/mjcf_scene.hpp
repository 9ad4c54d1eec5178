#pragma once
// The MuJoCo model of a layout: ground plane, static occluders as fixed
// bodies, dynamic ones as free bodies, and the subject's kinematic proxy (a
// mocap capsule that the simulator moves with the pelvis). Mesh occluders
// collide through the convex hull of their support points.
#include <bml/scenes/layout.hpp>
#include <string>

namespace bml::scenes {

struct MjcfSceneOptions {
  double timestep_s = 0.002;
  double density = 300.0;
  int hull_directions = 128;  // support directions sampled for a mesh's collision hull
  double subject_height_m = 1.7;
};

std::string scene_mjcf(const Layout& layout, const MjcfSceneOptions& options = {});

}  // namespace bml::scenes
