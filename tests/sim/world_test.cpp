#include "bml/sim/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "bml/bodies/procedural_motion.hpp"
#include "bml/scenes/layout.hpp"
#include "bml/sensors/sensor_spec.hpp"
#include "bml/sim/occlusion_meter.hpp"
#include "bml/testsupport/shared_data.hpp"
#include "clear_view.hpp"

namespace {

// A 4 x 0.2 x 1 m wall as OBJ, its corner at the origin.
std::filesystem::path wall_obj(const std::filesystem::path& dir) {
  const auto file = dir / "wall.obj";
  std::ofstream out(file);
  for (int i = 0; i < 8; ++i) out << "v " << 0.2 * (i & 1) << " " << 4.0 * ((i >> 1) & 1) << " " << ((i >> 2) & 1) << "\n";
  out << "f 1 3 2\nf 2 3 4\nf 5 6 7\nf 6 8 7\nf 1 2 5\nf 2 6 5\nf 3 7 4\nf 4 7 8\nf 1 5 3\nf 3 5 7\nf 2 4 6\nf 4 8 6\n";
  return file;
}

// The same wall as a box or as the mesh, static or dropped onto the ground by physics, hides as much
// of the subject: the mesh's base frame and its MuJoCo body agree with the box's.
TEST(World, MeshOccluderHidesTheSubjectLikeTheBoxItWasMadeFrom) {
  const auto dir = bml::test::scratch_dir();
  bml::scenes::SceneSpec scene = bml::test::clear_view_scene();
  const bml::sensors::SensorSpec sensor = bml::test::clear_view_sensor();
  const auto open = bml::scenes::sample_layout(scene, sensor, 5, 0);
  const double a = open.subject_azimuth_rad;

  // Walls 3 m out on the line of sight, across it.
  bml::scenes::OccluderSpec box;
  box.size_m = {0.2, 4.0, 1.0};
  box.position_m = {3 * std::cos(a), 3 * std::sin(a), 0};
  box.yaw_deg = a * 180 / M_PI;
  bml::scenes::OccluderSpec mesh = box;
  mesh.kind = "mesh";
  mesh.mesh_file.resolved = wall_obj(dir);
  mesh.mesh_file.text = mesh.mesh_file.resolved.string();

  const auto body = bml::bodies::open_body();
  const auto motion = bml::test::idle_motion();
  const bml::sensors::FiringSchedule schedule(bml::sensors::resolve_sensor(sensor));
  bml::sim::OcclusionMeter meter(schedule, 4);
  const auto ratio = [&](bml::scenes::OccluderSpec o, bool dynamic) {
    o.dynamic = dynamic;
    // Dynamic walls are dropped from 2 cm; every wall is measured at 0.8 s, once they have settled.
    if (dynamic) o.position_m[2] = 0.02;
    scene.occluders = {o};
    const auto layout = bml::scenes::sample_layout(scene, sensor, 5, 0);
    EXPECT_NEAR(layout.subject_azimuth_rad, a, 1e-12);
    bml::sim::World world(layout, body, motion, 500, 0.2, 0.5);
    const auto pose = [&](double) { return layout.world_from_sensor; };
    return meter.measure(world, pose, 0, 0.8).ratio;
  };
  const double static_box = ratio(box, false);
  EXPECT_GT(static_box, 0.15);
  EXPECT_LT(static_box, 0.95);
  EXPECT_NEAR(ratio(mesh, false), static_box, 0.02);
  EXPECT_NEAR(ratio(box, true), static_box, 0.03);
  EXPECT_NEAR(ratio(mesh, true), static_box, 0.03);
}

// A kinematic panel on a path across the line of sight hides the subject while it passes and not
// before or after; MuJoCo's mocap copy of it shoves a box standing in its way.
TEST(World, KinematicOccluderHidesTheSubjectWhileItPasses) {
  bml::scenes::SceneSpec scene = bml::test::clear_view_scene();
  const bml::sensors::SensorSpec sensor = bml::test::clear_view_sensor();
  const double a = bml::scenes::sample_layout(scene, sensor, 5, 0).subject_azimuth_rad;
  const Eigen::Vector2d los(std::cos(a), std::sin(a)), across(-std::sin(a), std::cos(a));
  // A 1 m wide, 2 m tall panel 3 m out, from 4 m left of the line of sight to 4 m right, at 4 m/s.
  bml::scenes::OccluderSpec panel;
  panel.size_m = {1.0, 0.2, 2.0};
  const Eigen::Vector2d from = 3 * los - 4 * across, to = 3 * los + 4 * across;
  panel.path_m = {from.x(), from.y(), to.x(), to.y()};
  panel.speed_mps = 4;
  // A light box on its way, 1.5 m right of the line of sight.
  bml::scenes::OccluderSpec crate;
  crate.size_m = {0.3, 0.3, 0.3};
  const Eigen::Vector2d c = 3 * los + 1.5 * across;
  crate.position_m = {c.x(), c.y(), 0.0};
  crate.dynamic = true;
  scene.occluders = {panel, crate};
  bml::scenes::validate(scene);
  const auto layout = bml::scenes::sample_layout(scene, sensor, 5, 0);
  ASSERT_TRUE(layout.occluders[0].kinematic());
  bml::sim::World world(layout, bml::bodies::open_body(), bml::test::idle_motion(), 500, 0.2, 0.5);
  const bml::sensors::FiringSchedule schedule(bml::sensors::resolve_sensor(sensor));
  bml::sim::OcclusionMeter meter(schedule, 4);
  const auto pose = [&](double) { return layout.world_from_sensor; };
  // What a ray straight down onto the crate's place sees at time t: the crate's top or the ground.
  const auto crate_top = [&](double t) {
    world.pose(t);
    world.full().commit();
    bml::sensors::RayBatch ray;
    ray.resize(1);
    ray.ox[0] = static_cast<float>(c.x()), ray.oy[0] = static_cast<float>(c.y()), ray.oz[0] = 5.0f;
    ray.dx[0] = 0, ray.dy[0] = 0, ray.dz[0] = -1;
    std::vector<bml::sensors::Hit> hit;
    world.full().cast(ray, hit);
    return 5.0 - hit[0].distance;
  };
  const double before = meter.measure(world, pose, 0, 0.05).ratio;  // 3.8 m left
  EXPECT_NEAR(crate_top(0.05), 0.3, 0.02);
  const double during = meter.measure(world, pose, 1, 1.0).ratio;  // on the line of sight
  EXPECT_LT(before, 0.02);
  EXPECT_GT(during, 0.1);
  // The panel reached the crate at about 1.3 s and shoved it away along its path.
  const double after = meter.measure(world, pose, 2, 1.95).ratio;  // 3.8 m right
  EXPECT_LT(after, 0.02);
  EXPECT_LT(crate_top(1.95), 0.05);
}

}  // namespace
