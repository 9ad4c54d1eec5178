#include "bml/dataset/kitti_io.hpp"

#include <gtest/gtest.h>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "bml/testsupport/shared_data.hpp"

TEST(KittiIo, RoundTripsXyzIntensity) {
  const auto dir = bml::test::scratch_dir();
  bml::dataset::PointCloud c;
  c.resize(3);
  c.x = {1, 2, 3};
  c.intensity = {0.1f, 0.2f, 0.3f};
  bml::dataset::write_kitti_bin(dir / "a.bin", c);
  EXPECT_EQ(bml::read_file(dir / "a.bin").size(), 48u);
  const auto r = bml::dataset::read_kitti_bin(dir / "a.bin");
  EXPECT_EQ(r.x, c.x);
  EXPECT_EQ(r.intensity, c.intensity);
  bml::write_file_atomic(dir / "b.bin", std::string(17, 'x'));
  EXPECT_THROW(bml::dataset::read_kitti_bin(dir / "b.bin"), bml::InputError);
}
