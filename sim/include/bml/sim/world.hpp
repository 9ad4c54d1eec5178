#pragma once
// The simulated world of one sequence over time. MuJoCo holds the scene (the
// layout's generated MJCF: ground, static occluders, free ones stepped by mj_step,
// the subject's and pedestrians' kinematic proxies); the subject's and the
// pedestrians' skinned meshes follow their motions. pose(t) advances physics to
// t and mirrors every geometry into the ray caster.
#include <bml/bodies/body_model.hpp>
#include <bml/bodies/motion_clip.hpp>
#include <bml/scenes/layout.hpp>
#include <bml/sensors/ray_caster.hpp>
#include <bml/sensors/sweep.hpp>
#include <memory>
#include <optional>
#include <vector>

namespace bml::sim {

class SkinnedActor;

// The body and motion (flat-ground SMPL convention, like the subject's) of the layout's
// pedestrian of the same index.
struct PedestrianMotion {
  std::shared_ptr<const bodies::BodyModel> body;
  bodies::MotionClip motion;
};

// How the subject moves: playing its motion exactly, or as a MuJoCo humanoid tracking it
// (scene.subject.drive: physics; docs/scenes.md).
struct SubjectDrive {
  bool physics = false;
  double tracking_hz = 8.0;
  double root_tracking_hz = 3.0;
};

class SubjectTracker;

class World {
 public:
  World(const scenes::Layout& layout, std::shared_ptr<const bodies::BodyModel> body,
        bodies::MotionClip motion, double physics_hz, double ground_reflectivity,
        double subject_reflectivity, std::vector<PedestrianMotion> pedestrians = {}, const SubjectDrive& drive = {});
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Poses the caster for absolute time t. Times may repeat (the same slice of
  // another sweep) but never go backwards past the last new time.
  void pose(double t);
  // The same for a sweep's slice; the subject is disabled (not skinned) in slices whose rays
  // cannot reach it.
  void pose(const sensors::Slice& slice);

  // Everything (ground, occluders, pedestrians, subject); the subject's geometry in it, which
  // RayCaster::cast_only sees alone (the occlusion reference).
  sensors::RayCaster& full() { return *full_; }
  sensors::GeometryId subject_geometry() const { return subject_in_full_; }

  // World box holding the subject's mesh at every time in [t0, t1].
  Eigen::AlignedBox3d subject_bounds(double t0, double t1);
  // Subject joints at time t in the world frame (24 x 3): FK of pose_at(t).
  bodies::Joints joints_world(double t) const;
  // The joints of the motion the subject plays or tracks (equal to joints_world when kinematic).
  bodies::Joints target_joints_world(double t) const;
  // Pedestrian k's joints at time t in the world frame (24 x 3).
  bodies::Joints pedestrian_joints_world(size_t k, double t) const;
  size_t pedestrian_count() const { return pedestrians_.size(); }
  // The subject's pose and translation nearest to time t: the motion's frame, or with drive
  // physics the simulated state (times already simulated only).
  bodies::Pose pose_at(double t) const;
  Eigen::Vector3d trans_at(double t) const;
  const scenes::Layout& layout() const { return layout_; }

 private:
  struct Physics;
  // A pedestrian in the full caster, with its MuJoCo proxy.
  struct Walker {
    std::unique_ptr<SkinnedActor> actor;
    sensors::GeometryId geometry = -1;
    int mocap = -1;
    std::vector<float> vertices;
  };
  void pose(double t, const sensors::Slice* slice);
  void place_rigid(double t);
  void move_kinematic(double t);
  using CachedPoses = std::vector<std::pair<double, std::vector<Eigen::Isometry3d>>>::const_iterator;
  std::pair<CachedPoses, CachedPoses> cached_around(double t) const;

  scenes::Layout layout_;
  std::unique_ptr<SkinnedActor> subject_actor_;
  std::unique_ptr<SubjectTracker> tracker_;  // drive physics
  std::unique_ptr<sensors::RayCaster> full_;
  sensors::GeometryId subject_in_full_ = -1;
  std::vector<std::pair<size_t, sensors::GeometryId>> dynamic_occluders_;    // (layout box, geometry)
  std::vector<std::pair<size_t, sensors::GeometryId>> kinematic_occluders_;  // (layout occluder, geometry)
  std::vector<std::pair<size_t, sensors::GeometryId>> scheduled_occluders_;  // present only in their window
  std::vector<Walker> pedestrians_;
  std::unique_ptr<Physics> physics_;
  std::vector<float> vertices_;
  // Rigid poses per already simulated time (ascending), so repeated slice times reuse them.
  std::vector<std::pair<double, std::vector<Eigen::Isometry3d>>> pose_cache_;
};

}  // namespace bml::sim
