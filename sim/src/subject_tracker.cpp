#include "subject_tracker.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <bml/bodies/frames.hpp>
#include <bml/bodies/skeleton.hpp>
#include <cmath>
#include <string>

#include "bml/core/error.hpp"

namespace bml::sim {
namespace {

// Seconds between the two target samples a feed-forward velocity is taken from.
constexpr double kVelocityStep = 0.01;
constexpr double kGravity = 9.81;

Eigen::Quaterniond from_axis_angle(const Eigen::Vector3d& r) {
  const double a = r.norm();
  return a > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(a, r / a)) : Eigen::Quaterniond::Identity();
}

// The rotation vector of q (angle in [0, pi]).
Eigen::Vector3d log_of(Eigen::Quaterniond q) {
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Eigen::AngleAxisd a(q.normalized());
  return a.angle() * a.axis();
}

Eigen::Quaterniond read_quat(const double* q) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
}

void write_quat(const Eigen::Quaterniond& q, double* out) {
  out[0] = q.w(), out[1] = q.x(), out[2] = q.y(), out[3] = q.z();
}

Eigen::Vector3d capped(const Eigen::Vector3d& v, double limit) {
  const double n = v.norm();
  return n > limit ? Eigen::Vector3d(v * (limit / n)) : v;
}

}  // namespace

SubjectTracker::SubjectTracker(mjModel_* model, mjData_* data, const SkinnedActor& target, double tracking_hz,
                               double root_tracking_hz)
    : m_(model), d_(data), target_(target) {
  W_ = target.world_from_body().linear();
  T_ = target.world_from_body().translation();
  Rbw_ = bodies::body_to_world_rotation();
  rest_pelvis_ = target.skinner().rest_joints().row(0).transpose();
  const int root = mj_name2id(m_, mjOBJ_JOINT, "subject_root");
  if (root < 0) throw RuntimeError("world: the scene has no subject humanoid (joint subject_root)");
  root_body_ = m_->jnt_bodyid[root];
  root_qpos_ = m_->jnt_qposadr[root];
  root_dof_ = m_->jnt_dofadr[root];
  mass_ = m_->body_subtreemass[root_body_];
  root_w_ = 2 * M_PI * root_tracking_hz;

  // Gains from each joint's subtree at rest: mass times squared distance to its centre of mass.
  mj_resetData(m_, d_);
  mj_forward(m_, d_);
  const double w = 2 * M_PI * tracking_hz;
  for (int k = 1; k < bodies::kNumJoints; ++k) {
    const std::string name = "subject_" + std::string(bodies::kJointNames[static_cast<size_t>(k)]);
    const int j = mj_name2id(m_, mjOBJ_JOINT, name.c_str());
    if (j < 0 || m_->jnt_type[j] != mjJNT_BALL) throw RuntimeError("world: subject humanoid lacks ball joint " + name);
    const int b = m_->jnt_bodyid[j];
    const Eigen::Vector3d com = Eigen::Vector3d::Map(d_->subtree_com + 3 * b);
    const Eigen::Vector3d at = Eigen::Vector3d::Map(d_->xpos + 3 * b);
    const double inertia = m_->body_subtreemass[b] * std::max((com - at).squaredNorm(), 0.05 * 0.05);
    joints_.push_back({k, m_->jnt_qposadr[j], m_->jnt_dofadr[j], inertia * w * w, 2 * inertia * w});
    for (int i = 0; i < 3; ++i) model->dof_damping[m_->jnt_dofadr[j] + i] = joints_.back().kd;
  }
  const Eigen::Vector3d root_at = Eigen::Vector3d::Map(d_->xpos + 3 * root_body_);
  for (int b = 0; b < m_->nbody; ++b) {
    int up = b;
    while (up > 0 && up != root_body_) up = m_->body_parentid[up];
    if (up == root_body_)
      root_inertia_ += m_->body_mass[b] * (Eigen::Vector3d::Map(d_->xipos + 3 * b) - root_at).squaredNorm();
  }
  root_inertia_ = std::max(root_inertia_, 0.1 * mass_ * 0.1);
}

void SubjectTracker::target_at(double t, std::vector<Eigen::Quaterniond>& local, Eigen::Vector3d& root) const {
  const bodies::MotionClip& clip = target_.motion();
  const double x = std::clamp(t * clip.fps, 0.0, static_cast<double>(clip.frames() - 1));
  const int f0 = static_cast<int>(std::floor(x)), f1 = std::min(f0 + 1, clip.frames() - 1);
  const double u = x - f0;
  local.resize(bodies::kNumJoints);
  for (int k = 0; k < bodies::kNumJoints; ++k) {
    const Eigen::Quaterniond a = from_axis_angle(clip.poses.row(f0).segment<3>(3 * k).transpose());
    const Eigen::Quaterniond b = from_axis_angle(clip.poses.row(f1).segment<3>(3 * k).transpose());
    const Eigen::Matrix3d L = a.slerp(u, b).toRotationMatrix();
    // MuJoCo's local rotation of each joint; the root's is its world rotation.
    local[static_cast<size_t>(k)] =
        Eigen::Quaterniond(k == 0 ? Eigen::Matrix3d(W_ * L * Rbw_.transpose()) : Eigen::Matrix3d(Rbw_ * L * Rbw_.transpose()));
  }
  const Eigen::Vector3d trans = (1 - u) * clip.trans.row(f0).transpose() + u * clip.trans.row(f1).transpose();
  root = W_ * (rest_pelvis_ + trans) + T_;
}

