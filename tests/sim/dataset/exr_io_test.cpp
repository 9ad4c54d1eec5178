#include "bml/dataset/exr_io.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "bml/core/error.hpp"
#include "bml/testsupport/shared_data.hpp"

TEST(ExrIo, RangeImageRoundTrips) {
  const auto dir = bml::test::scratch_dir();
  bml::dataset::RangeImageRecord im;
  im.rows = 16;
  im.cols = 64;
  for (int i = 0; i < im.rows * im.cols; ++i) {
    im.range.push_back(i % 7 == 0 ? 0.0f : 1.0f + 0.01f * i);
    im.intensity.push_back(0.5f * i);
    im.label.push_back(static_cast<float>(i % 4));
  }
  bml::dataset::write_range_exr(dir / "r.exr", im);
  const auto back = bml::dataset::read_range_exr(dir / "r.exr");
  EXPECT_EQ(back.rows, 16);
  EXPECT_EQ(back.cols, 64);
  EXPECT_EQ(back.range, im.range);
  EXPECT_EQ(back.intensity, im.intensity);
  EXPECT_EQ(back.label, im.label);
}

TEST(ExrIo, MalformedFilesAreInputErrors) {
  const auto dir = bml::test::scratch_dir();
  EXPECT_THROW(bml::dataset::read_range_exr(dir / "none.exr"), bml::InputError);
  std::ofstream(dir / "bad.exr") << "v/1\x01garbage";
  EXPECT_THROW(bml::dataset::read_range_exr(dir / "bad.exr"), bml::InputError);
}
