#pragma once
// The physics-driven subject (scene.subject.drive: physics): the MuJoCo humanoid of the subject's
// body ("subject_" names) follows the kinematic motion with a critically damped PD servo per ball
// joint (gains from the subtree's inertia; the damping MuJoCo's own, implicit) and a residual force and torque at the root, capped so
// that contacts win: the ground and the occluders push the body off its motion. Its state reads
// back as an SMPL pose and translation, which become the ground truth.
//
// Conversions (frames.hpp's R_bw, world_from_body = T * W): the humanoid's bodies are world-aligned
// at rest, so a joint's MuJoCo rotation is R_bw L R_bw^T for SMPL's local rotation L, the root's
// world rotation W L_0 R_bw^T, and the root's position world_from_body * (J_rest[0] + trans).
#include <Eigen/Geometry>
#include <bml/bodies/skinning.hpp>
#include <deque>
#include <vector>

#include "skinned_actor.hpp"

struct mjModel_;
struct mjData_;

namespace bml::sim {

class SubjectTracker {
 public:
  // `target` is the kinematic subject (motion on the terrain, placement); it must outlive this.
  // The servos' damping is set as the model's joint damping, which MuJoCo integrates implicitly.
  SubjectTracker(mjModel_* model, mjData_* data, const SkinnedActor& target, double tracking_hz,
                 double root_tracking_hz);

  // The humanoid in the target's pose at time t, at rest (velocities zero).
  void reset(double t);
  // Generalised forces (qfrc_applied) for the step from the data's time on.
  void control();
  // Keeps the state just simulated (the last two seconds are kept).
  void record();

  // The simulated SMPL pose and translation at the recorded state nearest to t; the current
  // state's with `current`.
  bodies::Pose pose_at(double t) const;
  Eigen::Vector3d trans_at(double t) const;
  void current(bodies::Pose& pose, Eigen::Vector3d& trans) const;

 private:
  struct Joint {
    int smpl = 0;
    int qpos = 0, dof = 0;
    double kp = 0, kd = 0;
  };
  struct State {
    double t;
    bodies::Pose pose;
    Eigen::Vector3d trans;
  };
  // The target's local rotations (MuJoCo convention, per SMPL joint) and root position at t.
  void target_at(double t, std::vector<Eigen::Quaterniond>& local, Eigen::Vector3d& root) const;
  const State& nearest(double t) const;

  const mjModel_* m_;
  mjData_* d_;
  const SkinnedActor& target_;
  Eigen::Matrix3d W_, Rbw_;
  Eigen::Vector3d T_, rest_pelvis_;
  int root_body_ = -1, root_qpos_ = 0, root_dof_ = 0;
  double mass_ = 0, root_inertia_ = 0, root_w_ = 0;
  std::vector<Joint> joints_;
  std::deque<State> states_;
};

}  // namespace bml::sim
