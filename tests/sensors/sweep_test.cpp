#include "bml/sensors/sweep.hpp"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>

#include "bml/core/rng.hpp"
#include "bml/sensors/builtin_sensors.hpp"
#include "bml/sensors/demo_scene.hpp"

namespace bml::sensors {
namespace {

constexpr double kSpeed = 3.0;  // m/s

SensorModel test_sensor() {
  SensorModel m = builtin_sensor("os1-64-512x10");
  m.lidar_to_sensor = Eigen::Isometry3d::Identity();
  return m;
}

Eigen::Isometry3d at(double x, double y = 0.0, double z = 0.0) {
  return Eigen::Isometry3d(Eigen::Translation3d(x, y, z));
}

// A 6 x 6 m plate facing the sensor, approaching at 3 m/s from x = 10 m.
struct ApproachingPlate {
  RayCaster caster;
  GeometryId plate;
  ApproachingPlate() {
    SurfaceLabels l;
    l.semantic = SemanticClass::DynamicOccluder;
    plate = caster.add_rigid_mesh(make_box({0.1f, 0, 0}, {0.1f, 3, 3}), l, at(10.0));
    caster.commit();
  }
};

// Largest |x - (10 - 3 t)| over the plate's points (x = front face position at firing time).
double worst_smear_error(const PointFrame& f, size_t& n) {
  double worst = 0.0;
  n = 0;
  for (size_t i = 0; i < f.size(); ++i) {
    if (f.semantic[i] != static_cast<uint8_t>(SemanticClass::DynamicOccluder)) continue;
    ++n;
    worst = std::max(worst, std::abs(f.x[i] - (10.0 - kSpeed * f.t[i])));
  }
  return worst;
}

TEST(Sweep, MovingPlateIsSmearedExactlyAsFiringTimesPredict) {
  const SensorModel m = test_sensor();
  const FiringSchedule schedule(m);
  ApproachingPlate scene;
  Sweep sweep(schedule, nullptr);
  const WorldAtTime world = [&](const Slice& s, RayCaster& c) {
    const double t = s.t;
    c.set_pose(scene.plate, at(10.0 - kSpeed * t));
  };
  const SensorPoseAtTime still = [](double) { return Eigen::Isometry3d::Identity(); };

  // Per-column mode: every point sits where the plate was when its column fired.
  SweepOptions exact;
  exact.per_column = true;
  size_t n = 0;
  EXPECT_LT(worst_smear_error(sweep.run(scene.caster, world, still, exact), n), 2e-4);
  EXPECT_GT(n, 200u);
  // The frame seam: first columns see the plate at 10 m, last ones 0.3 m closer.
  const PointFrame& f = sweep.run(scene.caster, world, still, exact);
  double near = 1e9, far = 0;
  for (size_t i = 0; i < f.size(); ++i) {
    near = std::min(near, static_cast<double>(f.x[i]));
    far = std::max(far, static_cast<double>(f.x[i]));
  }
  EXPECT_NEAR(far - near, kSpeed * schedule.column_time(511), 0.01);

  // 64 slices: off by at most half a slice of motion, and visibly not exact.
  SweepOptions sliced;
  sliced.slices = 64;
  const double half_slice = 0.5 * schedule.frame_period_s() / 64;
  const double e64 = worst_smear_error(sweep.run(scene.caster, world, still, sliced), n);
  EXPECT_LE(e64, kSpeed * half_slice + 2e-4);
  EXPECT_GT(e64, 0.5 * kSpeed * half_slice);
  // One slice: the whole frame sees the plate at mid-frame.
  sliced.slices = 1;
  EXPECT_GT(worst_smear_error(sweep.run(scene.caster, world, still, sliced), n), 0.1);
}

TEST(Sweep, MovingSensorSeesAStaticWallApproach) {
  const SensorModel m = test_sensor();
  const FiringSchedule schedule(m);
  RayCaster caster;
  SurfaceLabels l;
  l.semantic = SemanticClass::DynamicOccluder;
  caster.add_static_mesh(make_box({10.1f, 0, 0}, {0.1f, 3, 3}), l);
  caster.commit();
  Sweep sweep(schedule, nullptr);
  const SensorPoseAtTime moving = [](double t) { return at(kSpeed * t); };
  size_t n = 0;
  EXPECT_LT(worst_smear_error(sweep.run(caster, nullptr, moving, SweepOptions{}), n), 2e-4);
  EXPECT_GT(n, 200u);
}

TEST(Sweep, WalkingFigureHitsLieOnTheFigureAtTheirFiringTime) {
  const SensorModel m = test_sensor();
  const FiringSchedule schedule(m);
  RayCaster caster;
  DemoFigure fig = make_demo_figure(4000);
  SurfaceLabels l;
  l.semantic = SemanticClass::Human;
  l.vertex_part = fig.vertex_part;
  std::vector<float> posed;
  auto position = [](double t) {
    return Eigen::Vector3f(5.0f, static_cast<float>(kSpeed * t) - 0.15f, -1.0f);
  };
  fig.pose(0.0f, position(0.0), posed);
  TriangleMesh mesh = fig.rest;
  mesh.vertices = posed;
  const GeometryId id = caster.add_deforming_mesh(mesh, l);
  const WorldAtTime world = [&](const Slice& s, RayCaster& c) {
    const double t = s.t;
    fig.pose(static_cast<float>(4.0 * t), position(t), posed);
    c.update_vertices(id, posed.data());
  };
  Sweep sweep(schedule, nullptr);
  SweepOptions exact;
  exact.per_column = true;
  const PointFrame& f = sweep.run(caster, world, nullptr, exact);
  // Rebuild each hit from (triangle, barycentrics) on the figure posed at the point's time.
  size_t n = 0;
  double worst = 0, lateral_span = 0;
  std::vector<float> at_t;
  for (size_t i = 0; i < f.size(); ++i) {
    if (f.geometry[i] != id) continue;
    fig.pose(static_cast<float>(4.0 * f.t[i]), position(f.t[i]), at_t);
    const uint32_t* tri = &mesh.triangles[3 * f.primitive[i]];
    Eigen::Vector3f q = Eigen::Vector3f::Zero();
    const float w[3] = {1 - f.u[i] - f.v[i], f.u[i], f.v[i]};
    for (int k = 0; k < 3; ++k)
      q += w[k] * Eigen::Vector3f(at_t[3 * tri[k]], at_t[3 * tri[k] + 1], at_t[3 * tri[k] + 2]);
    worst = std::max(worst, static_cast<double>((q - Eigen::Vector3f(f.x[i], f.y[i], f.z[i])).norm()));
    lateral_span = std::max(lateral_span, f.t[i]);
    ++n;
  }
  EXPECT_GT(n, 50u);
  EXPECT_LT(worst, 1e-3);
  // The figure straddles the frame seam: it is seen at the start and the end of the frame.
  EXPECT_GT(lateral_span, 0.09);
}

TEST(Sweep, NoisyFrameDoesNotDependOnThreads) {
  const SensorModel m = builtin_sensor("os1-32-512x10");
  const FiringSchedule schedule(m);
  NoiseConfig cfg;
  cfg.footprint = true;
  cfg.return_mode = "dual";
  cfg.dropout = true;
  cfg.dropout_probability = 0.1;
  const NoiseModel noise(cfg, m, 42);
  auto run = [&](int threads) {
    RayCaster caster(RayCaster::Options{false, threads, true});
    build_demo_scene(caster, 24);
    Sweep sweep(schedule, &noise);
    SweepOptions o;
    o.frame = 3;
    PointFrame out;
    tbb::task_arena(threads).execute([&] {
      out = sweep.run(
          caster, nullptr, [](double) { return at(0, 0, 1.5); }, o);
    });
    return out;
  };
  const PointFrame a = run(1), b = run(2);
  ASSERT_GT(a.size(), 1000u);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.range[i], b.range[i]);
    ASSERT_EQ(a.column[i], b.column[i]);
    ASSERT_EQ(a.return_index[i], b.return_index[i]);
  }
}

