#include "bml/bodies/skinning.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <string>

#include "bml/core/error.hpp"

namespace bml::bodies {
namespace {

// The first num_betas coefficients of beta, zero-padded; the rest must be zero.
Eigen::VectorXd fit_beta(const LbsModel& model, const Eigen::VectorXd& beta) {
  const int nb = model.num_betas();
  Eigen::VectorXd b = Eigen::VectorXd::Zero(nb);
  const int n = static_cast<int>(std::min<Eigen::Index>(beta.size(), nb));
  b.head(n) = beta.head(n);
  for (Eigen::Index i = nb; i < beta.size(); ++i)
    if (beta[i] != 0.0)
      throw InputError("beta: coefficient " + std::to_string(i) + " is set but the body has only " +
                       std::to_string(nb) + " shape coefficients");
  return b;
}

// The 207 pose blend-shape features (R_k - I) for joints 1..23, row-major.
Eigen::Matrix<double, kNumPoseFeatures, 1> pose_features(
    const std::array<Eigen::Matrix3d, kNumJoints>& rotations) {
  Eigen::Matrix<double, kNumPoseFeatures, 1> f;
  for (int k = 1; k < kNumJoints; ++k) {
    const Eigen::Matrix3d d = rotations[k] - Eigen::Matrix3d::Identity();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) f[9 * (k - 1) + 3 * r + c] = d(r, c);
  }
  return f;
}

std::array<Eigen::Matrix3d, kNumJoints> joint_rotations(const Pose& pose) {
  std::array<Eigen::Matrix3d, kNumJoints> r;
  for (int k = 0; k < kNumJoints; ++k) r[k] = axis_angle_to_matrix(pose.segment<3>(3 * k));
  return r;
}

// G_k from per-joint rotations (see forward_kinematics).
std::array<Eigen::Isometry3d, kNumJoints> chain(const Joints& rest,
                                                const std::array<Eigen::Matrix3d, kNumJoints>& rot,
                                                const Eigen::Vector3d& trans) {
  std::array<Eigen::Isometry3d, kNumJoints> g;
  for (int k = 0; k < kNumJoints; ++k) {
    Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
    local.linear() = rot[k];
    const int p = kParents[k];
    if (p < 0) {
      local.translation() = rest.row(k).transpose() + trans;
      g[k] = local;
    } else {
      local.translation() = (rest.row(k) - rest.row(p)).transpose();
      g[k] = g[p] * local;
    }
  }
  return g;
}

}  // namespace

Eigen::Matrix3d axis_angle_to_matrix(const Eigen::Vector3d& axis_angle) {
  const double angle = axis_angle.norm();
  if (angle < 1e-12) {
    // First-order expansion keeps the map smooth at zero.
    Eigen::Matrix3d k;
    k << 0, -axis_angle.z(), axis_angle.y(), axis_angle.z(), 0, -axis_angle.x(), -axis_angle.y(),
        axis_angle.x(), 0;
    return Eigen::Matrix3d::Identity() + k;
  }
  return Eigen::AngleAxisd(angle, axis_angle / angle).toRotationMatrix();
}

Eigen::Vector3d matrix_to_axis_angle(const Eigen::Matrix3d& rotation) {
  const Eigen::AngleAxisd aa(rotation);
  return aa.axis() * aa.angle();
}

Vertices shaped_vertices(const LbsModel& model, const Eigen::VectorXd& beta) {
  const Eigen::VectorXd b = fit_beta(model, beta);
  Vertices v = model.v_template;
  if (b.size() > 0) {
    const Eigen::VectorXd offset = model.shapedirs * b;
    v += Eigen::Map<const Vertices>(offset.data(), v.rows(), 3);
  }
  return v;
}

Joints regress_joints(const LbsModel& model, const Vertices& vertices) {
  return Joints(model.joint_regressor * vertices);
}

std::array<Eigen::Isometry3d, kNumJoints> forward_kinematics(const Joints& rest_joints, const Pose& pose,
                                                             const Eigen::Vector3d& trans) {
  return chain(rest_joints, joint_rotations(pose), trans);
}

Joints posed_joints(const Joints& rest_joints, const Pose& pose, const Eigen::Vector3d& trans) {
  const auto g = forward_kinematics(rest_joints, pose, trans);
  Joints j;
  for (int k = 0; k < kNumJoints; ++k) j.row(k) = g[k].translation().transpose();
  return j;
}

Skinner::Skinner(const LbsModel& model, const Eigen::VectorXd& beta)
    : model_(model),
      rest_vertices_(shaped_vertices(model, beta)),
      rest_joints_(regress_joints(model, rest_vertices_)) {}

