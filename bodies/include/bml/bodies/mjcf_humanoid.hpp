#pragma once
// A MuJoCo humanoid (MJCF text) for a body and shape: one MuJoCo body per SMPL
// joint, nested like the kinematic tree and named like skeleton.hpp, with a
// free root joint, ball (or three hinge) joints, and per-part geoms sized from
// the shaped mesh (capsules for limbs, neck and collars, boxes for the torso
// parts, hands and feet, a sphere for the head); masses come from the density.
// Coordinates are in the world frame (Z up, via frames.hpp); the humanoid
// faces +X. Only text is produced here: bodies does not link MuJoCo.
#include <Eigen/Core>
#include <string>

#include "bml/bodies/body_model.hpp"

namespace bml::bodies {

struct MjcfOptions {
  std::string model_name = "bml_humanoid";
  // Ball joints, or three hinges per joint (about world X, Y, Z; named <joint>_x, _y, _z).
  bool ball_joints = true;
  // Body density in kg/m^3 (water-like by default).
  double density = 985.0;
  // Lift the root so that the lowest vertex of the rest mesh touches z = 0.
  bool stand_on_ground = true;
  // Add a ground plane and a light, so the file is a runnable scene by itself.
  bool with_floor = true;
};

std::string mjcf_humanoid(const BodyModel& body, const Eigen::VectorXd& beta,
                          const MjcfOptions& options = {});

// The humanoid's body tree alone, to go into another model's worldbody: bodies, joints and geoms
// named `prefix` + the SMPL joint name (the free joint `prefix` + "root"), the root at
// `root_position` (world), every default written on the element itself, and geoms that collide
// with the rest of the world but not with each other (contype 2, conaffinity 1).
std::string mjcf_humanoid_body(const BodyModel& body, const Eigen::VectorXd& beta, const std::string& prefix,
                               const Eigen::Vector3d& root_position, double density = 985.0);

}  // namespace bml::bodies
