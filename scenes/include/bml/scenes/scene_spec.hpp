#pragma once
// The scene section of a generator config: ground, occluders (explicit and
// random clutter, static or physics-driven), the subject, and the ranges the
// layout is randomised over. World frame: Z up, metres; the sensor stands at
// the origin's xy and looks along +X at yaw 0.
#include <bml/core/config.hpp>
#include <string>
#include <vector>

namespace bml::scenes {

// An occluder placed explicitly: a box (wall, pillar and box are boxes of different
// proportions) or a mesh imported through assimp, placed by the centre of its base.
struct OccluderSpec {
  std::string kind = "box";
  std::vector<double> size_m = {1.0, 1.0, 1.0};
  cfg::FilePath mesh_file;
  double scale = 1.0;
  std::string up_axis = "z";
  std::vector<double> position_m = {5.0, 0.0, 0.0};  // centre of the base; z above the ground
  double yaw_deg = 0.0;
  double reflectivity = 0.3;
  bool dynamic = false;  // a free rigid body stepped by MuJoCo physics
  std::vector<double> path_m;  // x0, y0, x1, y1, ...: a kinematic occluder's path (vehicle, pedestrian)
  double speed_mps = 1.4;

  template <class V>
  void visit(V& v) {
    v.field("kind", kind, cfg::doc("shape").one_of({"box", "wall", "pillar", "mesh"}));
    v.field("size_m", size_m, cfg::doc("extent x, y, z (boxes)").in("m").above(0));
    v.field("mesh_file", mesh_file, cfg::doc("mesh for kind: mesh (OBJ, PLY, glTF/GLB, FBX, STL)").existing());
    v.field("scale", scale, cfg::doc("mesh units to metres (kind: mesh)").range(1e-6, 1e6));
    v.field("up_axis", up_axis, cfg::doc("the mesh's up axis; y for glTF and most exports").one_of({"z", "y"}));
    v.field("position_m", position_m, cfg::doc("centre of the base x, y, and z above the ground").in("m"));
    v.field("yaw_deg", yaw_deg, cfg::doc("rotation about Z").in("deg"));
    v.field("reflectivity", reflectivity, cfg::doc("Lambertian reflectivity").range(0, 1));
    v.field("dynamic", dynamic, cfg::doc("free rigid body moved by MuJoCo physics"));
    v.field("path_m", path_m,
            cfg::doc("x0, y0, x1, y1, ...: moves along these world points, back and forth, turned along them "
                     "(kinematic; empty: stands at position_m)")
                .in("m"));
    v.field("speed_mps", speed_mps, cfg::doc("speed along path_m").in("m/s").range(0.01, 100));
  }
};

// Random boxes scattered around the sensor, away from the subject.
struct ClutterSpec {
  int count = 20;
  double min_radius_m = 3.0;
  double max_radius_m = 40.0;
  double min_size_m = 0.3;
  double max_size_m = 2.5;
  double dynamic_fraction = 0.2;
  double keep_out_m = 1.5;  // no clutter this close to the subject's path

  template <class V>
  void visit(V& v) {
    v.field("count", count, cfg::doc("number of random boxes").range(0, 1000));
    v.field("min_radius_m", min_radius_m, cfg::doc("nearest distance from the sensor").in("m").at_least(0));
    v.field("max_radius_m", max_radius_m, cfg::doc("farthest distance from the sensor").in("m").above(0));
    v.field("min_size_m", min_size_m, cfg::doc("smallest box edge").in("m").above(0));
    v.field("max_size_m", max_size_m, cfg::doc("largest box edge").in("m").above(0));
    v.field("dynamic_fraction", dynamic_fraction, cfg::doc("fraction dropped as physics bodies").range(0, 1));
    v.field("keep_out_m", keep_out_m, cfg::doc("clearance around the subject's path").in("m").at_least(0));
  }
};

struct SubjectSpec {
  std::string body = "open";
  std::string motion = "procedural";
  cfg::FilePath motion_file;
  std::vector<std::string> actions;  // procedural: empty = drawn from the library
  std::string path = "random_walk";
  double motion_fps = 120.0;  // rate the motion is generated at (rolling shutter interpolates)
  double min_distance_m = 3.0;
  double max_distance_m = 30.0;
  double reflectivity = 0.45;
  std::vector<double> part_reflectivity;  // per SMPL body part (24, joint order); empty: `reflectivity`
  double reflectivity_jitter = 0.0;       // per part and sequence, uniform within +-
  bool random_shape = true;
  std::string drive = "kinematic";
  double tracking_hz = 8.0;       // drive physics: natural frequency of each joint's PD servo
  double root_tracking_hz = 3.0;  // and of the root's residual wrench

