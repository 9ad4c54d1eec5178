#include "bml/scenes/rig.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "bml/core/error.hpp"

namespace {

bml::scenes::Layout layout_on(const std::string& ground) {
  bml::scenes::SceneSpec s;
  s.clutter.count = 0;
  s.ground.kind = ground;
  s.ground.slope_deg = 10;
  s.ground.extent_m = 40;
  return bml::scenes::sample_layout(s, bml::sensors::SensorSpec{}, 8, 1);
}

// mount: rig composes the mount with the primary sensor's pose (it moves and tilts with it).
TEST(Rig, RigMountRidesOnThePrimarySensor) {
  const auto layout = layout_on("plane");
  bml::scenes::RigSensorSpec r;
  r.name = "side";
  r.sensor.position_m = {0.0, 0.5, -0.2};
  r.sensor.rpy_deg = {0, 0, 90};
  const Eigen::Isometry3d m = bml::scenes::rig_mount(r, layout);
  EXPECT_TRUE(m.isApprox(layout.world_from_sensor * bml::sensors::sensor_mount(r.sensor), 1e-12));
  // Its +X looks along the primary's +Y.
  EXPECT_TRUE((m.linear() * Eigen::Vector3d::UnitX())
                  .isApprox(layout.world_from_sensor.linear() * Eigen::Vector3d::UnitY(), 1e-9));
}

// mount: world stands on the ground at x, y (here a slope), z above it, and looks at the subject.
TEST(Rig, WorldMountStandsOnTheGroundAndAimsAtTheSubject) {
  const auto layout = layout_on("slope");
  bml::scenes::RigSensorSpec r;
  r.name = "post";
  r.mount = "world";
  r.sensor.position_m = {-6.0, 4.0, 2.5};
  r.sensor.rpy_deg = {0, 0, 0};
  const Eigen::Isometry3d m = bml::scenes::rig_mount(r, layout);
  EXPECT_NEAR(m.translation().x(), -6.0, 1e-12);
  EXPECT_NEAR(m.translation().z(), layout.terrain.height(-6.0, 4.0) + 2.5, 1e-9);
  EXPECT_GT(std::abs(layout.terrain.height(-6.0, 4.0)), 0.1) << "the slope raises or lowers the post";
  const Eigen::Vector3d to = (layout.world_from_body.translation() - m.translation());
  const Eigen::Vector3d ahead = m.linear() * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(std::atan2(ahead.y(), ahead.x()), std::atan2(to.y(), to.x()), 1e-9);
  EXPECT_NEAR(ahead.z(), 0.0, 1e-12);
  r.aim = false;
  EXPECT_TRUE((bml::scenes::rig_mount(r, layout).linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitX()));
}

TEST(Rig, BadNamesAndMountsAreRefused) {
  bml::scenes::RigSensorSpec a, b;
  a.name = "left";
  b.name = "right";
  EXPECT_NO_THROW(bml::scenes::validate({a, b}));
  b.name = "left";
  EXPECT_THROW(bml::scenes::validate({a, b}), bml::InputError);
  b.name = "../x";
  EXPECT_THROW(bml::scenes::validate({a, b}), bml::InputError);
  b.name = "";
  EXPECT_THROW(bml::scenes::validate({a, b}), bml::InputError);
  b.name = "right";
  b.sensor.position_m = {1, 2};
  EXPECT_THROW(bml::scenes::validate({a, b}), bml::InputError);
}

}  // namespace
