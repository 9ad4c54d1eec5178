#include "bml/scenes/terrain.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "bml/bodies/frames.hpp"
#include "bml/core/rng.hpp"
#include "bml/scenes/layout.hpp"
#include "bml/sensors/ray_caster.hpp"

namespace {

using bml::scenes::GroundSpec;
using bml::scenes::Terrain;

GroundSpec ground(const std::string& kind, double slope_deg = 0, double amplitude = 0.3) {
  GroundSpec g;
  g.kind = kind;
  g.slope_deg = slope_deg;
  g.slope_azimuth_deg = 30;
  g.amplitude_m = amplitude;
  g.extent_m = 20;
  return g;
}

TEST(Terrain, PlaneIsZeroEverywhereAndKeepsTheFlatGroundPatch) {
  const Terrain t = Terrain::sample(ground("plane"), 1, 0);
  EXPECT_TRUE(t.flat());
  EXPECT_EQ(t.height(3.0, -7.0), 0.0);
  EXPECT_EQ(t.floor_under({1, 2}, {3, 4}, 0.5), 0.0);
  EXPECT_EQ(t.mesh().vertex_count(), 11u * 11u);
}

TEST(Terrain, SlopeRisesAlongItsAzimuthInsideAndBeyondTheGrid) {
  const Terrain t = Terrain::sample(ground("slope", 10), 1, 0);
  ASSERT_FALSE(t.flat());
  const double g = std::tan(10 * M_PI / 180);
  bml::Stream rng(5, 0, "test");
  for (int i = 0; i < 200; ++i) {
    const double x = rng.uniform(-60, 60), y = rng.uniform(-60, 60);
    const double expect = g * (x * std::cos(M_PI / 6) + y * std::sin(M_PI / 6));
    EXPECT_NEAR(t.height(x, y), expect, 2e-5) << x << ", " << y;
  }
}

TEST(Terrain, HeightfieldBumpsStayWithinTheAmplitudeAndFadeAtTheBorder) {
  const Terrain t = Terrain::sample(ground("heightfield", 0, 0.4), 1, 0);
  double lo = 0, hi = 0, sq = 0;
  bml::Stream rng(6, 0, "test");
  for (int i = 0; i < 2000; ++i) {
    const double h = t.height(rng.uniform(-20, 20), rng.uniform(-20, 20));
    lo = std::min(lo, h), hi = std::max(hi, h), sq += h * h / 2000;
  }
  EXPECT_GE(lo, -0.4);
  EXPECT_LE(hi, 0.4);
  EXPECT_GT(std::sqrt(sq), 0.04);  // not flat
  EXPECT_NEAR(t.height(20, 3), 0.0, 1e-6);
  EXPECT_NEAR(t.height(-7, -20), 0.0, 1e-6);
  EXPECT_EQ(t.height(25, 3), 0.0);
}

TEST(Terrain, HeightfieldIsAPureFunctionOfSeedAndSequence) {
  const auto g = ground("heightfield");
  EXPECT_EQ(Terrain::sample(g, 1, 3).heights(), Terrain::sample(g, 1, 3).heights());
  EXPECT_NE(Terrain::sample(g, 1, 3).heights(), Terrain::sample(g, 1, 4).heights());
  EXPECT_NE(Terrain::sample(g, 2, 3).heights(), Terrain::sample(g, 1, 3).heights());
}

// Vertical rays on the mesh land at height(x, y): inside the grid, across its border and on
// the plane beyond; none slips through.
TEST(Terrain, RaysHitTheMeshAtTheHeightOfTheSurface) {
  for (const auto& g : {ground("heightfield", 8, 0.5), ground("slope", 15)}) {
    const Terrain t = Terrain::sample(g, 7, 1);
    bml::sensors::RayCaster caster;
    caster.add_static_mesh(t.mesh(), {});
    caster.commit();
    bml::sensors::RayBatch rays;
    bml::Stream rng(8, 0, "test");
    const int n = 4000;
    rays.resize(n);
    for (int i = 0; i < n; ++i) {
      // A quarter of the rays within a cell of the grid's border.
      const double x = i % 4 ? rng.uniform(-100, 100) : 20 - rng.uniform(-0.5, 0.5);
      const double y = rng.uniform(-100, 100);
      rays.ox[i] = static_cast<float>(x), rays.oy[i] = static_cast<float>(y), rays.oz[i] = 100.0f;
      rays.dx[i] = 0, rays.dy[i] = 0, rays.dz[i] = -1;
    }
    std::vector<bml::sensors::Hit> hits;
    caster.cast(rays, hits);
    for (int i = 0; i < n; ++i) {
      ASSERT_TRUE(hits[i].hit()) << rays.ox[i] << ", " << rays.oy[i];
      EXPECT_NEAR(100.0 - hits[i].distance, t.height(rays.ox[i], rays.oy[i]), 5e-4) << rays.ox[i] << ", " << rays.oy[i];
      EXPECT_GT(hits[i].normal.z(), 0.9f);
    }
  }
}

TEST(Terrain, FloorUnderAFootprintIsItsLowestPoint) {
  const Terrain t = Terrain::sample(ground("heightfield", 5, 0.5), 3, 0);
  const Eigen::Vector2d c(4, -3), half(1.0, 0.5);
  const double floor = t.floor_under(c, half, 0.3);
  const Eigen::Rotation2Dd rot(0.3);
  for (double u : {-1.0, 0.0, 1.0})
    for (double v : {-1.0, 0.0, 1.0}) {
      const Eigen::Vector2d p = c + rot * Eigen::Vector2d(u * half.x(), v * half.y());
      EXPECT_LE(floor, t.height(p.x(), p.y()));
    }
  EXPECT_LT(t.height(c.x(), c.y()) - floor, 0.5);
}

// The subject keeps its soles on the ground: the root rises by the height under it, along the
// body frame's up axis, whatever the heading.
TEST(Terrain, MotionFollowsTheGroundUnderItsRoot) {
  const Terrain t = Terrain::sample(ground("slope", 10), 1, 0);
  bml::bodies::MotionClip clip;
  clip.poses = bml::bodies::PoseSequence::Zero(3, 72);
  clip.trans = bml::bodies::TransSequence::Zero(3, 3);
  clip.trans.row(1) << 0.0, 0.9, 2.0;  // 2 m forward
  clip.trans.row(2) << 1.0, 0.9, 0.0;  // 1 m to the left
  Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();
  world_from_body.translate(Eigen::Vector3d(5, 1, 0));
  world_from_body.rotate(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  world_from_body = world_from_body * bml::bodies::body_to_world();
  const auto moved = bml::scenes::on_terrain(clip, t, world_from_body);
  for (int f = 0; f < 3; ++f) {
    const Eigen::Vector3d before = world_from_body * Eigen::Vector3d(clip.trans.row(f).transpose());
    const Eigen::Vector3d after = world_from_body * Eigen::Vector3d(moved.trans.row(f).transpose());
    EXPECT_NEAR(after.x(), before.x(), 1e-12);
    EXPECT_NEAR(after.y(), before.y(), 1e-12);
    EXPECT_NEAR(after.z() - before.z(), t.height(before.x(), before.y()), 1e-9);
  }
  EXPECT_GT(moved.trans(1, 1), 0.9);
}

// The layout stands on the terrain: the sensor at its mount height above the ground, no clutter box
// floating over any of its footprint's sample points.
TEST(Terrain, LayoutStandsOnTheGround) {
  bml::scenes::SceneSpec scene;
  scene.ground = ground("heightfield", 6, 0.5);
  scene.ground.extent_m = 60;
  scene.mount.min_height_m = scene.mount.max_height_m = 1.5;
  scene.clutter.dynamic_fraction = 0;
  bml::scenes::validate(scene);
  const auto layout = bml::scenes::sample_layout(scene, bml::sensors::SensorSpec{}, 4, 2);
  const Eigen::Vector3d s = layout.world_from_sensor.translation();
  EXPECT_NEAR(s.z() - layout.terrain.height(s.x(), s.y()), 1.5, 1e-9);
  ASSERT_GT(layout.occluders.size(), 5u);
  for (const auto& o : layout.occluders) {
    const Eigen::Vector3d base = o.world_from_base.translation();
    for (double u : {-0.5, 0.5})
      for (double v : {-0.5, 0.5}) {
        const Eigen::Vector3d corner = o.world_from_base * Eigen::Vector3d(u * o.size.x(), v * o.size.y(), 0);
        EXPECT_LE(base.z(), layout.terrain.height(corner.x(), corner.y()) + 1e-9) << o.name;
      }
  }
}

TEST(Terrain, GridTooSmallForTheSceneIsRefused) {
  bml::scenes::SceneSpec scene;
  scene.ground = ground("slope", 5);  // 20 m grid, clutter out to 40 m
  scene.subject.max_distance_m = 10;
  EXPECT_THROW(bml::scenes::validate(scene), bml::InputError);
  scene.clutter.count = 0;
  EXPECT_NO_THROW(bml::scenes::validate(scene));
  scene.subject.max_distance_m = 18;
  EXPECT_THROW(bml::scenes::validate(scene), bml::InputError);
}

}  // namespace
