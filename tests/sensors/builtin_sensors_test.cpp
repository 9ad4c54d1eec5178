#include "bml/sensors/builtin_sensors.hpp"

#include <gtest/gtest.h>

#include <bml/core/error.hpp>
#include <cmath>

namespace bml::sensors {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(BuiltinSensors, EveryNameResolvesToAValidModel) {
  for (const std::string& name : builtin_sensor_names()) {
    SCOPED_TRACE(name);
    const SensorModel m = builtin_sensor(name);
    EXPECT_NO_THROW(m.validate());
    EXPECT_GT(m.beams.size(), 0u);
    // Rings are a permutation of 0..n-1 ordered by elevation, top first.
    std::vector<int> seen(m.beams.size(), 0);
    for (const Beam& b : m.beams) ++seen.at(b.ring);
    for (int s : seen) EXPECT_EQ(s, 1);
    for (size_t i = 0; i < m.beams.size(); ++i) {
      for (size_t j = 0; j < m.beams.size(); ++j) {
        if (m.beams[i].ring < m.beams[j].ring) {
          EXPECT_GE(m.beams[i].elevation_rad, m.beams[j].elevation_rad);
        }
      }
    }
  }
}

TEST(BuiltinSensors, OusterFamiliesHaveTheirBeamsModesAndFov) {
  for (int f = 0; f <= 2; ++f) {
    for (int beams : {32, 64, 128}) {
      const SensorModel m = builtin_sensor("os" + std::to_string(f) + "-" + std::to_string(beams));
      EXPECT_EQ(m.beams.size(), static_cast<size_t>(beams));
      EXPECT_EQ(m.pattern.columns, 1024);
      EXPECT_DOUBLE_EQ(m.pattern.rate_hz, 10.0);
    }
  }
  EXPECT_NEAR(builtin_sensor("os0-128").beams.max_elevation(), 45.0 * kDeg, 1e-9);
  EXPECT_NEAR(builtin_sensor("os1-128").beams.max_elevation(), 21.2 * kDeg, 1e-9);
  EXPECT_NEAR(builtin_sensor("os2-64").beams.min_elevation(), -11.25 * kDeg, 1e-9);
  const SensorModel fast = builtin_sensor("OS1-64-512x20");
  EXPECT_EQ(fast.pattern.columns, 512);
  EXPECT_DOUBLE_EQ(fast.pattern.rate_hz, 20.0);
  EXPECT_EQ(builtin_sensor("os1-128-2048x10").pattern.columns, 2048);
  EXPECT_THROW(builtin_sensor("os1-128-2048x20"), InputError);
  EXPECT_THROW(builtin_sensor("os1-48"), InputError);
}

TEST(BuiltinSensors, Vlp16MatchesTheManual) {
  const SensorModel m = builtin_sensor("vlp-16");
  ASSERT_EQ(m.beams.size(), 16u);
  const double expected[16] = {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};
  for (int i = 0; i < 16; ++i) {
    EXPECT_NEAR(m.beams[i].elevation_rad, expected[i] * kDeg, 1e-12);
    EXPECT_NEAR(m.beams[i].time_offset_s, i * 2.304e-6, 1e-15);
  }
  EXPECT_EQ(m.beams[15].ring, 0);
  EXPECT_EQ(m.beams[0].ring, 15);
}

TEST(BuiltinSensors, OtherModelsHaveTheirBeamCounts) {
  EXPECT_EQ(builtin_sensor("vlp-32c").beams.size(), 32u);
  EXPECT_EQ(builtin_sensor("hdl-32e").beams.size(), 32u);
  EXPECT_EQ(builtin_sensor("hdl-64e").beams.size(), 64u);
  EXPECT_EQ(builtin_sensor("vls-128").beams.size(), 128u);
  EXPECT_EQ(builtin_sensor("pandar64").beams.size(), 64u);
  EXPECT_EQ(builtin_sensor("pandar128").beams.size(), 128u);
  EXPECT_EQ(builtin_sensor("avia").beams.size(), 6u);
  EXPECT_EQ(builtin_sensor("mid-360").beams.size(), 4u);
  EXPECT_EQ(builtin_sensor("avia").pattern.kind, ScanPattern::Kind::Risley);
  // HDL-32E: +10.67 .. -30.67 deg.
  EXPECT_NEAR(builtin_sensor("hdl-32e").beams.max_elevation(), 10.66 * kDeg, 0.02 * kDeg);
  EXPECT_NEAR(builtin_sensor("hdl-32e").beams.min_elevation(), -30.67 * kDeg, 1e-9);
}

TEST(BuiltinSensors, UnknownNameIsAnInputErrorListingTheKnownOnes) {
  try {
    builtin_sensor("lidar-9000");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("lidar-9000"), std::string::npos);
    EXPECT_NE(what.find("vlp-16"), std::string::npos);
    EXPECT_EQ(what.find('\n'), std::string::npos);
  }
}

}  // namespace
}  // namespace bml::sensors
