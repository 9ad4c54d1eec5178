#include "bml/sensors/firing_schedule.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "bml/sensors/builtin_sensors.hpp"

namespace bml::sensors {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(FiringSchedule, OusterColumnsShareOneTimeAndTurnClockwise) {
  SensorModel m = builtin_sensor("os1-128");
  m.lidar_to_sensor = Eigen::Isometry3d::Identity();
  const FiringSchedule s(m);
  const RayBatch& r = s.rays();
  ASSERT_EQ(r.size(), 128u * 1024u);
  // Column period 1 / (10 Hz * 1024) = 97.66 us.
  EXPECT_NEAR(s.column_time(1), 97.65625e-6, 1e-12);
  for (size_t i : {size_t{0}, size_t{5000}, size_t{131071}}) {
    const int c = r.column[i], b = r.beam[i];
    EXPECT_EQ(i, static_cast<size_t>(c) * 128 + b);
    EXPECT_DOUBLE_EQ(r.t[i], c * 97.65625e-6);
    const Beam& beam = m.beams[b];
    const double az = -2.0 * M_PI * c / 1024 + beam.azimuth_offset_rad;
    EXPECT_NEAR(r.dz[i], std::sin(beam.elevation_rad), 1e-6);
    EXPECT_NEAR(r.dx[i], std::cos(beam.elevation_rad) * std::cos(az), 1e-6);
    EXPECT_NEAR(r.dy[i], std::cos(beam.elevation_rad) * std::sin(az), 1e-6);
    // The origin sits 15.806 mm out along the head direction (not the beam's).
    const double head = -2.0 * M_PI * c / 1024;
    EXPECT_NEAR(r.ox[i], 0.015806 * std::cos(head), 1e-7);
    EXPECT_NEAR(r.oy[i], 0.015806 * std::sin(head), 1e-7);
  }
  // A quarter turn later the head points at -Y.
  EXPECT_NEAR(r.dy[256 * 128 + 64],
              -std::cos(m.beams[64].elevation_rad) * std::cos(m.beams[64].azimuth_offset_rad), 1e-3);
}

TEST(FiringSchedule, MountTransformMovesRaysIntoTheSensorFrame) {
  const SensorModel m = builtin_sensor("os1-64");
  const FiringSchedule s(m);
  const RayBatch& r = s.rays();
  // Turned 180 deg: column 0 beam 31 looks along -X; origin 36.18 mm up.
  const size_t i = 31;
  EXPECT_LT(r.dx[i], -0.99f);
  EXPECT_NEAR(r.oz[i], 0.03618, 1e-6);
  EXPECT_NEAR(r.ox[i], -0.015806, 1e-6);
}

TEST(FiringSchedule, VelodyneBeamsFireAtTheirOffsets) {
  const SensorModel m = builtin_sensor("vlp-16");
  const FiringSchedule s(m);
  const RayBatch& r = s.rays();
  const double period = 1.0 / (10.0 * 1800);
  for (int b = 0; b < 16; ++b) EXPECT_NEAR(r.t[3 * 16 + b], 3 * period + b * 2.304e-6, 1e-12);
  EXPECT_NEAR(r.oz[0], 0.0112, 1e-7);
}

TEST(FiringSchedule, RisleyPatternStaysInsideItsFovAndDoesNotRepeat) {
  const SensorModel m = builtin_sensor("avia");
  const FiringSchedule s(m);
  const RayBatch f0 = s.rays(0);
  const RayBatch f1 = s.rays(1);
  ASSERT_EQ(f0.size(), 4000u * 6u);
  double max_el = 0, max_az = 0;
  size_t same = 0;
  for (size_t i = 0; i < f0.size(); ++i) {
    EXPECT_GT(f0.dx[i], 0.0f);
    max_el = std::max(max_el, std::abs(std::asin(static_cast<double>(f0.dz[i]))));
    max_az =
        std::max(max_az, std::abs(std::atan2(static_cast<double>(f0.dy[i]), static_cast<double>(f0.dx[i]))));
    same += std::abs(f0.dy[i] - f1.dy[i]) < 1e-4f && std::abs(f0.dz[i] - f1.dz[i]) < 1e-4f;
  }
  EXPECT_LT(max_el, 40.0 * kDeg);
  EXPECT_GT(max_el, 30.0 * kDeg);
  EXPECT_LT(max_az, 40.0 * kDeg);
  EXPECT_LT(same, f0.size() / 100);
  // Mid-360 covers the full turn between -7 and +52 deg.
  const SensorModel mid = builtin_sensor("mid-360");
  const FiringSchedule mid_schedule(mid);
  const RayBatch& rm = mid_schedule.rays(0);
  double lo = 1, hi = -1;
  for (size_t i = 0; i < rm.size(); ++i) {
    lo = std::min(lo, std::asin(static_cast<double>(rm.dz[i])));
    hi = std::max(hi, std::asin(static_cast<double>(rm.dz[i])));
  }
  EXPECT_NEAR(lo, -7.0 * kDeg, 1.5 * kDeg);
  EXPECT_NEAR(hi, 52.0 * kDeg, 1.5 * kDeg);
}

TEST(PacketLayout, IsAPermutationWhosePacketsRunAlongOneBeam) {
  // 37 columns x 21 beams x 3 sub-rays: tiles at the edges are partial.
  const size_t columns = 37, beams = 21, subs = 3;
  PacketLayout layout;
  packet_layout(columns, beams, subs, layout);
  const size_t n = columns * beams * subs;
  ASSERT_EQ(layout.position.size(), n);
  std::vector<int> grid_of(n, -1);
  for (size_t g = 0; g < n; ++g) {
    ASSERT_LT(layout.position[g], n);
    ASSERT_EQ(grid_of[layout.position[g]], -1) << "two grid indices share position " << layout.position[g];
    grid_of[layout.position[g]] = static_cast<int>(g);
  }
  EXPECT_EQ(layout.tiles(), 3u * 2u);
  EXPECT_EQ(layout.tile_begin.front(), 0u);
  EXPECT_EQ(layout.tile_begin.back(), n);
  // Inside a tile, runs of consecutive positions are one (beam, sub-ray) over successive columns.
  for (size_t t = 0; t < layout.tiles(); ++t) {
    const size_t tile_columns = t / 2 == 2 ? 5 : 16;
    for (size_t p = layout.tile_begin[t]; p < layout.tile_begin[t + 1]; p += tile_columns) {
      const size_t g0 = grid_of[p];
      for (size_t k = 1; k < tile_columns; ++k) EXPECT_EQ(static_cast<size_t>(grid_of[p + k]), g0 + k * beams * subs);
    }
  }
}

}  // namespace
}  // namespace bml::sensors
