#pragma once
// Pose metrics of evaluation-protocol.md section 2. Sequences are F x 3K
// matrices (one row per frame, joint k in columns 3k..3k+2, metres); results
// are in mm unless the name says otherwise.
#include <Eigen/Core>
#include <bml/core/config.hpp>
#include <cstdint>
#include <string>
#include <vector>

namespace bml::eval {

using JointSequence = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// SMPL joints kept by the 15-joint set (DAPT, LiDAR-HMR).
inline const std::vector<int> kSmpl15 = {0, 1, 2, 4, 5, 7, 8, 12, 15, 16, 17, 18, 19, 20, 21};
// The LiDARCap torso length behind PCK thresholds, metres.
inline constexpr double kTorsoLength = 0.5127067;

struct MetricOptions {
  std::string joint_set = "smpl24";   // smpl24 | smpl15
  std::string root_align = "joint0";  // joint0 | hips_mean | none
  double fps = 10.0;                  // for SI acceleration and jitter
  std::vector<double> pck_thresholds = {0.3, 0.5};
  int bootstrap_samples = 1000;  // 0 disables confidence intervals
  uint64_t seed = 1;
  std::string body;         // MPVPE's body model; empty: the dataset's subject body, else "open"
  std::string betas = "gt";  // shape of the predicted mesh: gt (pose-only MPVPE) or pred
  // Joints scored: auto (pose when both sides carry poses), joints (the files' joints), or pose
  // (both sides' poses through the body model at zero translation, LiDARCap's joints of SMPL(theta)).
  std::string joints_from = "auto";

  template <class V>
  void visit(V& v) {
    v.field("joint_set", joint_set, cfg::doc("joints scored").one_of({"smpl24", "smpl15"}));
    v.field("root_align", root_align,
            cfg::doc("root alignment before MPJPE/PCK/accel").one_of({"joint0", "hips_mean", "none"}));
    v.field("fps", fps, cfg::doc("frame rate for SI acceleration and jitter").in("Hz").above(0));
    v.field("pck_thresholds", pck_thresholds,
            cfg::doc("PCK thresholds as fractions of the torso").range(0, 10));
    v.field("bootstrap_samples", bootstrap_samples,
            cfg::doc("bootstrap resamples for 95 % intervals").range(0, 100000));
    v.field("seed", seed, cfg::doc("seed of the bootstrap"));
    v.field("body", body,
            cfg::doc("body model of MPVPE's meshes: 'open', an SMPL .npz or a MakeHuman folder (empty: the "
                     "dataset's subject body, or 'open')"));
    v.field("betas", betas,
            cfg::doc("shape of the predicted mesh for MPVPE: the ground truth's (pose-only) or the prediction's")
                .one_of({"gt", "pred"}));
    v.field("joints_from", joints_from,
            cfg::doc("joints scored: the files' joints, or both sides' poses through the MPVPE body at zero "
                     "translation with the MPVPE betas (LiDARCap's joints of SMPL(theta)); auto: pose when "
                     "both sides carry poses")
                .one_of({"auto", "joints", "pose"}));
  }
};

// Selects the joint set's columns.
JointSequence select_joints(const JointSequence& seq, const std::string& joint_set);
// Subtracts the root per frame (joint 0, the mean of the hips, or nothing).
JointSequence root_aligned(const JointSequence& seq, const std::string& root_align);

// Per-frame mean joint error of already aligned sequences, mm.
Eigen::VectorXd per_frame_error_mm(const JointSequence& pred, const JointSequence& gt);
// Per-joint mean error over frames, mm.
Eigen::VectorXd per_joint_error_mm(const JointSequence& pred, const JointSequence& gt);
// Each frame of pred aligned to gt by the best similarity transform (Umeyama/Kabsch with scale).
JointSequence procrustes_aligned(const JointSequence& pred, const JointSequence& gt);
// PCK: fraction of (frame, joint) within alpha * torso (mean per joint, then over joints).
double pck(const JointSequence& pred, const JointSequence& gt, double alpha);
// Mean norm of the second-difference error, mm/frame^2 (frames t-1, t, t+1).
double accel_error_mm_frame2(const JointSequence& pred, const JointSequence& gt);
// LiveHPS jitter of a prediction alone: mean |third difference| / dt^3 / 100 (units of 100 m/s^3).
double jitter(const JointSequence& pred, double fps);

struct Interval {
  double low = 0, high = 0;
};
// Percentile bootstrap 95 % interval of the mean of `values` (seeded, deterministic).
Interval bootstrap_mean_ci(const Eigen::VectorXd& values, int samples, uint64_t seed);

struct MetricReport {
  long frames = 0;
  int joints = 0;
  double mpjpe_mm = 0, pa_mpjpe_mm = 0;
  std::vector<double> pck;  // one per threshold
  double accel_mm_frame2 = 0, accel_m_s2 = 0;
  double jitter = 0;
  Interval mpjpe_ci, pa_mpjpe_ci;
  double mpvpe_mm = -1;  // < 0: not scored (no poses on one side)
  std::string joints_from = "joints";  // what was scored: joints or pose
  Eigen::VectorXd per_joint_mm;
  Eigen::VectorXd per_frame_mm;
};

// Every metric of pred against gt (same shape, F x 72) under the options' switches.
MetricReport evaluate_joints(const JointSequence& pred, const JointSequence& gt,
                             const MetricOptions& options);

// MPVPE: mean vertex error of two vertex sequences (F x 3V), mm, without alignment (LiDARCap),
// both meshes built the same way (shared SMPL origin makes it pose-only).
double mpvpe_mm(const JointSequence& pred_vertices, const JointSequence& gt_vertices);

}  // namespace bml::eval
