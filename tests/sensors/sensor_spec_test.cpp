#include "bml/sensors/sensor_spec.hpp"

#include <gtest/gtest.h>

#include "bml/testsupport/shared_data.hpp"

namespace bml::sensors {
namespace {

TEST(SensorSpec, ReadsFromYamlWithOverridesAndResolves) {
  SensorSpec spec;
  const cfg::Node root = cfg::parse(
      "model: vlp-16\ncolumns: 900\nposition_m: [1, 2, 3]\nnoise:\n  dropout: true\n  dropout_probability: "
      "0.2\n",
      "sensor.yaml");
  cfg::read(root, spec);
  const SensorModel m = resolve_sensor(spec);
  EXPECT_EQ(m.beams.size(), 16u);
  EXPECT_EQ(m.pattern.columns, 900);
  EXPECT_TRUE(spec.noise.dropout);
  EXPECT_DOUBLE_EQ(spec.noise.dropout_probability, 0.2);
  EXPECT_NEAR(sensor_mount(spec).translation().y(), 2.0, 1e-12);
}

TEST(SensorSpec, SchemaRefusesBadValues) {
  SensorSpec spec;
  EXPECT_THROW(cfg::read(cfg::parse("model: os1-64\nnoise:\n  return_mode: best\n", "s.yaml"), spec),
               InputError);
  EXPECT_THROW(cfg::read(cfg::parse("model: os1-64\ncolumns: -3\n", "s.yaml"), spec), InputError);
  EXPECT_THROW(cfg::read(cfg::parse("model: os1-64\nbogus: 1\n", "s.yaml"), spec), InputError);
  SensorSpec unknown;
  unknown.model = "nope";
  EXPECT_THROW(resolve_sensor(unknown), InputError);
  EXPECT_FALSE(cfg::describe(spec).empty());
}

TEST(SensorSpec, ResolvesCalibrationFiles) {
  BML_REQUIRE_SHARED(f, "sensors/hesai/Pandar64.csv");
  EXPECT_EQ(resolve_sensor(f.string()).beams.size(), 64u);
}

}  // namespace
}  // namespace bml::sensors
