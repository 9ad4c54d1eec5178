#pragma once
// The SMPL kinematic tree: 24 joints in SMPL order, with their parents.
// Pose convention (exactly SMPL's): poses[T, 72] holds 24 axis-angle vectors,
// each the rotation of a joint in its parent's frame (joint 0: global orient),
// plus trans[T, 3], the root translation. Body frame: Y up, +X to the
// subject's left, +Z forward (see README "Conventions").
#include <array>
#include <string_view>

namespace bml::bodies {

inline constexpr int kNumJoints = 24;

inline constexpr std::array<int, kNumJoints> kParents = {-1, 0, 0, 0,  1,  2,  3,  4,  5,  6,  7,  8,
                                                         9,  9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21};

inline constexpr std::array<std::string_view, kNumJoints> kJointNames = {
    "pelvis",     "left_hip",    "right_hip",    "spine1",      "left_knee",     "right_knee",
    "spine2",     "left_ankle",  "right_ankle",  "spine3",      "left_foot",     "right_foot",
    "neck",       "left_collar", "right_collar", "head",        "left_shoulder", "right_shoulder",
    "left_elbow", "right_elbow", "left_wrist",   "right_wrist", "left_hand",     "right_hand"};

// The joint on the other side of the body, left <-> right (central joints map to themselves).
inline constexpr std::array<int, kNumJoints> kMirroredJoint = {0,  2,  1,  3,  5,  4,  6,  8,  7,  9,  11, 10,
                                                               12, 14, 13, 15, 17, 16, 19, 18, 21, 20, 23, 22};

// Index of a joint name in SMPL order, or -1.
constexpr int joint_index(std::string_view name) {
  for (int i = 0; i < kNumJoints; ++i)
    if (kJointNames[i] == name) return i;
  return -1;
}

}  // namespace bml::bodies