void SubjectTracker::reset(double t) {
  std::vector<Eigen::Quaterniond> local;
  Eigen::Vector3d root;
  target_at(t, local, root);
  for (int i = 0; i < 3; ++i) d_->qpos[root_qpos_ + i] = root[i];
  write_quat(local[0], d_->qpos + root_qpos_ + 3);
  for (const Joint& j : joints_) write_quat(local[static_cast<size_t>(j.smpl)], d_->qpos + j.qpos);
  mju_zero(d_->qvel, m_->nv);
  mj_forward(m_, d_);
  states_.clear();
  record();
}

void SubjectTracker::control() {
  std::vector<Eigen::Quaterniond> now, next;
  Eigen::Vector3d root, root_next;
  target_at(d_->time, now, root);
  target_at(d_->time + kVelocityStep, next, root_next);
  mju_zero(d_->qfrc_applied, m_->nv);
  // Ball joints: error and velocities in the child's frame, which is where their dofs act.
  for (const Joint& j : joints_) {
    const Eigen::Quaterniond q = read_quat(d_->qpos + j.qpos);
    const Eigen::Quaterniond& goal = now[static_cast<size_t>(j.smpl)];
    const Eigen::Vector3d error = log_of(q.conjugate() * goal);
    const Eigen::Vector3d goal_w = log_of(goal.conjugate() * next[static_cast<size_t>(j.smpl)]) / kVelocityStep;
    // The damping toward zero velocity is MuJoCo's (implicit, stable); its feed-forward part is ours.
    const Eigen::Vector3d torque = j.kp * error + j.kd * goal_w;
    for (int i = 0; i < 3; ++i) d_->qfrc_applied[j.dof + i] = torque[i];
  }
  // Root: a residual wrench in the world, capped so that the ground and obstacles prevail.
  const Eigen::Vector3d p = Eigen::Vector3d::Map(d_->qpos + root_qpos_);
  const Eigen::Quaterniond G = read_quat(d_->qpos + root_qpos_ + 3);
  const Eigen::Vector3d v = Eigen::Vector3d::Map(d_->qvel + root_dof_);
  const Eigen::Vector3d w_world = G * Eigen::Vector3d::Map(d_->qvel + root_dof_ + 3);
  const Eigen::Vector3d goal_v = (root_next - root) / kVelocityStep;
  const Eigen::Vector3d goal_w = log_of(next[0] * now[0].conjugate()) / kVelocityStep;
  const double k = root_w_ * root_w_;
  // It carries the body's weight (the legs' servos know nothing of the load), plus the PD.
  const Eigen::Vector3d force = capped(
      mass_ * (kGravity * Eigen::Vector3d::UnitZ() + k * (root - p) + 2 * root_w_ * (goal_v - v)), 2.0 * mass_ * kGravity);
  const Eigen::Vector3d torque = capped(
      root_inertia_ * (k * log_of(now[0] * G.conjugate()) + 2 * root_w_ * (goal_w - w_world)), 0.3 * mass_ * kGravity);
  double f[3] = {force.x(), force.y(), force.z()}, tq[3] = {torque.x(), torque.y(), torque.z()};
  double at[3] = {p.x(), p.y(), p.z()};
  mj_applyFT(m_, d_, f, tq, at, root_body_, d_->qfrc_applied);
}

void SubjectTracker::current(bodies::Pose& pose, Eigen::Vector3d& trans) const {
  pose.resize(3 * bodies::kNumJoints);
  const Eigen::Matrix3d G = read_quat(d_->qpos + root_qpos_ + 3).toRotationMatrix();
  pose.segment<3>(0) = log_of(Eigen::Quaterniond(Eigen::Matrix3d(W_.transpose() * G * Rbw_)));
  for (const Joint& j : joints_) {
    const Eigen::Matrix3d M = read_quat(d_->qpos + j.qpos).toRotationMatrix();
    pose.segment<3>(3 * j.smpl) = log_of(Eigen::Quaterniond(Eigen::Matrix3d(Rbw_.transpose() * M * Rbw_)));
  }
  const Eigen::Vector3d p = Eigen::Vector3d::Map(d_->qpos + root_qpos_);
  trans = W_.transpose() * (p - T_) - rest_pelvis_;
}

void SubjectTracker::record() {
  State s{d_->time, {}, {}};
  current(s.pose, s.trans);
  states_.push_back(std::move(s));
  while (states_.size() > 2 && states_.front().t < d_->time - 2.0) states_.pop_front();
}

const SubjectTracker::State& SubjectTracker::nearest(double t) const {
  const auto after = std::lower_bound(states_.begin(), states_.end(), t,
                                      [](const State& s, double time) { return s.t < time; });
  if (after == states_.begin()) return *after;
  if (after == states_.end()) return states_.back();
  return (t - std::prev(after)->t <= after->t - t) ? *std::prev(after) : *after;
}

bodies::Pose SubjectTracker::pose_at(double t) const {
  return nearest(t).pose;
}

Eigen::Vector3d SubjectTracker::trans_at(double t) const {
  return nearest(t).trans;
}

}  // namespace bml::sim