// A sensor 1.5 m up that drives forward at 2 m/s and yaws at 1 rad/s.
Eigen::Isometry3d moving_sensor(double t) {
  Eigen::Isometry3d p = at(2.0 * t, 0.0, 1.5);
  p.rotate(Eigen::AngleAxisd(1.0 * t, Eigen::Vector3d::UnitZ()));
  return p;
}

TEST(Sweep, CullingLeavesTheFrameUnchanged) {
  const SensorModel m = builtin_sensor("os1-64-1024x10");
  const FiringSchedule schedule(m);
  NoiseConfig cfg;
  cfg.footprint = true;
  cfg.jitter_sigma_deg = 0.05;
  const NoiseModel noise(cfg, m, 7);
  auto run = [&](bool cull) {
    RayCaster caster;
    DemoScene scene = build_demo_scene(caster, 24);
    Sweep sweep(schedule, &noise);
    SweepOptions o;
    o.slices = 64;
    o.frame = 2;
    o.start_time_s = 0.2;
    o.cull = cull;
    int posed = 0;
    const WorldAtTime walk = walking_figure(scene, 1.5, cull);
    const WorldAtTime counted = [&](const Slice& s, RayCaster& c) {
      walk(s, c);
      posed += c.enabled(scene.figure);
    };
    PointFrame f = sweep.run(caster, counted, moving_sensor, o);
    return std::make_pair(f, posed);
  };
  const auto [culled, posed_culled] = run(true);
  const auto [full, posed_full] = run(false);
  EXPECT_EQ(posed_full, 64);
  EXPECT_LE(posed_culled, 12);
  EXPECT_GE(posed_culled, 1);
  ASSERT_GT(full.size(), 10000u);
  ASSERT_EQ(culled.size(), full.size());
  size_t human = 0;
  for (size_t i = 0; i < full.size(); ++i) {
    ASSERT_EQ(culled.range[i], full.range[i]) << i;
    ASSERT_EQ(culled.x[i], full.x[i]) << i;
    ASSERT_EQ(culled.semantic[i], full.semantic[i]) << i;
    human += full.semantic[i] == static_cast<uint8_t>(SemanticClass::Human);
  }
  EXPECT_GT(human, 100u);
}

