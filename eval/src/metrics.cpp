#include "bml/eval/metrics.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "bml/core/error.hpp"
#include "bml/core/rng.hpp"

namespace bml::eval {
namespace {

void check_same_shape(const JointSequence& a, const JointSequence& b, const char* what) {
  if (a.rows() != b.rows() || a.cols() != b.cols() || a.cols() % 3 != 0)
    throw InputError(std::string(what) + ": prediction is " + std::to_string(a.rows()) + "x" +
                     std::to_string(a.cols()) + ", ground truth " + std::to_string(b.rows()) + "x" +
                     std::to_string(b.cols()) + " (need equal F x 3K)");
}

Eigen::Vector3d joint(const JointSequence& s, Eigen::Index t, Eigen::Index k) {
  return s.block<1, 3>(t, 3 * k).transpose();
}

}  // namespace

JointSequence select_joints(const JointSequence& seq, const std::string& joint_set) {
  if (joint_set == "smpl24") return seq;
  if (joint_set != "smpl15") throw InputError("joint_set: unknown set '" + joint_set + "'");
  if (seq.cols() != 72) throw InputError("joint_set smpl15 needs 24-joint input");
  JointSequence out(seq.rows(), 3 * static_cast<Eigen::Index>(kSmpl15.size()));
  for (size_t i = 0; i < kSmpl15.size(); ++i) out.middleCols(3 * i, 3) = seq.middleCols(3 * kSmpl15[i], 3);
  return out;
}

JointSequence root_aligned(const JointSequence& seq, const std::string& root_align) {
  if (root_align == "none") return seq;
  JointSequence out = seq;
  for (Eigen::Index t = 0; t < seq.rows(); ++t) {
    Eigen::Vector3d root;
    if (root_align == "joint0")
      root = joint(seq, t, 0);
    else if (root_align == "hips_mean")
      root = 0.5 * (joint(seq, t, 1) + joint(seq, t, 2));
    else
      throw InputError("root_align: unknown mode '" + root_align + "'");
    for (Eigen::Index k = 0; k < seq.cols() / 3; ++k) out.block<1, 3>(t, 3 * k) -= root.transpose();
  }
  return out;
}

Eigen::VectorXd per_frame_error_mm(const JointSequence& pred, const JointSequence& gt) {
  check_same_shape(pred, gt, "per_frame_error");
  const Eigen::Index K = gt.cols() / 3;
  Eigen::VectorXd e(gt.rows());
  for (Eigen::Index t = 0; t < gt.rows(); ++t) {
    double s = 0;
    for (Eigen::Index k = 0; k < K; ++k) s += (joint(pred, t, k) - joint(gt, t, k)).norm();
    e[t] = 1000.0 * s / static_cast<double>(K);
  }
  return e;
}

Eigen::VectorXd per_joint_error_mm(const JointSequence& pred, const JointSequence& gt) {
  check_same_shape(pred, gt, "per_joint_error");
  const Eigen::Index K = gt.cols() / 3;
  Eigen::VectorXd e = Eigen::VectorXd::Zero(K);
  for (Eigen::Index t = 0; t < gt.rows(); ++t)
    for (Eigen::Index k = 0; k < K; ++k) e[k] += (joint(pred, t, k) - joint(gt, t, k)).norm();
  return gt.rows() ? Eigen::VectorXd(1000.0 * e / static_cast<double>(gt.rows())) : e;
}

JointSequence procrustes_aligned(const JointSequence& pred, const JointSequence& gt) {
  check_same_shape(pred, gt, "procrustes");
  const Eigen::Index K = gt.cols() / 3;
  JointSequence out(pred.rows(), pred.cols());
  for (Eigen::Index t = 0; t < gt.rows(); ++t) {
    Eigen::Matrix3Xd X(3, K), Y(3, K);
    for (Eigen::Index k = 0; k < K; ++k) {
      X.col(k) = joint(pred, t, k);
      Y.col(k) = joint(gt, t, k);
    }
    const Eigen::Vector3d mx = X.rowwise().mean(), my = Y.rowwise().mean();
    const Eigen::Matrix3Xd X0 = X.colwise() - mx, Y0 = Y.colwise() - my;
    // H = X0 Y0^T = U S V^T; R = V D U^T with D fixing reflections; s = tr(S D) / |X0|^2.
    const Eigen::Matrix3d H = X0 * Y0.transpose();
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
    D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
    const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
    const double norm = X0.squaredNorm();
    const double s = norm > 0 ? (svd.singularValues().asDiagonal() * D).trace() / norm : 1.0;
    for (Eigen::Index k = 0; k < K; ++k) out.block<1, 3>(t, 3 * k) = (s * R * X0.col(k) + my).transpose();
  }
  return out;
}

double pck(const JointSequence& pred, const JointSequence& gt, double alpha) {
  check_same_shape(pred, gt, "pck");
  const Eigen::Index K = gt.cols() / 3, F = gt.rows();
  if (F == 0) return 0.0;
  double total = 0;
  for (Eigen::Index k = 0; k < K; ++k) {
    long hit = 0;
    for (Eigen::Index t = 0; t < F; ++t)
      hit += (joint(pred, t, k) - joint(gt, t, k)).norm() < alpha * kTorsoLength;
    total += static_cast<double>(hit) / static_cast<double>(F);
  }
  return total / static_cast<double>(K);
}

double accel_error_mm_frame2(const JointSequence& pred, const JointSequence& gt) {
  check_same_shape(pred, gt, "accel_error");
  const Eigen::Index K = gt.cols() / 3, F = gt.rows();
  if (F < 3) return 0.0;
  double s = 0;
  for (Eigen::Index t = 1; t + 1 < F; ++t)
    for (Eigen::Index k = 0; k < K; ++k) {
      const Eigen::Vector3d ap = joint(pred, t - 1, k) - 2 * joint(pred, t, k) + joint(pred, t + 1, k);
      const Eigen::Vector3d ag = joint(gt, t - 1, k) - 2 * joint(gt, t, k) + joint(gt, t + 1, k);
      s += (ap - ag).norm();
    }
  return 1000.0 * s / static_cast<double>((F - 2) * K);
}

double jitter(const JointSequence& pred, double fps) {
  const Eigen::Index K = pred.cols() / 3, F = pred.rows();
  if (F < 4 || K == 0) return 0.0;
  double s = 0;
  for (Eigen::Index t = 0; t + 3 < F; ++t)
    for (Eigen::Index k = 0; k < K; ++k)
      s += (joint(pred, t + 3, k) - 3 * joint(pred, t + 2, k) + 3 * joint(pred, t + 1, k) - joint(pred, t, k))
               .norm();
  return s / static_cast<double>((F - 3) * K) * fps * fps * fps / 100.0;
}

Interval bootstrap_mean_ci(const Eigen::VectorXd& values, int samples, uint64_t seed) {
  const Eigen::Index n = values.size();
  if (n == 0 || samples <= 0) return {};
  Stream stream(seed, 0, "metrics/bootstrap");
  std::vector<double> means(static_cast<size_t>(samples));
  for (int b = 0; b < samples; ++b) {
    double s = 0;
    for (Eigen::Index i = 0; i < n; ++i)
      s += values[static_cast<Eigen::Index>(stream.below(static_cast<uint64_t>(n)))];
    means[static_cast<size_t>(b)] = s / static_cast<double>(n);
  }
  std::sort(means.begin(), means.end());
  auto at = [&](double q) {
    return means[static_cast<size_t>(std::clamp(q * (samples - 1), 0.0, samples - 1.0))];
  };
  return {at(0.025), at(0.975)};
}

MetricReport evaluate_joints(const JointSequence& pred_in, const JointSequence& gt_in,
                             const MetricOptions& o) {
  check_same_shape(pred_in, gt_in, "evaluate");
  for (Eigen::Index i = 0; i < pred_in.size(); ++i)
    if (!std::isfinite(pred_in.data()[i]) || !std::isfinite(gt_in.data()[i]))
      throw InputError("evaluate: non-finite joint value at frame " + std::to_string(i / pred_in.cols()));
  // Root alignment uses the full skeleton (hips, pelvis), then the joint set is selected.
  const JointSequence pred = select_joints(root_aligned(pred_in, o.root_align), o.joint_set);
  const JointSequence gt = select_joints(root_aligned(gt_in, o.root_align), o.joint_set);
  MetricReport r;
  r.frames = static_cast<long>(gt.rows());
  r.joints = static_cast<int>(gt.cols() / 3);
  r.per_frame_mm = per_frame_error_mm(pred, gt);
  r.per_joint_mm = per_joint_error_mm(pred, gt);
  r.mpjpe_mm = r.frames ? r.per_frame_mm.mean() : 0.0;
  const Eigen::VectorXd pa = per_frame_error_mm(
      procrustes_aligned(select_joints(pred_in, o.joint_set), select_joints(gt_in, o.joint_set)),
      select_joints(gt_in, o.joint_set));
  r.pa_mpjpe_mm = r.frames ? pa.mean() : 0.0;
  for (double a : o.pck_thresholds) r.pck.push_back(pck(pred, gt, a));
  r.accel_mm_frame2 = accel_error_mm_frame2(pred, gt);
  r.accel_m_s2 = r.accel_mm_frame2 * 1e-3 * o.fps * o.fps;
  r.jitter = jitter(pred, o.fps);
  r.mpjpe_ci = bootstrap_mean_ci(r.per_frame_mm, o.bootstrap_samples, o.seed);
  r.pa_mpjpe_ci = bootstrap_mean_ci(pa, o.bootstrap_samples, o.seed + 1);
  return r;
}

double mpvpe_mm(const JointSequence& pred_vertices, const JointSequence& gt_vertices) {
  const Eigen::VectorXd e = per_frame_error_mm(pred_vertices, gt_vertices);
  return e.size() ? e.mean() : 0.0;
}

}  // namespace bml::eval
