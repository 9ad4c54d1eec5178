#pragma once
// A motion clip in SMPL's convention, the common currency of every motion
// source (procedural library, BVH retargeting, AMASS npz).
//
// poses[T, 72] are 24 axis-angle rotations in parent frames (skeleton.hpp),
// trans[T, 3] the root translation (pelvis joint = rest pelvis + trans), in
// the SMPL body frame (Y up, +X subject's left, +Z forward) with the ground
// plane at y = 0. frames.hpp converts to the Z-up world.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "bml/bodies/skinning.hpp"

namespace bml::bodies {

struct MotionClip {
  std::string name;
  double fps = 30.0;
  PoseSequence poses;     // T x 72
  TransSequence trans;    // T x 3, metres
  Eigen::VectorXd betas;  // shape of the body it was made for; empty = unknown

  int frames() const { return static_cast<int>(poses.rows()); }
  // Seconds from the first to the last frame.
  double duration() const { return frames() > 1 ? (frames() - 1) / fps : 0.0; }
  Pose pose(int t) const { return poses.row(t).transpose(); }
};

// Frame rates a clip may have; outside this range a file is refused.
inline constexpr double kMinFps = 1.0;
inline constexpr double kMaxFps = 1000.0;

// InputError "origin: what" unless the clip has >= 1 frame, matching row
// counts, finite values and a frame rate in [kMinFps, kMaxFps].
void validate_clip(const MotionClip& clip, const std::string& origin);

// The clip at another frame rate: joint rotations slerped (quaternions),
// translation interpolated linearly, same start and (up to a frame) duration.
MotionClip resample(const MotionClip& clip, double fps);

// Frames [first, first + count) of a clip.
MotionClip slice(const MotionClip& clip, int first, int count);

// Joint positions of every frame for a rest skeleton (T joint matrices).
std::vector<Joints> clip_joints(const MotionClip& clip, const Joints& rest_joints);

// Rest joints of an average adult in SMPL's T-pose (Y up, facing +Z, pelvis
// near the origin, about 1.72 m tall); the default skeleton of the motion
// sources when no body model is given.
Joints reference_rest_joints();

// Height of the sole below the ankle and the foot (ball) joints of a rest
// skeleton standing upright, given how high its foot joints sit above the sole
// (kFootJointHeight by default; a body model's mesh gives its own).
inline constexpr double kFootJointHeight = 0.035;
struct FootClearance {
  double ankle = 0.0;
  double foot = 0.0;
};
FootClearance foot_clearance(const Joints& rest_joints, double foot_joint_height = kFootJointHeight);
// How high a body's foot joints sit above its sole (lowest rest vertex), for
// ProceduralOptions / RetargetOptions::foot_joint_height.
double foot_joint_height(const Joints& rest_joints, const Vertices& rest_vertices);

// Per frame, the lowest sole point of each foot above the ground (y = 0):
// min(ankle.y - clearance.ankle, foot.y - clearance.foot). Rows: frames; cols: left, right.
Eigen::MatrixX2d sole_heights(const std::vector<Joints>& joints, const FootClearance& clearance);

}  // namespace bml::bodies
