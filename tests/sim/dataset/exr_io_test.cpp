#include "bml/dataset/exr_io.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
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
  // A well-formed file holding a NaN range, and one cut short.
  bml::dataset::RangeImageRecord im;
  im.rows = 4;
  im.cols = 8;
  im.range.assign(32, 2.0f);
  im.intensity.assign(32, 1.0f);
  im.label.assign(32, 1.0f);
  im.range[13] = std::nanf("");
  bml::dataset::write_range_exr(dir / "nan.exr", im);
  try {
    bml::dataset::read_range_exr(dir / "nan.exr");
    FAIL() << "NaN range read";
  } catch (const bml::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nan.exr: pixel (row 1, column 5)"), std::string::npos) << e.what();
  }
  im.range[13] = 2.0f;
  bml::dataset::write_range_exr(dir / "good.exr", im);
  const std::string bytes = bml::read_file(dir / "good.exr");
  bml::write_file_atomic(dir / "cut.exr", bytes.substr(0, bytes.size() - 40));
  EXPECT_THROW(bml::dataset::read_range_exr(dir / "cut.exr"), bml::InputError);
}
