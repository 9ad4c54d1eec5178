#include "bml/core/image.hpp"

#include <gtest/gtest.h>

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
