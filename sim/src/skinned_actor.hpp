#pragma once
// A skinned person in the world: a body with its shape, a motion (ground height included) and the
// placement world_from_body. Frames of the motion are skinned once and reused; vertices at a time
// blend the two frames around it.
#include <Eigen/Geometry>
#include <bml/bodies/body_model.hpp>
#include <bml/bodies/motion_clip.hpp>
#include <deque>
#include <memory>
#include <vector>

namespace bml::sim {

class SkinnedActor {
 public:
  SkinnedActor(std::shared_ptr<const bodies::BodyModel> body, const Eigen::VectorXd& beta, bodies::MotionClip motion,
               const Eigen::Isometry3d& world_from_body);

  const bodies::BodyModel& body() const { return *body_; }
  const bodies::Skinner& skinner() const { return skinner_; }
  const bodies::MotionClip& motion() const { return motion_; }
  const Eigen::Isometry3d& world_from_body() const { return world_from_body_; }

  // The motion frame nearest to t, and the one at or before t.
  int nearest_frame(double t) const;
  int floor_frame(double t) const;
  // World box holding the mesh at every time in [t0, t1].
  Eigen::AlignedBox3d bounds(double t0, double t1);
  // World vertices at time t into xyz (3 floats per vertex).
  void skin(double t, float* xyz);
  // World vertices of any pose and translation (not cached), and its world joints.
  void skin_pose(const bodies::Pose& pose, const Eigen::Vector3d& trans, float* xyz) const;
  bodies::Joints joints_of(const bodies::Pose& pose, const Eigen::Vector3d& trans) const;
  // World joints (24 x 3) of the motion frame nearest to t.
  bodies::Joints joints_world(double t) const;
  // The pelvis of the frame at or before t, in the world.
  Eigen::Vector3d pelvis_world(double t);

 private:
  struct Posed {
    int frame;
    bodies::PosedBody body;
    Eigen::AlignedBox3d box;  // of the vertices, body frame
  };
  const Posed& posed(int frame);
  void evict();

  std::shared_ptr<const bodies::BodyModel> body_;
  bodies::Skinner skinner_;
  bodies::MotionClip motion_;
  Eigen::Isometry3d world_from_body_;
  std::deque<Posed> cache_;
};

}  // namespace bml::sim
