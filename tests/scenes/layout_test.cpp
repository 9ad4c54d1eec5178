#include "bml/scenes/layout.hpp"

#include <gtest/gtest.h>

#include "bml/core/error.hpp"
#include "bml/scenes/primitives.hpp"

namespace {

bml::scenes::SceneSpec spec() {
  bml::scenes::SceneSpec s;
  s.clutter.count = 25;
  return s;
}

TEST(Layout, IsAPureFunctionOfSeedAndSequence) {
  const auto s = spec();
  const bml::sensors::SensorSpec sensor;
  const auto a = bml::scenes::sample_layout(s, sensor, 7, 3), b = bml::scenes::sample_layout(s, sensor, 7, 3);
  const auto c = bml::scenes::sample_layout(s, sensor, 7, 4);
  EXPECT_TRUE(a.world_from_body.isApprox(b.world_from_body));
  ASSERT_EQ(a.occluders.size(), b.occluders.size());
  for (size_t i = 0; i < a.occluders.size(); ++i)
    EXPECT_TRUE(a.occluders[i].world_from_base.isApprox(b.occluders[i].world_from_base));
  EXPECT_FALSE(a.world_from_body.isApprox(c.world_from_body));
}

TEST(Layout, RespectsRangesAndKeepsClutterOffTheSubject) {
  auto s = spec();
  s.subject.min_distance_m = 6;
  s.subject.max_distance_m = 12;
  s.mount.min_height_m = 1.0;
  s.mount.max_height_m = 2.0;
  const bml::sensors::SensorSpec sensor;
  for (uint64_t i = 0; i < 20; ++i) {
    const auto l = bml::scenes::sample_layout(s, sensor, 1, i);
    EXPECT_GE(l.subject_distance_m, 6);
    EXPECT_LE(l.subject_distance_m, 12);
    const double h = l.world_from_sensor.translation().z();
    EXPECT_GE(h, 1.0);
    EXPECT_LE(h, 2.0);
    EXPECT_EQ(static_cast<int>(l.occluders.size()), s.clutter.count);
    const Eigen::Vector3d subject = l.world_from_body.translation();
    for (const auto& b : l.occluders)
      EXPECT_GT((b.world_from_base.translation() - subject).head<2>().norm(), 4.0 + s.clutter.keep_out_m)
          << b.name;
  }
}

TEST(Layout, OcclusionWallStandsBetweenSensorAndSubject) {
  const auto s = spec();
  const auto l = bml::scenes::sample_layout(s, bml::sensors::SensorSpec{}, 2, 0);
  const auto wall = bml::scenes::occluder_wall(s, l, 1.0);
  const Eigen::Vector2d sensor = l.world_from_sensor.translation().head<2>();
  const Eigen::Vector2d subject = l.world_from_body.translation().head<2>();
  const Eigen::Vector2d w = wall.world_from_base.translation().head<2>();
  EXPECT_NEAR((sensor - w).norm() + (w - subject).norm(), (sensor - subject).norm(), 1e-6);
  EXPECT_DOUBLE_EQ(wall.size.z(), 1.0);
  EXPECT_TRUE(wall.controlled);
}

TEST(Layout, InvalidCombinationsAreRefused) {
  auto s = spec();
  s.subject.min_distance_m = 20;
  s.subject.max_distance_m = 10;
  EXPECT_THROW(bml::scenes::validate(s), bml::InputError);
  s = spec();
  s.occluders.push_back({});
  s.occluders[0].size_m = {1, 2};
  EXPECT_THROW(bml::scenes::validate(s), bml::InputError);
}

TEST(Primitives, BoxAndGroundMeshes) {
  const auto box = bml::scenes::box_mesh({2, 1, 3});
  EXPECT_EQ(box.vertex_count(), 8u);
  EXPECT_EQ(box.triangle_count(), 12u);
  float zmax = 0;
  for (size_t i = 0; i < 8; ++i) zmax = std::max(zmax, box.vertices[3 * i + 2]);
  EXPECT_FLOAT_EQ(zmax, 3.0f);
  const auto ground = bml::scenes::ground_mesh(10, 4);
  EXPECT_EQ(ground.triangle_count(), 32u);
}

// A kinematic occluder runs its path back and forth at its speed, turned along it, on the ground.
TEST(Layout, KinematicOccluderFollowsItsPathBackAndForth) {
  bml::scenes::SceneSpec scene;
  scene.clutter.count = 0;
  scene.ground.kind = "slope";
  scene.ground.slope_deg = 5;
  scene.ground.extent_m = 40;
  bml::scenes::OccluderSpec van;
  van.size_m = {4.0, 1.8, 1.6};
  van.path_m = {0, 10, 10, 10, 10, 20};  // 10 m east, then 10 m north
  van.speed_mps = 2;
  scene.occluders = {van};
  bml::scenes::validate(scene);
  const auto layout = bml::scenes::sample_layout(scene, bml::sensors::SensorSpec{}, 1, 0);
  const auto& o = layout.occluders.at(0);
  ASSERT_TRUE(o.kinematic());
  const auto at = [&](double t) { return o.pose_at(t, layout.terrain); };
  EXPECT_TRUE(at(0).isApprox(o.world_from_base));
  const auto expect = [&](double t, double x, double y, double yaw) {
    const Eigen::Isometry3d p = at(t);
    EXPECT_NEAR(p.translation().x(), x, 1e-9) << t;
    EXPECT_NEAR(p.translation().y(), y, 1e-9) << t;
    EXPECT_NEAR(std::remainder(std::atan2(p.linear()(1, 0), p.linear()(0, 0)) - yaw, 2 * M_PI), 0.0, 1e-9) << t;
    EXPECT_NEAR(p.translation().z(), layout.terrain.floor_under({x, y}, {2.0, 0.9}, yaw), 1e-9) << t;
  };
  expect(2.5, 5, 10, 0);            // first leg, eastwards
  expect(7.5, 10, 15, M_PI / 2);    // second leg, northwards
  expect(12.5, 10, 15, -M_PI / 2);  // on the way back, southwards
  expect(17.5, 5, 10, M_PI);        // westwards
  expect(19.5, 1, 10, M_PI);        // nearly back at the start
  EXPECT_GT(at(7.5).translation().z(), 0.5);  // up the slope, which rises along +X
  scene.occluders[0].path_m = {1, 2, 3};
  EXPECT_THROW(bml::scenes::validate(scene), bml::InputError);
  scene.occluders[0].path_m = {1, 2, 3, 4};
  scene.occluders[0].dynamic = true;
  EXPECT_THROW(bml::scenes::validate(scene), bml::InputError);
}

}  // namespace

