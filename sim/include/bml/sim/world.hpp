#pragma once
// The simulated world of one sequence over time. MuJoCo holds the scene (the
// layout's generated MJCF: ground, static occluders, free ones stepped by mj_step,
// the subject's kinematic proxy); the subject's skinned mesh follows its motion.
// pose(t) advances physics to t and mirrors every geometry into the ray casters.
#include <bml/bodies/body_model.hpp>
#include <bml/bodies/motion_clip.hpp>
#include <bml/scenes/layout.hpp>
#include <bml/sensors/ray_caster.hpp>
#include <bml/sensors/sweep.hpp>
#include <deque>
#include <memory>
#include <optional>
#include <vector>

namespace bml::sim {

class World {
 public:
  World(const scenes::Layout& layout, std::shared_ptr<const bodies::BodyModel> body,
        bodies::MotionClip motion, double physics_hz, double ground_reflectivity,
        double subject_reflectivity);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Poses both casters for absolute time t. Times may repeat (the same slice of
  // another sweep) but never go backwards past the last new time.
  void pose(double t);
  // The same for a sweep's slice; the subject is disabled (not skinned) in slices whose rays
  // cannot reach it.
  void pose(const sensors::Slice& slice);

  // Everything (ground, occluders, subject), and the subject alone (occlusion reference).
  sensors::RayCaster& full() { return *full_; }
  sensors::RayCaster& subject_only() { return *subject_; }

  // World box holding the subject's mesh at every time in [t0, t1].
  Eigen::AlignedBox3d subject_bounds(double t0, double t1);
  // Subject joints at time t in the world frame (24 x 3): FK of the motion frame of pose_at(t).
  bodies::Joints joints_world(double t) const;
  // The motion's pose and translation nearest to time t.
  bodies::Pose pose_at(double t) const;
  Eigen::Vector3d trans_at(double t) const;
  const scenes::Layout& layout() const { return layout_; }

 private:
  struct Physics;
  struct Posed {
    int frame;
    bodies::PosedBody body;
    Eigen::AlignedBox3d box;  // of the vertices, body frame
  };
  void pose(double t, const sensors::Slice* slice);
  void skin(double t);
  void place_rigid(double t);
  void move_kinematic(double t);
  const Posed& posed(int frame);

  scenes::Layout layout_;
  std::shared_ptr<const bodies::BodyModel> body_;
  bodies::MotionClip motion_;
  bodies::Skinner skinner_;
  std::unique_ptr<sensors::RayCaster> full_, subject_;
  sensors::GeometryId subject_in_full_ = -1, subject_alone_ = -1;
  std::vector<std::pair<size_t, sensors::GeometryId>> dynamic_occluders_;    // (layout box, geometry)
  std::vector<std::pair<size_t, sensors::GeometryId>> kinematic_occluders_;  // (layout occluder, geometry)
  std::vector<std::pair<size_t, sensors::GeometryId>> scheduled_occluders_;  // present only in their window
  std::unique_ptr<Physics> physics_;
  std::vector<float> vertices_;
  std::deque<Posed> posed_cache_;
  // Rigid poses per already simulated time, so repeated slice times reuse them.
  std::vector<std::pair<double, std::vector<Eigen::Isometry3d>>> pose_cache_;
};

}  // namespace bml::sim
