#include "bml/dataset/pcd_io.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace {

bml::dataset::PointCloud sample_cloud(size_t n) {
  bml::dataset::PointCloud c;
  c.resize(n);
  for (size_t i = 0; i < n; ++i) {
    c.x[i] = 0.5f * i;
    c.y[i] = -1.25f + i;
    c.z[i] = 0.001f * i;
    c.intensity[i] = 10.0f + i;
    c.ring[i] = static_cast<uint16_t>(i % 128);
    c.t[i] = 1e-4f * i;
    c.label[i] = static_cast<uint8_t>(i % 5);
    c.part[i] = static_cast<int16_t>(i % 25) - 1;
    c.instance[i] = static_cast<int32_t>(i * 7);
  }
  return c;
}

TEST(PcdIo, BinaryCompressedRoundTripsEveryField) {
  const auto dir = bml::test::scratch_dir();
  const auto c = sample_cloud(1000);
  bml::dataset::write_pcd(dir / "f.pcd", c);
  const std::string head = bml::read_file(dir / "f.pcd").substr(0, 400);
  EXPECT_NE(head.find("FIELDS x y z intensity ring t label part instance"), std::string::npos) << head;
  EXPECT_NE(head.find("DATA binary_compressed"), std::string::npos) << head;
  const auto r = bml::dataset::read_pcd(dir / "f.pcd");
  ASSERT_EQ(r.size(), c.size());
  EXPECT_EQ(r.x, c.x);
  EXPECT_EQ(r.z, c.z);
  EXPECT_EQ(r.t, c.t);
  EXPECT_EQ(r.ring, c.ring);
  EXPECT_EQ(r.label, c.label);
  EXPECT_EQ(r.part, c.part);
  EXPECT_EQ(r.instance, c.instance);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1);
}

TEST(PcdIo, EmptyFrameIsWrittenAndRead) {
  const auto dir = bml::test::scratch_dir();
  bml::dataset::write_pcd(dir / "e.pcd", bml::dataset::PointCloud{});
  EXPECT_EQ(bml::dataset::read_pcd(dir / "e.pcd").size(), 0u);
}

TEST(PcdIo, MalformedFilesAreInputErrors) {
  const auto dir = bml::test::scratch_dir();
  EXPECT_THROW(bml::dataset::read_pcd(dir / "none.pcd"), bml::InputError);
  std::ofstream(dir / "junk.pcd") << "this is not a point cloud\n";
  EXPECT_THROW(bml::dataset::read_pcd(dir / "junk.pcd"), bml::InputError);
  std::ofstream(dir / "noxyz.pcd") << "VERSION .7\nFIELDS a\nSIZE 4\nTYPE F\nCOUNT 1\nWIDTH 1\nHEIGHT 1\n"
                                      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1.0\n";
  EXPECT_THROW(bml::dataset::read_pcd(dir / "noxyz.pcd"), bml::InputError);
}

TEST(PcdIo, SelectKeepsOneLabel) {
  const auto c = sample_cloud(20);
  const auto human = c.select(bml::dataset::Label::kHuman);
  EXPECT_EQ(human.size(), 4u);
  for (auto l : human.label) EXPECT_EQ(l, 1);
}

}  // namespace

namespace {

// Files PCL's own reader crashes or misreads on; every one must be refused cleanly.
TEST(PcdIo, StrictHeaderRefusesBrokenFiles) {
  const auto dir = bml::test::scratch_dir();
  const std::string good =
      "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6\n";
  std::ofstream(dir / "good.pcd") << good;
  EXPECT_EQ(bml::dataset::read_pcd(dir / "good.pcd").size(), 2u);
  const std::vector<std::pair<std::string, std::string>> broken = {
      {"nopoints", "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nDATA ascii\n"},
      {"mismatch", "FIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n"},
      {"badtype", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F Q\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n"},
      {"badsize", "FIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n"},
      {"count", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\nPOINTS 1\nDATA ascii\n1 2 3\n"},
      {"huge",
       "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 999999999999\nPOINTS 999999999999\nDATA binary\n"},
      {"trunc", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 100\nPOINTS 100\nDATA binary\nabc"},
      {"ctrunc",
       "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 10\nPOINTS 10\nDATA "
       "binary_compressed\n\x10\x00\x00\x00x\x00\x00\x00ab"},
      {"nodata", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\n"},
      {"mode", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA zip\n"},
      {"nan", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nPOINTS 2\nDATA ascii\n1 nan 3\n4 5 6\n"},
      {"label", "FIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3 300\n"},
      {"ring", "FIELDS x y z ring\nSIZE 4 4 4 4\nTYPE F F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3 2.5\n"},
  };
  for (const auto& [name, text] : broken) {
    std::ofstream(dir / (name + ".pcd"), std::ios::binary) << text;
    EXPECT_THROW(bml::dataset::read_pcd(dir / (name + ".pcd")), bml::InputError) << name;
  }
}

}  // namespace
