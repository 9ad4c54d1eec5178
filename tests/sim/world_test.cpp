#include "bml/sim/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "bml/bodies/frames.hpp"
#include "bml/bodies/heading.hpp"
#include "bml/bodies/procedural_motion.hpp"
#include "bml/core/error.hpp"
#include "bml/scenes/layout.hpp"
#include "bml/sensors/sensor_spec.hpp"
#include "bml/sim/occlusion_meter.hpp"
#include "bml/testsupport/shared_data.hpp"
#include "clear_view.hpp"

namespace {

// A straight walk of `seconds` that sets off along the body's forward axis.
bml::bodies::MotionClip straight_walk(double seconds) {
  bml::bodies::ProceduralOptions po;
  po.duration = seconds;
  po.path = bml::bodies::PathKind::kStraight;
  po.actions = {bml::bodies::Action::kWalk};
  return bml::bodies::setting_off_forward(bml::bodies::procedural_motion(po, 3, 0).clip);
}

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

// A pedestrian walking across the line of sight, halfway to the subject, hides it while it passes
// and not before; its surface carries its own class and instance, and the subject-only caster does
// not see it.
TEST(World, PedestrianHidesTheSubjectWhileWalkingPast) {
  const bml::scenes::SceneSpec scene = bml::test::clear_view_scene();
  const bml::sensors::SensorSpec sensor = bml::test::clear_view_sensor();
  auto layout = bml::scenes::sample_layout(scene, sensor, 5, 0);
  const double a = layout.subject_azimuth_rad;
  const Eigen::Vector2d los(std::cos(a), std::sin(a)), across(-std::sin(a), std::cos(a));
  // 3 m out and 2.5 m to the right of the line of sight, walking to the left.
  const Eigen::Vector2d start = 3 * los - 2.5 * across;
  bml::scenes::Pedestrian w;
  w.name = "pedestrian_0";
  w.world_from_body = Eigen::Translation3d(start.x(), start.y(), 0) *
                      Eigen::AngleAxisd(std::atan2(across.y(), across.x()), Eigen::Vector3d::UnitZ()) *
                      bml::bodies::body_to_world();
  w.beta = Eigen::VectorXd::Zero(10);
  layout.pedestrians = {w};
  bml::bodies::ProceduralOptions po;
  po.duration = 4;
  po.path = bml::bodies::PathKind::kStraight;
  po.actions = {bml::bodies::Action::kWalk};
  const auto body = bml::bodies::open_body();
  std::vector<bml::sim::PedestrianMotion> walkers = {
      {body, bml::bodies::setting_off_forward(bml::bodies::procedural_motion(po, 3, 0).clip)}};
  EXPECT_THROW(bml::sim::World(layout, body, bml::test::idle_motion(), 500, 0.2, 0.5), bml::InputError);
  bml::sim::World world(layout, body, bml::test::idle_motion(), 500, 0.2, 0.5, walkers);
  ASSERT_EQ(world.pedestrian_count(), 1u);

  // When its pelvis crosses the line of sight.
  double crossing = -1;
  for (double t = 0; t < 4 && crossing < 0; t += 0.02)
    if ((world.pedestrian_joints_world(0, t).row(0).head<2>().transpose() - 3 * los).dot(across) > 0) crossing = t;
  ASSERT_GT(crossing, 0.5) << "the pedestrian walks towards the line of sight";
  const Eigen::Vector2d first = world.pedestrian_joints_world(0, 0).row(0).head<2>().transpose();
  EXPECT_LT((first - start).norm(), 0.3);

  const bml::sensors::FiringSchedule schedule(bml::sensors::resolve_sensor(sensor));
  bml::sim::OcclusionMeter meter(schedule, 4);
  const auto pose = [&](double) { return layout.world_from_sensor; };
  EXPECT_LT(meter.measure(world, pose, 0, 0.0).ratio, 0.02);
  EXPECT_GT(meter.measure(world, pose, 1, crossing).ratio, 0.2);

  // A ray from the sensor to the subject's pelvis ends on the pedestrian in the full scene.
  world.pose(crossing);
  world.full().commit();
  const Eigen::Vector3d o = layout.world_from_sensor.translation();
  const Eigen::Vector3d d = (world.joints_world(crossing).row(3).transpose() - o).normalized();  // spine1
  bml::sensors::RayBatch ray;
  ray.resize(1);
  ray.ox[0] = static_cast<float>(o.x()), ray.oy[0] = static_cast<float>(o.y()), ray.oz[0] = static_cast<float>(o.z());
  ray.dx[0] = static_cast<float>(d.x()), ray.dy[0] = static_cast<float>(d.y()), ray.dz[0] = static_cast<float>(d.z());
  std::vector<bml::sensors::Hit> hit;
  world.full().cast(ray, hit);
  ASSERT_TRUE(hit[0].hit());
  const auto labels = world.full().labels(hit[0]);
  EXPECT_EQ(labels.semantic, bml::sensors::SemanticClass::Pedestrian);
  EXPECT_GT(labels.instance_id, 0);
  EXPECT_NEAR(hit[0].distance, 3.0, 0.5);
  world.full().cast_only(world.subject_geometry(), ray, hit);
  ASSERT_TRUE(hit[0].hit());
  EXPECT_EQ(hit[0].geometry, world.subject_geometry());
  EXPECT_EQ(world.full().labels(hit[0]).semantic, bml::sensors::SemanticClass::Human);
}

// With drive physics the subject's humanoid tracks a straight walk closely on open ground, stands on
// it, and its ground truth (pose, translation, joints) is one consistent simulated state.
TEST(World, PhysicsSubjectTracksItsWalkAndStandsOnTheGround) {
  const bml::scenes::SceneSpec scene = bml::test::clear_view_scene();
  const auto layout = bml::scenes::sample_layout(scene, bml::test::clear_view_sensor(), 5, 0);
  bml::sim::SubjectDrive drive;
  drive.physics = true;
  bml::sim::World world(layout, bml::bodies::open_body(), straight_walk(2.5), 500, 0.2, 0.5, {}, drive);
  double worst_mean = 0, lowest_foot = INFINITY;
  for (double t = 0.1; t <= 2.0; t += 0.1) {
    world.pose(t);
    const bml::bodies::Joints sim = world.joints_world(t), goal = world.target_joints_world(t);
    worst_mean = std::max(worst_mean, (sim - goal).rowwise().norm().mean());
    for (int k : {10, 11}) lowest_foot = std::min(lowest_foot, sim(k, 2));
  }
  EXPECT_LT(worst_mean, 0.06);
  EXPECT_GT(worst_mean, 1e-4) << "the simulated body is not the motion itself";
  EXPECT_GT(lowest_foot, -0.03);
  const auto body = bml::bodies::open_body();
  const bml::bodies::Joints fk = body->skinner(layout.beta).pose(world.pose_at(2.0), world.trans_at(2.0)).joints;
  const bml::bodies::Joints jw = world.joints_world(2.0);
  for (int k = 0; k < 24; ++k)
    EXPECT_LT((layout.world_from_body * fk.row(k).transpose() - jw.row(k).transpose()).norm(), 1e-9);
}

// A wall across its way stops the physics subject, whose motion walks on through it; the kinematic
// subject plays its motion through the wall.
TEST(World, WallStopsThePhysicsSubjectButNotTheKinematicOne) {
  bml::scenes::SceneSpec scene = bml::test::clear_view_scene();
  const bml::sensors::SensorSpec sensor = bml::test::clear_view_sensor();
  const auto open = bml::scenes::sample_layout(scene, sensor, 5, 0);
  const Eigen::Vector3d start = open.world_from_body.translation();
  const Eigen::Vector3d ahead = open.world_from_body.linear() * Eigen::Vector3d::UnitZ();
  bml::scenes::OccluderSpec wall;
  wall.size_m = {0.3, 3.0, 2.5};
  const Eigen::Vector3d at = start + 1.2 * ahead;
  wall.position_m = {at.x(), at.y(), 0.0};
  wall.yaw_deg = std::atan2(ahead.y(), ahead.x()) * 180 / M_PI;
  scene.occluders = {wall};
  const auto layout = bml::scenes::sample_layout(scene, sensor, 5, 0);
  const auto progress = [&](bool physics) {
    bml::sim::SubjectDrive drive;
    drive.physics = physics;
    bml::sim::World world(layout, bml::bodies::open_body(), straight_walk(3.0), 500, 0.2, 0.5, {}, drive);
    double farthest = -INFINITY, goal = -INFINITY;
    for (double t = 0.1; t <= 3.0; t += 0.1) {
      world.pose(t);
      farthest = std::max(farthest, (world.joints_world(t).row(0).transpose() - start).dot(ahead));
      goal = std::max(goal, (world.target_joints_world(t).row(0).transpose() - start).dot(ahead));
    }
    return std::make_pair(farthest, goal);
  };
  const auto [kinematic, kinematic_goal] = progress(false);
  const auto [physics, physics_goal] = progress(true);
  EXPECT_GT(kinematic_goal, 2.0) << "the motion walks through the wall's place";
  EXPECT_NEAR(kinematic, kinematic_goal, 1e-9);
  EXPECT_NEAR(physics_goal, kinematic_goal, 1e-9);
  // The wall's near face is 1.05 m ahead; the pelvis stays a torso's depth before it.
  EXPECT_LT(physics, 1.0);
  EXPECT_GT(physics, 0.5);
}

}  // namespace