  template <class V>
  void visit(V& v) {
    v.field("body", body, cfg::doc("'open' (procedural body), an SMPL .npz path or a MakeHuman folder"));
    v.field("drive", drive,
            cfg::doc("kinematic: the body plays its motion exactly; physics: a MuJoCo humanoid of the body's shape "
                     "tracks the motion with PD servos and a capped root wrench, colliding with the ground and the "
                     "occluders, and the ground truth is what it did")
                .one_of({"kinematic", "physics"}));
    v.field("tracking_hz", tracking_hz,
            cfg::doc("drive physics: natural frequency of the joint servos (critically damped)").in("Hz").range(0.5, 40));
    v.field("root_tracking_hz", root_tracking_hz,
            cfg::doc("drive physics: natural frequency of the root's residual force and torque").in("Hz").range(0.1, 20));
    v.field("motion", motion, cfg::doc("motion source").one_of({"procedural", "bvh"}));
    v.field("motion_file", motion_file, cfg::doc("BVH file for motion: bvh").existing());
    v.field("actions", actions, cfg::doc("procedural actions to play (empty: drawn from the library)"));
    v.field("path", path, cfg::doc("procedural path").one_of({"straight", "curved", "random_walk"}));
    v.field("motion_fps", motion_fps, cfg::doc("rate the motion is sampled at").in("Hz").range(10, 1000));
    v.field("min_distance_m", min_distance_m,
            cfg::doc("nearest start distance from the sensor").in("m").range(0.5, 200));
    v.field("max_distance_m", max_distance_m,
            cfg::doc("farthest start distance from the sensor").in("m").range(0.5, 200));
    v.field("reflectivity", reflectivity, cfg::doc("skin/clothing reflectivity").range(0, 1));
    v.field("part_reflectivity", part_reflectivity,
            cfg::doc("reflectivity per body part, 24 values in SMPL joint order (empty: reflectivity everywhere)")
                .range(0, 1));
    v.field("reflectivity_jitter", reflectivity_jitter,
            cfg::doc("per-sequence random offset of each part's reflectivity, uniform within +-").range(0, 0.5));
    v.field("random_shape", random_shape, cfg::doc("draw beta from the shape sampler (else beta = 0)"));
  }
};

// Other people walking through the scene: skinned bodies driven by a motion source, placed
// around the sensor and headed so that their path misses the subject's area.
struct PedestrianSpec {
  int count = 0;
  double min_radius_m = 3.0;
  double max_radius_m = 20.0;
  std::string body = "open";
  std::string motion = "procedural";
  cfg::FilePath motion_file;
  std::vector<std::string> actions = {"walk"};
  std::string path = "straight";
  double reflectivity = 0.45;
  bool random_shape = true;
  double keep_out_m = 1.0;  // clearance between a pedestrian's path and the subject's area

  template <class V>
  void visit(V& v) {
    v.field("count", count, cfg::doc("number of pedestrians").range(0, 100));
    v.field("min_radius_m", min_radius_m, cfg::doc("nearest start distance from the sensor").in("m").at_least(0));
    v.field("max_radius_m", max_radius_m, cfg::doc("farthest start distance from the sensor").in("m").above(0));
    v.field("body", body, cfg::doc("'open' (procedural body), an SMPL .npz path or a MakeHuman folder"));
    v.field("motion", motion, cfg::doc("motion source").one_of({"procedural", "bvh"}));
    v.field("motion_file", motion_file, cfg::doc("BVH file for motion: bvh (each pedestrian starts at its own offset)").existing());
    v.field("actions", actions, cfg::doc("procedural actions to play (empty: drawn from the library)"));
    v.field("path", path, cfg::doc("procedural path").one_of({"straight", "curved", "random_walk"}));
    v.field("reflectivity", reflectivity, cfg::doc("skin/clothing reflectivity").range(0, 1));
    v.field("random_shape", random_shape, cfg::doc("draw each pedestrian's beta from the shape sampler (else 0)"));
    v.field("keep_out_m", keep_out_m,
            cfg::doc("clearance between a pedestrian's heading line and the subject's walking area").in("m").at_least(0));
  }
};

// Sensor mount randomisation (the sensor model itself is the sensor section).
struct MountSpec {
  double min_height_m = 0.5;
  double max_height_m = 3.0;
  double max_tilt_deg = 10.0;

  template <class V>
  void visit(V& v) {
    v.field("min_height_m", min_height_m, cfg::doc("lowest sensor height").in("m").range(0.1, 20));
    v.field("max_height_m", max_height_m, cfg::doc("highest sensor height").in("m").range(0.1, 20));
    v.field("max_tilt_deg", max_tilt_deg, cfg::doc("largest downward tilt").in("deg").range(0, 60));
  }
};

// Controlled external occlusion: a wall between sensor and subject sized until
// the measured mean occlusion of the sequence is within tolerance of the target.
struct OcclusionSpec {
  double target = -1.0;  // < 0: uncontrolled
  double tolerance = 0.05;
  std::string mode = "lower_body_wall";
  int probe_every = 3;  // frames measured while searching
  std::vector<double> schedule;  // t0 = 0, r0, t1, r1, ...: target r_k from t_k (s) on; replaces target
  std::vector<std::string> joints = {"left_elbow", "left_wrist", "left_hand"};  // mode: joints

