#pragma once
// Retargeting of a BVH skeleton's motion onto SMPL's 24-joint tree.
//
// 1. The skeleton style is recognised from its joint names (namespace prefixes
//    such as "mixamorig:" ignored, case-insensitive) and gives a joint-name map.
// 2. Units come from the rest skeleton's height (m, cm, mm, inch, CMU unit)
//    and the up/left axes from its geometry (snapped to the file's axes).
// 3. Rest-pose corrected rotation transfer: each mapped source joint gets a
//    T-pose reference rotation Q = swing(rest bone direction -> SMPL T-pose
//    bone direction); the SMPL joint's global rotation is G_src(t) Q^-1 (in
//    aligned axes), and local rotations follow from the SMPL parents.
// 4. The root trajectory is kept, scaled by the ratio of leg lengths, and the
//    clip is lifted so that its feet stand on y = 0. An added T-pose first
//    frame (CMU MotionBuilder conversions) is detected and dropped.
// 5. Optional resampling to any frame rate (slerp).
#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "bml/bodies/bvh.hpp"
#include "bml/bodies/motion_clip.hpp"

namespace bml::bodies {

enum class SkeletonStyle { kCmuMotionBuilder, kCmu3dsMax, kLafanMixamo, kBandaiNamco, k100Style };

std::string_view style_name(SkeletonStyle style);

// Source joint name for each SMPL joint ("" where the style has none).
const std::array<std::string_view, kNumJoints>& joint_name_map(SkeletonStyle style);

// The style whose names best match the skeleton; InputError naming the file
// and the missing joints when none has pelvis, hips, knees, ankles, shoulders and head.
SkeletonStyle detect_style(const BvhMotion& motion);

struct RetargetOptions {
  Joints rest_joints = reference_rest_joints();  // the SMPL-side skeleton
  double foot_joint_height = kFootJointHeight;   // its foot joints above the sole (m)
  double fps = 0.0;                              // output frame rate; 0 keeps the file's
  double unit_m = 0.0;                           // metres per file unit; 0 detects it
  bool keep_tpose_frame = false;
};

struct RetargetReport {
  SkeletonStyle style = SkeletonStyle::kCmuMotionBuilder;
  double unit_m = 1.0;    // metres per file unit used
  std::string unit_name;  // "m", "cm", "mm", "inch", "cmu" or "given"
  double height_m = 0.0;  // source rest skeleton height
  double trajectory_scale = 1.0;
  bool dropped_tpose_frame = false;
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // file axes -> SMPL body axes
};

struct RetargetResult {
  MotionClip clip;
  RetargetReport report;
};

RetargetResult retarget(const BvhMotion& motion, const RetargetOptions& options = {});

// load_bvh + retarget.
RetargetResult load_bvh_motion(const std::filesystem::path& path, const RetargetOptions& options = {});

}  // namespace bml::bodies
