#pragma once
// A concrete, seeded arrangement of a scene for one sequence: where the sensor
// and the subject stand, the subject's shape, and every occluder.
// sample_layout() is a pure function of (spec, seed, sequence index) and the
// contents of the mesh files the spec names.
#include <Eigen/Geometry>
#include <bml/scenes/scene_spec.hpp>
#include <bml/scenes/terrain.hpp>
#include <bml/sensors/sensor_spec.hpp>
#include <bml/sensors/triangle_mesh.hpp>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace bml::scenes {

struct Occluder {
  std::string name;
  // Mesh occluders: the mesh in the base frame; null for boxes.
  std::shared_ptr<const sensors::TriangleMesh> mesh;
  Eigen::Vector3d size = Eigen::Vector3d::Ones();                    // extent x, y, z (a mesh's bounding box)
  Eigen::Isometry3d world_from_base = Eigen::Isometry3d::Identity();  // base centre
  double reflectivity = 0.3;
  bool dynamic = false;
  bool controlled = false;  // placed by the occlusion controller
  // Kinematic occluders (vehicles, passing panels) follow `path` (world xy) at `speed` m/s, back
  // and forth, turned along it and standing on the ground; world_from_base is their pose at t = 0.
  std::vector<Eigen::Vector2d> path;
  double speed = 0.0;
  // Or a pose per time (ascending), interpolated between samples and held beyond them.
  std::vector<std::pair<double, Eigen::Isometry3d>> track;
  bool kinematic() const { return path.size() >= 2 || !track.empty(); }
  // Scheduled occluders exist only from `from_s` until (before) `until_s`.
  double from_s = -INFINITY, until_s = INFINITY;
  bool scheduled() const { return std::isfinite(from_s) || std::isfinite(until_s); }
  bool present_at(double t) const { return t >= from_s && t < until_s; }
  Eigen::Isometry3d pose_at(double t, const Terrain& terrain) const;
};

// Another person in the scene, placed like the subject (world_from_body = translation * yaw *
// body_to_world()); the simulator drives it with its own motion.
struct Pedestrian {
  std::string name;
  Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();
  Eigen::VectorXd beta;
  double reflectivity = 0.45;
  double time_offset_s = 0.0;  // where in a shared motion file (BVH) it starts
};

struct Layout {
  Terrain terrain;  // sensor, occluders and the subject's motion stand on it
  Eigen::Isometry3d world_from_sensor = Eigen::Isometry3d::Identity();
  // Subject placement: world_from_body = translation * yaw * body_to_world(), at z = 0 (the
  // motion carries the ground's height: on_terrain()).
  Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();
  Eigen::VectorXd beta;
  std::vector<double> part_reflectivity;  // the subject's, per SMPL body part (24)
  double subject_distance_m = 0.0;
  double subject_azimuth_rad = 0.0;
  std::vector<Occluder> occluders;
  std::vector<Pedestrian> pedestrians;
};

Layout sample_layout(const SceneSpec& scene, const sensors::SensorSpec& sensor, uint64_t seed,
                     uint64_t sequence);

// The box the occlusion controller sizes: between sensor and subject start, of height `height_m`.
Occluder occluder_wall(const SceneSpec& scene, const Layout& layout, double height_m);
// The panel of the `passing` mode: 1.9 m tall, `width_m` wide, a third of the way from the subject
// to the sensor; at t = 0 its leading edge is 0.5 m before the line of sight, it crosses it at
// 1.5 m/s and then sweeps back and forth across the subject's area.
Occluder occluder_passing(const SceneSpec& scene, const Layout& layout, double width_m);
// The panel of the `joints` mode: `side_m` square, a third of the way from the chosen joints'
// centre (`targets`: world points over time) to the sensor, facing it, following them.
Occluder occluder_over_joints(const Layout& layout, double side_m,
                              const std::vector<std::pair<double, Eigen::Vector3d>>& targets);
// The controller's occluder of the scene's occlusion mode at size `size` (height, width or side;
// `targets` for mode joints), and the largest size it searches.
Occluder controlled_occluder(const SceneSpec& scene, const Layout& layout, double size,
                             const std::vector<std::pair<double, Eigen::Vector3d>>& targets = {});
double controlled_size_limit(const SceneSpec& scene);

}  // namespace bml::scenes
