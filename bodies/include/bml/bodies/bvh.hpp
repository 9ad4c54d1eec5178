#pragma once
// Biovision Hierarchy (.bvh) motion files, read by a strict parser: one ROOT,
// OFFSET / CHANNELS / JOINT / End Site blocks, then MOTION with a frame count,
// a frame time and one line of channel values per frame. Any fault (unknown
// keyword, bad number, duplicate joint, wrong value count, missing frames,
// NaN/Inf, absurd frame time) is an InputError "file:line:col: what".
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace bml::bodies {

enum class BvhChannel { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };

struct BvhJoint {
  std::string name;
  int parent = -1;                                   // index in BvhMotion::joints, -1 for the root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // from the parent, file units
  std::vector<BvhChannel> channels;
  int first_channel = 0;  // column of its first channel in a frame
  bool has_end_site = false;
  Eigen::Vector3d end_site = Eigen::Vector3d::Zero();  // End Site offset, if any
};

// The pose of every joint at one frame, in file units and file axes.
struct BvhPose {
  std::vector<Eigen::Matrix3d> rotation;  // global rotation of each joint
  std::vector<Eigen::Vector3d> position;  // global position of each joint
};

struct BvhMotion {
  std::string origin;            // the file, for messages
  std::vector<BvhJoint> joints;  // parents before children
  double frame_time = 0.0;       // seconds
  Eigen::MatrixXd frames;        // T x channels; rotations in degrees

  int num_frames() const { return static_cast<int>(frames.rows()); }
  int num_channels() const { return static_cast<int>(frames.cols()); }
  // Index of a joint by exact name, or -1.
  int find(std::string_view name) const;
  // Forward kinematics of frame t; t = -1 gives the rest pose (all channels zero).
  BvhPose pose(int t) const;
};

BvhMotion parse_bvh(std::string_view text, const std::string& origin);
BvhMotion load_bvh(const std::filesystem::path& path);

}  // namespace bml::bodies