namespace {

// Pedestrians start within their radii, headed so that their line misses the subject's area, and
// adding them leaves every other draw of the layout as it was.
TEST(Layout, PedestriansStartAroundTheSensorAndHeadPastTheSubject) {
  auto s = spec();
  const bml::sensors::SensorSpec sensor;
  const auto without = bml::scenes::sample_layout(s, sensor, 4, 2);
  EXPECT_TRUE(without.pedestrians.empty());
  s.pedestrians.count = 6;
  s.pedestrians.min_radius_m = 5;
  s.pedestrians.max_radius_m = 15;
  for (uint64_t i = 0; i < 10; ++i) {
    const auto l = bml::scenes::sample_layout(s, sensor, 4, i);
    ASSERT_EQ(l.pedestrians.size(), 6u);
    const Eigen::Vector2d subject = l.world_from_body.translation().head<2>();
    for (const auto& w : l.pedestrians) {
      const Eigen::Vector2d p = w.world_from_body.translation().head<2>();
      EXPECT_GE(p.norm(), 5 - 1e-9);
      EXPECT_LE(p.norm(), 15 + 1e-9);
      // The body's forward (+Z) in the world, and the line's closest approach to the subject.
      const Eigen::Vector2d d = (w.world_from_body.linear() * Eigen::Vector3d::UnitZ()).head<2>();
      EXPECT_NEAR(d.norm(), 1.0, 1e-9);
      const Eigen::Vector2d to = subject - p;
      const double along = std::max(0.0, to.dot(d));
      EXPECT_GE((to - along * d).norm(), 4.0 + s.pedestrians.keep_out_m - 1e-9);
      EXPECT_EQ(w.beta.size(), l.beta.size());
    }
  }
  const auto with = bml::scenes::sample_layout(s, sensor, 4, 2);
  EXPECT_TRUE(with.world_from_body.isApprox(without.world_from_body));
  EXPECT_TRUE(with.world_from_sensor.isApprox(without.world_from_sensor));
  ASSERT_EQ(with.occluders.size(), without.occluders.size());
  for (size_t i = 0; i < with.occluders.size(); ++i)
    EXPECT_TRUE(with.occluders[i].world_from_base.isApprox(without.occluders[i].world_from_base));
  s.pedestrians.min_radius_m = 20;
  EXPECT_THROW(bml::scenes::validate(s), bml::InputError);
}

}  // namespace
