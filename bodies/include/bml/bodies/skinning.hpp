#pragma once
// SMPL-style linear blend skinning in Eigen: shape blend shapes, joint
// regression, forward kinematics of the 24-joint tree, pose blend shapes and
// LBS. Poses follow skeleton.hpp: 24 axis-angle vectors in parent frames, the
// first being the global orientation, plus a root translation.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/SparseCore>
#include <array>
#include <vector>

#include "bml/bodies/skeleton.hpp"

namespace bml::bodies {

using Vertices = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using Faces = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;
using Joints = Eigen::Matrix<double, kNumJoints, 3, Eigen::RowMajor>;
using Pose = Eigen::Matrix<double, 3 * kNumJoints, 1>;
// T x 72 axis-angle poses and T x 3 root translations.
using PoseSequence = Eigen::Matrix<double, Eigen::Dynamic, 3 * kNumJoints, Eigen::RowMajor>;
using TransSequence = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using SparseRows = Eigen::SparseMatrix<double, Eigen::RowMajor>;

// Number of pose blend-shape coefficients: (R_k - I) flattened for joints 1..23.
inline constexpr int kNumPoseFeatures = 9 * (kNumJoints - 1);

// Everything an SMPL-like model is made of (the layout of SMPL's own arrays).
struct LbsModel {
  Vertices v_template;         // V x 3 rest mesh for beta = 0
  Eigen::MatrixXd shapedirs;   // 3V x B, row 3v + c
  Eigen::MatrixXd posedirs;    // 3V x 207, or empty for no pose blend shapes
  SparseRows joint_regressor;  // 24 x V
  SparseRows weights;          // V x 24 skin weights, rows sum to 1
  Faces faces;                 // F x 3, counter-clockwise seen from outside
  std::vector<int> parts;      // per vertex, the body part (0..23, SMPL joint order)

  int num_vertices() const { return static_cast<int>(v_template.rows()); }
  int num_betas() const { return static_cast<int>(shapedirs.cols()); }
};

// A posed body: skinned vertices and the joints of the kinematic tree.
struct PosedBody {
  Vertices vertices;
  Joints joints;
};

// Rodrigues' formula: rotation matrix of an axis-angle vector (angle = norm).
Eigen::Matrix3d axis_angle_to_matrix(const Eigen::Vector3d& axis_angle);
// The inverse, with the angle in [0, pi].
Eigen::Vector3d matrix_to_axis_angle(const Eigen::Matrix3d& rotation);

// Rest-pose vertices for a shape: v_template + shapedirs * beta. A beta longer
// than the model's shape space must have zeros beyond it (else InputError).
Vertices shaped_vertices(const LbsModel& model, const Eigen::VectorXd& beta);
// The joint regressor applied to a mesh.
Joints regress_joints(const LbsModel& model, const Vertices& vertices);

// World transforms G_k of the 24 joints for rest joints and a pose: G_0 =
// [R_0 | J_0 + trans], G_k = G_parent(k) [R_k | J_k - J_parent(k)].
std::array<Eigen::Isometry3d, kNumJoints> forward_kinematics(const Joints& rest_joints, const Pose& pose,
                                                             const Eigen::Vector3d& trans);
// Posed joint positions (the translations of forward_kinematics).
Joints posed_joints(const Joints& rest_joints, const Pose& pose, const Eigen::Vector3d& trans);

// A skinner for one shape: shapes and regresses once, then poses any number of
// frames (LBS with at most a few influences per vertex, pose blend shapes if
// the model has them). Thread-safe for concurrent pose() calls. Keeps a
// reference to `model`, which must outlive the skinner.
class Skinner {
 public:
  Skinner(const LbsModel& model, const Eigen::VectorXd& beta);

  const Vertices& rest_vertices() const { return rest_vertices_; }
  const Joints& rest_joints() const { return rest_joints_; }

  PosedBody pose(const Pose& pose, const Eigen::Vector3d& trans) const;
  // Poses into existing storage (resized if needed).
  void pose_into(const Pose& pose, const Eigen::Vector3d& trans, PosedBody& out) const;
  // Every frame of a sequence, in parallel over frames (TBB); output order is
  // frame order whatever the thread count.
  std::vector<PosedBody> pose_sequence(const PoseSequence& poses, const TransSequence& trans) const;
  // The same into existing storage, reusing its buffers (resized if needed).
  void pose_sequence_into(const PoseSequence& poses, const TransSequence& trans,
                          std::vector<PosedBody>& out) const;

 private:
  const LbsModel& model_;
  Vertices rest_vertices_;
  Joints rest_joints_;
};

// The plain reference LBS (dense weights over all 24 joints, no sparsity), as
// written in the SMPL paper; used to check and benchmark Skinner.
Vertices reference_lbs(const LbsModel& model, const Eigen::VectorXd& beta, const Pose& pose,
                       const Eigen::Vector3d& trans);

}  // namespace bml::bodies
