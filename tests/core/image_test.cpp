#include "bml/core/image.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <utility>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "bml/core/plot.hpp"
#include "bml/testsupport/shared_data.hpp"

TEST(Image, PixelsRoundTripAndPngHasSignature) {
  const auto dir = bml::test::scratch_dir();
  bml::Canvas c(40, 30, {0, 0, 0});
  c.pixel(3, 4, {10, 200, 30});
  const bml::Rgb p = c.pixel(3, 4);
  EXPECT_EQ(p.r, 10);
  EXPECT_EQ(p.g, 200);
  EXPECT_EQ(p.b, 30);
  c.rect(10, 10, 5, 5, {255, 0, 0});
  EXPECT_EQ(c.pixel(12, 12).r, 255);
  c.write_png(dir / "a.png");
  const std::string bytes = bml::read_file(dir / "a.png");
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
}

TEST(Image, ColormapEndsDiffer) {
  const bml::Rgb a = bml::colormap(0), b = bml::colormap(1);
  EXPECT_TRUE(a.r != b.r || a.g != b.g || a.b != b.b);
}

TEST(Image, LinePlotDrawsSeries) {
  const auto dir = bml::test::scratch_dir();
  bml::LinePlot p{"t", "x", "y", {{"a", {1, 2, 3}, {1, 4, 9}}}};
  bml::Canvas c(400, 300);
  bml::draw_line_plot(c, p, 0, 0, 400, 300);
  int coloured = 0;
  for (int y = 0; y < 300; ++y)
    for (int x = 0; x < 400; ++x) {
      const auto q = c.pixel(x, y);
      if (q.r > 200 && q.g < 80 && q.b < 80) ++coloured;
    }
  EXPECT_GT(coloured, 50);
  bml::write_line_plot(dir / "p.png", p);
  EXPECT_TRUE(std::filesystem::exists(dir / "p.png"));
}

TEST(Image, ReadPngReturnsTheWrittenPixels) {
  const auto dir = bml::test::scratch_dir();
  bml::Canvas c(31, 17, {0, 0, 0});
  c.pixel(0, 0, {1, 2, 3});
  c.pixel(30, 16, {250, 128, 7});
  c.rect(10, 5, 4, 4, {12, 200, 90});
  c.write_png(dir / "a.png");
  const bml::Canvas r = bml::Canvas::read_png(dir / "a.png");
  ASSERT_EQ(r.width(), 31);
  ASSERT_EQ(r.height(), 17);
  for (int y = 0; y < 17; ++y)
    for (int x = 0; x < 31; ++x) {
      const bml::Rgb a = c.pixel(x, y), b = r.pixel(x, y);
      ASSERT_TRUE(a.r == b.r && a.g == b.g && a.b == b.b) << x << "," << y;
    }
}

TEST(Image, ReadPngRejectsOtherFilesNamingThem) {
  const auto dir = bml::test::scratch_dir();
  bml::write_file_atomic(dir / "text.png", "not a png at all");
  try {
    bml::Canvas::read_png(dir / "text.png");
    FAIL() << "no error";
  } catch (const bml::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("text.png: not a PNG file"), std::string::npos) << e.what();
  }
  // A valid signature followed by garbage.
  bml::write_file_atomic(dir / "cut.png", std::string("\x89PNG\r\n\x1a\n", 8) + "garbage");
  try {
    bml::Canvas::read_png(dir / "cut.png");
    FAIL() << "no error";
  } catch (const bml::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cut.png: cannot decode PNG"), std::string::npos) << e.what();
  }
  EXPECT_THROW(bml::Canvas::read_png(dir / "absent.png"), bml::InputError);
}

TEST(Image, LinePlotUsesSeriesColourAndFixedRange) {
  const bml::Rgb gold{230, 170, 0};
  auto count = [&](const bml::Canvas& c, bml::Rgb want) {
    int n = 0;
    for (int y = 0; y < c.height(); ++y)
      for (int x = 0; x < c.width(); ++x) {
        const auto q = c.pixel(x, y);
        if (q.r == want.r && q.g == want.g && q.b == want.b) ++n;
      }
    return n;
  };
  bml::LinePlot p{"t", "x", "y", {{"a", {0, 1, 2}, {1, 2, 3}, gold}}};
  bml::Canvas auto_range(400, 300), fixed(400, 300);
  bml::draw_line_plot(auto_range, p, 0, 0, 400, 300);
  EXPECT_GT(count(auto_range, gold), 50);
  EXPECT_EQ(count(auto_range, bml::label_color(1)), 0);
  // A y range ten times the data's squeezes the line into the bottom of the frame.
  p.y_range = std::make_pair(0.0, 30.0);
  bml::draw_line_plot(fixed, p, 0, 0, 400, 300);
  int top_auto = 300, top_fixed = 300;
  for (int y = 299; y >= 0; --y)
    for (int x = 80; x < 220; ++x) {
      const auto a = auto_range.pixel(x, y), f = fixed.pixel(x, y);
      if (a.r == gold.r && a.g == gold.g && a.b == gold.b) top_auto = std::min(top_auto, y);
      if (f.r == gold.r && f.g == gold.g && f.b == gold.b) top_fixed = std::min(top_fixed, y);
    }
  EXPECT_LT(top_auto, 100);
  EXPECT_GT(top_fixed, 180);
}