  template <class V>
  void visit(V& v) {
    v.field("target", target,
            cfg::doc("target mean occlusion ratio in [0, 0.9]; negative = off").range(-1, 0.9));
    v.field("tolerance", tolerance, cfg::doc("accepted distance to the target").range(0.001, 0.5));
    v.field("mode", mode,
            cfg::doc("occluder the controller sizes: a wall's height (lower_body_wall), the width of a panel "
                     "passing back and forth across the line of sight (passing), or a square panel that keeps "
                     "itself between the sensor and the chosen joints (joints)")
                .one_of({"lower_body_wall", "passing", "joints"}));
    v.field("probe_every", probe_every, cfg::doc("measure every n-th frame while searching").range(1, 100));
    v.field("schedule", schedule,
            cfg::doc("0, r0, t1, r1, ...: target r_k from t_k seconds on, one occluder sized per piece (replaces "
                     "target; empty: target for the whole sequence)"));
    v.field("joints", joints, cfg::doc("mode joints: SMPL joint names hidden for the whole sequence"));
  }
};

// The ground: a plane, a slope, or uneven terrain (smooth random bumps on an optional slope),
// fine-gridded within `extent_m` of the origin and flat (or the slope's plane) beyond.
struct GroundSpec {
  std::string kind = "plane";
  double slope_deg = 0.0;
  double slope_azimuth_deg = 0.0;  // direction of steepest ascent, from +X towards +Y
  double amplitude_m = 0.3;        // heightfield: bumps stay within +-amplitude
  double wavelength_m = 8.0;       // heightfield: longest wavelength of the bumps
  double extent_m = 60.0;          // half-width of the terrain grid (slope and heightfield)
  double cell_m = 0.5;

  template <class V>
  void visit(V& v) {
    v.field("kind", kind, cfg::doc("ground shape").one_of({"plane", "slope", "heightfield"}));
    v.field("slope_deg", slope_deg, cfg::doc("inclination (slope, heightfield)").in("deg").range(0, 30));
    v.field("slope_azimuth_deg", slope_azimuth_deg,
            cfg::doc("direction the ground rises towards, from +X towards +Y").in("deg"));
    v.field("amplitude_m", amplitude_m, cfg::doc("heightfield: largest bump height").in("m").range(0, 5));
    v.field("wavelength_m", wavelength_m, cfg::doc("heightfield: longest bump wavelength").in("m").range(0.5, 1000));
    v.field("extent_m", extent_m,
            cfg::doc("half-width of the terrain grid around the sensor; physics bodies must stay inside")
                .in("m")
                .range(5, 500));
    v.field("cell_m", cell_m, cfg::doc("terrain grid cell").in("m").range(0.05, 10));
  }
};

struct DropSpec {
  double probability = 0.0;
  double mean_burst = 1.0;

  template <class V>
  void visit(V& v) {
    v.field("probability", probability, cfg::doc("probability a frame starts a drop burst").range(0, 1));
    v.field("mean_burst", mean_burst, cfg::doc("mean burst length in frames (geometric)").range(1, 1000));
  }
};

struct SceneSpec {
  GroundSpec ground;
  std::vector<OccluderSpec> occluders;
  ClutterSpec clutter;
  PedestrianSpec pedestrians;
  SubjectSpec subject;
  MountSpec mount;
  OcclusionSpec occlusion;
  DropSpec frame_drops;
  double ground_reflectivity = 0.2;
  double physics_hz = 500.0;

  template <class V>
  void visit(V& v) {
    v.section("ground", ground, "ground shape");
    v.list("occluders", occluders, "explicit occluders");
    v.section("clutter", clutter, "random boxes");
    v.section("pedestrians", pedestrians, "other people walking through the scene");
    v.section("subject", subject, "the captured person");
    v.section("mount", mount, "sensor mount randomisation");
    v.section("occlusion", occlusion, "controlled occlusion");
    v.section("frame_drops", frame_drops, "dropped frames (kept, flagged)");
    v.field("ground_reflectivity", ground_reflectivity, cfg::doc("ground reflectivity").range(0, 1));
    v.field("physics_hz", physics_hz, cfg::doc("MuJoCo step rate").in("Hz").range(200, 5000));
  }
};

// InputError for combinations a field check cannot see (min > max, vector sizes, missing files).
void validate(const SceneSpec& spec);

}  // namespace bml::scenes
