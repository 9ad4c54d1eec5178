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

}  // namespace
