#include "bml/bodies/motion_clip.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "bml/core/error.hpp"

namespace bml::bodies {
namespace {

Eigen::Quaterniond joint_quaternion(const PoseSequence& poses, int t, int k) {
  return Eigen::Quaterniond(axis_angle_to_matrix(poses.row(t).segment<3>(3 * k).transpose()));
}

}  // namespace

void validate_clip(const MotionClip& clip, const std::string& origin) {
  if (clip.frames() < 1) throw InputError(origin + ": motion has no frames");
  if (clip.trans.rows() != clip.poses.rows())
    throw InputError(origin + ": " + std::to_string(clip.poses.rows()) + " pose frames but " +
                     std::to_string(clip.trans.rows()) + " translation frames");
  if (!std::isfinite(clip.fps) || clip.fps < kMinFps || clip.fps > kMaxFps)
    throw InputError(origin + ": absurd frame rate " + std::to_string(clip.fps) + " fps (expected " +
                     std::to_string(int(kMinFps)) + " to " + std::to_string(int(kMaxFps)) + ")");
  for (int t = 0; t < clip.frames(); ++t)
    if (!clip.poses.row(t).allFinite() || !clip.trans.row(t).allFinite())
      throw InputError(origin + ": frame " + std::to_string(t) + ": non-finite pose or translation");
  if (clip.betas.size() && !clip.betas.allFinite()) throw InputError(origin + ": non-finite betas");
}

MotionClip resample(const MotionClip& clip, double fps) {
  if (!(fps >= kMinFps && fps <= kMaxFps))
    throw InputError("resample: absurd target frame rate " + std::to_string(fps) + " fps");
  MotionClip out;
  out.name = clip.name;
  out.betas = clip.betas;
  out.fps = fps;
  const int n = clip.frames();
  const int m = n <= 1 ? n : 1 + static_cast<int>(std::floor(clip.duration() * fps + 1e-9));
  out.poses.resize(m, 3 * kNumJoints);
  out.trans.resize(m, 3);
  for (int i = 0; i < m; ++i) {
    // Source position of output frame i, split into a frame and a fraction.
    const double s = std::min(i * clip.fps / fps, double(n - 1));
    const int a = static_cast<int>(std::floor(s));
    const int b = std::min(a + 1, n - 1);
    const double w = s - a;
    out.trans.row(i) = (1.0 - w) * clip.trans.row(a) + w * clip.trans.row(b);
    for (int k = 0; k < kNumJoints; ++k) {
      const Eigen::Quaterniond q =
          joint_quaternion(clip.poses, a, k).slerp(w, joint_quaternion(clip.poses, b, k));
      out.poses.row(i).segment<3>(3 * k) = matrix_to_axis_angle(q.toRotationMatrix()).transpose();
    }
  }
  return out;
}

MotionClip slice(const MotionClip& clip, int first, int count) {
  if (first < 0 || count < 0 || first + count > clip.frames())
    throw InputError(clip.name + ": frames " + std::to_string(first) + ".." + std::to_string(first + count) +
                     " are outside the clip (" + std::to_string(clip.frames()) + " frames)");
  MotionClip out = clip;
  out.poses = clip.poses.middleRows(first, count);
  out.trans = clip.trans.middleRows(first, count);
  return out;
}

std::vector<Joints> clip_joints(const MotionClip& clip, const Joints& rest_joints) {
  std::vector<Joints> out(clip.frames());
  for (int t = 0; t < clip.frames(); ++t)
    out[t] = posed_joints(rest_joints, clip.pose(t), clip.trans.row(t).transpose());
  return out;
}

Joints reference_rest_joints() {
  // An SMPL-like adult in the T-pose (metres, body frame).
  Joints j;
  j << -0.0018, -0.2233, 0.0282,  // pelvis
      0.0695, -0.3149, 0.0239,    // left_hip
      -0.0677, -0.3144, 0.0214,   // right_hip
      -0.0025, -0.1038, 0.0120,   // spine1
      0.1035, -0.6899, 0.0170,    // left_knee
      -0.1060, -0.6961, 0.0138,   // right_knee
      0.0055, 0.0339, 0.0275,     // spine2
      0.0883, -1.0875, -0.0267,   // left_ankle
      -0.0919, -1.0851, -0.0312,  // right_ankle
      0.0015, 0.0933, 0.0278,     // spine3
      0.1196, -1.1418, 0.0960,    // left_foot
      -0.1196, -1.1446, 0.1020,   // right_foot
      -0.0137, 0.2927, -0.0152,   // neck
      0.0764, 0.2023, -0.0140,    // left_collar
      -0.0831, 0.1924, -0.0123,   // right_collar
      0.0032, 0.3647, 0.0439,     // head
      0.1719, 0.2305, -0.0136,    // left_shoulder
      -0.1698, 0.2285, -0.0127,   // right_shoulder
      0.4349, 0.2144, -0.0365,    // left_elbow
      -0.4337, 0.2129, -0.0385,   // right_elbow
      0.6901, 0.2239, -0.0330,    // left_wrist
      -0.6906, 0.2226, -0.0380,   // right_wrist
      0.7738, 0.2223, -0.0483,    // left_hand
      -0.7768, 0.2207, -0.0516;   // right_hand
  return j;
}

FootClearance foot_clearance(const Joints& rest_joints, double foot_joint_height) {
  constexpr int kLeftAnkle = 7, kRightAnkle = 8, kLeftFoot = 10, kRightFoot = 11;
  const double foot_y = 0.5 * (rest_joints(kLeftFoot, 1) + rest_joints(kRightFoot, 1));
  const double ankle_y = 0.5 * (rest_joints(kLeftAnkle, 1) + rest_joints(kRightAnkle, 1));
  return {ankle_y - foot_y + foot_joint_height, foot_joint_height};
}

double foot_joint_height(const Joints& rest_joints, const Vertices& rest_vertices) {
  constexpr int kLeftFoot = 10, kRightFoot = 11;
  const double foot_y = 0.5 * (rest_joints(kLeftFoot, 1) + rest_joints(kRightFoot, 1));
  return std::max(0.0, foot_y - rest_vertices.col(1).minCoeff());
}

Eigen::MatrixX2d sole_heights(const std::vector<Joints>& joints, const FootClearance& clearance) {
  constexpr int kAnkle[2] = {7, 8}, kFoot[2] = {10, 11};
  Eigen::MatrixX2d h(static_cast<Eigen::Index>(joints.size()), 2);
  for (size_t t = 0; t < joints.size(); ++t)
    for (int s = 0; s < 2; ++s)
      h(static_cast<Eigen::Index>(t), s) =
          std::min(joints[t](kAnkle[s], 1) - clearance.ankle, joints[t](kFoot[s], 1) - clearance.foot);
  return h;
}

}  // namespace bml::bodies
