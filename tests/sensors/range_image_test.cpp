#include "bml/sensors/range_image.hpp"

#include <gtest/gtest.h>

#include "bml/sensors/builtin_sensors.hpp"
#include "bml/sensors/demo_scene.hpp"
#include "bml/sensors/sweep.hpp"

namespace bml::sensors {
namespace {

TEST(RangeImage, DestaggeredPoleFillsOneColumnOnEveryRow) {
  // Beams with the Ouster 4-way azimuth stagger see a thin pole in different columns; after
  // destaggering the pole occupies the same column(s) in every row.
  SensorModel m = builtin_sensor("os1-128");
  m.lidar_to_sensor = Eigen::Isometry3d::Identity();
  const FiringSchedule schedule(m);
  RayCaster caster;
  const float az = -0.5f;  // rad, clockwise side
  caster.add_static_mesh(make_box({6 * std::cos(az), 6 * std::sin(az), 0}, {0.03f, 0.03f, 10}), {});
  caster.commit();
  Sweep sweep(schedule, nullptr);
  const PointFrame& f = sweep.run(caster, nullptr, nullptr, SweepOptions{});
  ASSERT_GT(f.size(), 100u);
  for (bool destagger : {false, true}) {
    const RangeImage img = make_range_image(f, m, destagger);
    ASSERT_EQ(img.rows, 128);
    ASSERT_EQ(img.cols, 1024);
    int lo = img.cols, hi = -1;
    for (int r = 0; r < img.rows; ++r)
      for (int c = 0; c < img.cols; ++c)
        if (img.at(r, c) > 0) {
          lo = std::min(lo, c);
          hi = std::max(hi, c);
        }
    if (destagger) {
      EXPECT_LE(hi - lo, 2);
    } else {
      EXPECT_GE(hi - lo, 20);  // +-4.2 deg of stagger is 24 columns
    }
  }
}

TEST(RangeImage, RowsAreRingsTopFirst) {
  const SensorModel m = builtin_sensor("vlp-16");
  PointFrame f;
  f.x = {0.0f, 0.0f};
  f.beam = {15, 0};
  f.column = {3, 3};
  f.return_index = {0, 0};
  f.range = {2.0f, 3.0f};
  f.intensity = {0.1f, 0.2f};
  f.semantic = {1, 2};
  const RangeImage img = make_range_image(f, m, false);
  EXPECT_FLOAT_EQ(img.at(0, 3), 2.0f);   // +15 deg laser 15 on top
  EXPECT_FLOAT_EQ(img.at(15, 3), 3.0f);  // -15 deg laser 0 at the bottom
}

}  // namespace
}  // namespace bml::sensors
