#include "skinned_actor.hpp"

#include <algorithm>
#include <cmath>

namespace bml::sim {

namespace {
// Slices of one sweep (and the sweeps of one frame) reuse a handful of motion frames.
constexpr size_t kCachedFrames = 14;
}  // namespace

SkinnedActor::SkinnedActor(std::shared_ptr<const bodies::BodyModel> body, const Eigen::VectorXd& beta,
                           bodies::MotionClip motion, const Eigen::Isometry3d& world_from_body)
    : body_(std::move(body)),
      skinner_(body_->skinner(beta)),
      motion_(std::move(motion)),
      world_from_body_(world_from_body) {}

int SkinnedActor::nearest_frame(double t) const {
  return std::clamp(static_cast<int>(std::lround(t * motion_.fps)), 0, motion_.frames() - 1);
}

int SkinnedActor::floor_frame(double t) const {
  return std::clamp(static_cast<int>(std::floor(t * motion_.fps)), 0, motion_.frames() - 1);
}

void SkinnedActor::evict() {
  while (cache_.size() > kCachedFrames) cache_.pop_front();
}

const SkinnedActor::Posed& SkinnedActor::posed(int frame) {
  for (const auto& p : cache_)
    if (p.frame == frame) return p;
  Posed p{frame, skinner_.pose(motion_.pose(frame), motion_.trans.row(frame).transpose()), {}};
  for (Eigen::Index i = 0; i < p.body.vertices.rows(); ++i) p.box.extend(p.body.vertices.row(i).transpose());
  cache_.push_back(std::move(p));
  return cache_.back();
}

Eigen::AlignedBox3d SkinnedActor::bounds(double t0, double t1) {
  evict();
  const double last = static_cast<double>(motion_.frames() - 1);
  const int f0 = static_cast<int>(std::floor(std::clamp(t0 * motion_.fps, 0.0, last)));
  const int f1 = static_cast<int>(std::ceil(std::clamp(t1 * motion_.fps, 0.0, last)));
  // Blended vertices stay inside the union of the boxes of the frames around them.
  Eigen::AlignedBox3d box;
  for (int f = f0; f <= f1; ++f) box.extend(posed(f).box);
  Eigen::AlignedBox3d world;
  for (int k = 0; k < 8; ++k)
    world.extend(world_from_body_ * box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)));
  return world;
}

void SkinnedActor::skin(double t, float* xyz) {
  // Evict here, never between the two posed() calls: both references must stay valid.
  evict();
  const double x = std::clamp(t * motion_.fps, 0.0, static_cast<double>(motion_.frames() - 1));
  const int f0 = static_cast<int>(std::floor(x)), f1 = std::min(f0 + 1, motion_.frames() - 1);
  const double w = x - f0;
  const bodies::PosedBody& a = posed(f0).body;
  const bodies::PosedBody& b = posed(f1).body;
  const Eigen::Matrix3d R = world_from_body_.linear();
  const Eigen::Vector3d T = world_from_body_.translation();
  for (Eigen::Index i = 0; i < a.vertices.rows(); ++i) {
    const Eigen::Vector3d p = (1.0 - w) * a.vertices.row(i).transpose() + w * b.vertices.row(i).transpose();
    const Eigen::Vector3d q = R * p + T;
    for (int d = 0; d < 3; ++d) xyz[3 * i + d] = static_cast<float>(q[d]);
  }
}

void SkinnedActor::skin_pose(const bodies::Pose& pose, const Eigen::Vector3d& trans, float* xyz) const {
  const bodies::PosedBody p = skinner_.pose(pose, trans);
  for (Eigen::Index i = 0; i < p.vertices.rows(); ++i) {
    const Eigen::Vector3d q = world_from_body_ * p.vertices.row(i).transpose();
    for (int d = 0; d < 3; ++d) xyz[3 * i + d] = static_cast<float>(q[d]);
  }
}

bodies::Joints SkinnedActor::joints_of(const bodies::Pose& pose, const Eigen::Vector3d& trans) const {
  const bodies::Joints j = skinner_.pose(pose, trans).joints;
  bodies::Joints out;
  for (int k = 0; k < bodies::kNumJoints; ++k) out.row(k) = (world_from_body_ * j.row(k).transpose()).transpose();
  return out;
}

bodies::Joints SkinnedActor::joints_world(double t) const {
  // FK of the same motion frame as the pose at t, so that poses and joints agree exactly.
  const int f = nearest_frame(t);
  const bodies::Joints j = skinner_.pose(motion_.pose(f), motion_.trans.row(f).transpose()).joints;
  bodies::Joints out;
  for (int k = 0; k < bodies::kNumJoints; ++k) out.row(k) = (world_from_body_ * j.row(k).transpose()).transpose();
  return out;
}

Eigen::Vector3d SkinnedActor::pelvis_world(double t) {
  evict();
  return world_from_body_ * posed(floor_frame(t)).body.joints.row(0).transpose();
}

}  // namespace bml::sim