TEST(Sweep, MayReachIsConservativeAndNarrow) {
  const SensorModel m = builtin_sensor("os1-64-1024x10");
  const FiringSchedule schedule(m);
  NoiseConfig cfg;
  cfg.jitter_sigma_deg = 0.1;
  const NoiseModel noise(cfg, m, 3);
  Stream rng(11, 0, "test/boxes");
  int reached = 0, slices = 0;
  for (int trial = 0; trial < 12; ++trial) {
    // A random box 2-15 m away, 0.1-1.5 m in size.
    const double r = rng.uniform(2.0, 15.0), a = rng.uniform(-M_PI, M_PI);
    const Eigen::Vector3f half(static_cast<float>(rng.uniform(0.05, 0.75)),
                               static_cast<float>(rng.uniform(0.05, 0.75)),
                               static_cast<float>(rng.uniform(0.05, 0.75)));
    const Eigen::Vector3f centre(static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a)),
                                 static_cast<float>(rng.uniform(0.0, 2.5)));
    RayCaster caster;
    caster.add_static_mesh(make_box(centre, half), SurfaceLabels{});
    caster.commit();
    const Eigen::AlignedBox3d box((centre - half).cast<double>(), (centre + half).cast<double>());
    std::vector<bool> may(1024, false);
    Sweep sweep(schedule, &noise);
    SweepOptions o;
    o.slices = 128;
    o.cull = false;
    const WorldAtTime record = [&](const Slice& s, RayCaster&) {
      const bool hit = s.may_reach(box);
      for (int c = s.first_column; c < s.end_column; ++c) may[c] = hit;
      reached += hit;
      ++slices;
    };
    const PointFrame& f = sweep.run(caster, record, moving_sensor, o);
    ASSERT_GT(f.size(), 0u) << trial;
    for (size_t i = 0; i < f.size(); ++i)
      ASSERT_TRUE(may[f.column[i]]) << "trial " << trial << " point " << i;
  }
  // Boxes of at most 1.5 m at >= 2 m span far fewer than half of the slices.
  EXPECT_LT(reached, slices / 4);
}

TEST(Sweep, SliceBoundariesCoverTheFrame) {
  const FiringSchedule schedule(test_sensor());
  Sweep sweep(schedule, nullptr);
  SweepOptions o;
  o.slices = 64;
  const std::vector<int> b = sweep.slice_columns(o);
  ASSERT_EQ(b.size(), 65u);
  EXPECT_EQ(b.front(), 0);
  EXPECT_EQ(b.back(), 512);
  o.per_column = true;
  EXPECT_EQ(sweep.slice_columns(o).size(), 513u);
}

}  // namespace
}  // namespace bml::sensors
