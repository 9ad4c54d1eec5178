#pragma once
// MPVPE's meshes: SMPL-convention poses through a body model at zero translation, so the error
// is the pose's alone (LiDARCap's MPVPE), with the ground truth's shape unless asked otherwise.
#include <Eigen/Core>
#include <bml/eval/metrics.hpp>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace bml::eval {

struct PoseTrack {
  std::vector<double> poses;  // F x 72 axis-angle, body frame
  Eigen::VectorXd betas;
  Eigen::Index frames() const { return static_cast<Eigen::Index>(poses.size() / 72); }
};

// poses [F, 72] and betas of an SMPL-convention npz; nothing when it has no poses. InputError
// naming the file for a wrong shape or a frame count other than `frames`.
std::optional<PoseTrack> load_npz_poses(const std::filesystem::path& file, Eigen::Index frames);

// The subject body a generated dataset was made with (its resolved_config.yaml), else "open".
std::string dataset_body(const std::filesystem::path& data);

// Per-frame mean distance (mm) between the meshes of pred and gt through the options' body (or
// `default_body`), both with gt's betas unless options.betas is "pred".
Eigen::VectorXd vertex_errors_mm(const PoseTrack& pred, const PoseTrack& gt, const MetricOptions& options,
                                 const std::string& default_body);

// Joints (F x 72) of the poses through the options' body (or `default_body`) at zero translation,
// with `shape`'s betas (those beyond the body's shape space dropped).
JointSequence pose_joints(const PoseTrack& track, const Eigen::VectorXd& shape, const MetricOptions& options,
                          const std::string& default_body);

// Whether joints are scored from poses: joints_from pose, or auto with poses on both sides.
// InputError naming `origin` when pose is asked for and a side has none.
bool score_pose_joints(const MetricOptions& options, bool pred_has_poses, bool gt_has_poses, const std::string& origin);

}  // namespace bml::eval
