#pragma once
// The MuJoCo model of a layout: ground plane, static occluders as fixed
// bodies, dynamic ones as free bodies, and the subject's kinematic proxy (a
// mocap capsule that the simulator moves with the pelvis), and one per pedestrian. Mesh occluders
// collide through the convex hull of their support points; a non-flat ground is
// a height field of the terrain's grid.
#include <bml/bodies/body_model.hpp>
#include <bml/scenes/layout.hpp>
#include <map>
#include <string>

namespace bml::scenes {

struct MjcfSceneOptions {
  double timestep_s = 0.002;
  double density = 300.0;
  int hull_directions = 128;  // support directions sampled for a mesh's collision hull
  double subject_height_m = 1.7;
  // When set, the subject is this body's MuJoCo humanoid (with the layout's beta; names prefixed
  // "subject_") in place of the kinematic proxy.
  const bodies::BodyModel* subject_body = nullptr;
};

// The model's XML and the files it names (the height field in MuJoCo's binary format), to be
// loaded together through a virtual file system.
struct MjcfScene {
  std::string xml;
  std::map<std::string, std::string> files;
};

MjcfScene scene_mjcf(const Layout& layout, const MjcfSceneOptions& options = {});

}  // namespace bml::scenes