PosedBody Skinner::pose(const Pose& pose, const Eigen::Vector3d& trans) const {
  PosedBody out;
  pose_into(pose, trans, out);
  return out;
}

void Skinner::pose_into(const Pose& pose, const Eigen::Vector3d& trans, PosedBody& out) const {
  const auto rot = joint_rotations(pose);
  const auto g = chain(rest_joints_, rot, trans);
  // Skinning transforms A_k = G_k [I | -J_k], as 3x4 blocks.
  std::array<Eigen::Matrix<double, 3, 4>, kNumJoints> a;
  for (int k = 0; k < kNumJoints; ++k) {
    a[k].leftCols<3>() = g[k].linear();
    a[k].col(3) = g[k].translation() - g[k].linear() * rest_joints_.row(k).transpose();
    out.joints.row(k) = g[k].translation().transpose();
  }
  const Eigen::Index nv = rest_vertices_.rows();
  if (out.vertices.rows() != nv) out.vertices.resize(nv, 3);
  // Pose blend shapes, when the model has them.
  const double* base = rest_vertices_.data();
  Vertices posed_rest;
  if (model_.posedirs.size() > 0) {
    const Eigen::VectorXd offset = model_.posedirs * pose_features(rot);
    posed_rest = rest_vertices_ + Eigen::Map<const Vertices>(offset.data(), nv, 3);
    base = posed_rest.data();
  }
  // Sparse LBS: blend the few influencing transforms per vertex.
  const SparseRows& w = model_.weights;
  for (Eigen::Index v = 0; v < nv; ++v) {
    Eigen::Matrix<double, 3, 4> m = Eigen::Matrix<double, 3, 4>::Zero();
    for (SparseRows::InnerIterator it(w, v); it; ++it) m.noalias() += it.value() * a[it.col()];
    const Eigen::Vector3d p(base[3 * v], base[3 * v + 1], base[3 * v + 2]);
    out.vertices.row(v) = (m.leftCols<3>() * p + m.col(3)).transpose();
  }
}

std::vector<PosedBody> Skinner::pose_sequence(const PoseSequence& poses, const TransSequence& trans) const {
  std::vector<PosedBody> out;
  pose_sequence_into(poses, trans, out);
  return out;
}

void Skinner::pose_sequence_into(const PoseSequence& poses, const TransSequence& trans,
                                 std::vector<PosedBody>& out) const {
  if (trans.rows() != poses.rows())
    throw InputError("pose_sequence: " + std::to_string(poses.rows()) + " poses but " +
                     std::to_string(trans.rows()) + " translations");
  out.resize(static_cast<size_t>(poses.rows()));
  tbb::parallel_for(
      tbb::blocked_range<Eigen::Index>(0, poses.rows()), [&](const tbb::blocked_range<Eigen::Index>& r) {
        for (Eigen::Index t = r.begin(); t != r.end(); ++t)
          pose_into(poses.row(t).transpose(), trans.row(t).transpose(), out[static_cast<size_t>(t)]);
      });
}

Vertices reference_lbs(const LbsModel& model, const Eigen::VectorXd& beta, const Pose& pose,
                       const Eigen::Vector3d& trans) {
  const Vertices rest = shaped_vertices(model, beta);
  const Joints joints = regress_joints(model, rest);
  const auto rot = joint_rotations(pose);
  const auto g = chain(joints, rot, trans);
  Vertices posed_rest = rest;
  if (model.posedirs.size() > 0) {
    const Eigen::VectorXd offset = model.posedirs * pose_features(rot);
    posed_rest += Eigen::Map<const Vertices>(offset.data(), rest.rows(), 3);
  }
  // T = W * A over all 24 joints, each A_k a flattened 3x4 matrix.
  const Eigen::MatrixXd dense_w = Eigen::MatrixXd(model.weights);
  Eigen::Matrix<double, kNumJoints, 12> a;
  for (int k = 0; k < kNumJoints; ++k) {
    Eigen::Matrix<double, 3, 4> m;
    m.leftCols<3>() = g[k].linear();
    m.col(3) = g[k].translation() - g[k].linear() * joints.row(k).transpose();
    a.row(k) = Eigen::Map<const Eigen::Matrix<double, 1, 12>>(m.data());
  }
  const Eigen::Matrix<double, Eigen::Dynamic, 12, Eigen::RowMajor> t = dense_w * a;
  Vertices out(rest.rows(), 3);
  for (Eigen::Index v = 0; v < rest.rows(); ++v) {
    const Eigen::Map<const Eigen::Matrix<double, 3, 4>> m(t.row(v).data());
    out.row(v) = (m.leftCols<3>() * posed_rest.row(v).transpose() + m.col(3)).transpose();
  }
  return out;
}

}  // namespace bml::bodies
