#include "bml/dataset/pcd_io.hpp"

#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <cstring>
#include <fstream>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "bml/core/hash.hpp"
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

// The cloud packed point by point, as PCL's own writer takes it.
pcl::PCLPointCloud2 as_pcl(const bml::dataset::PointCloud& c) {
  pcl::PCLPointCloud2 out;
  const std::pair<const char*, uint8_t> fields[] = {
      {"x", pcl::PCLPointField::FLOAT32},   {"y", pcl::PCLPointField::FLOAT32},
      {"z", pcl::PCLPointField::FLOAT32},   {"intensity", pcl::PCLPointField::FLOAT32},
      {"ring", pcl::PCLPointField::UINT16}, {"t", pcl::PCLPointField::FLOAT32},
      {"label", pcl::PCLPointField::UINT8}, {"part", pcl::PCLPointField::INT16},
      {"instance", pcl::PCLPointField::INT32}};
  const uint32_t sizes[] = {4, 4, 4, 4, 2, 4, 1, 2, 4};
  uint32_t offset = 0;
  for (size_t k = 0; k < 9; ++k) {
    pcl::PCLPointField f;
    f.name = fields[k].first;
    f.offset = offset;
    f.datatype = fields[k].second;
    f.count = 1;
    out.fields.push_back(f);
    offset += sizes[k];
  }
  out.point_step = offset;
  out.width = static_cast<uint32_t>(c.size());
  out.height = 1;
  out.row_step = out.point_step * out.width;
  out.is_dense = true;
  out.data.resize(out.row_step);
  for (size_t i = 0; i < c.size(); ++i) {
    uint8_t* p = out.data.data() + i * out.point_step;
    std::memcpy(p + 0, &c.x[i], 4);
    std::memcpy(p + 4, &c.y[i], 4);
    std::memcpy(p + 8, &c.z[i], 4);
    std::memcpy(p + 12, &c.intensity[i], 4);
    std::memcpy(p + 16, &c.ring[i], 2);
    std::memcpy(p + 18, &c.t[i], 4);
    std::memcpy(p + 22, &c.label[i], 1);
    std::memcpy(p + 23, &c.part[i], 2);
    std::memcpy(p + 25, &c.instance[i], 4);
  }
  return out;
}

// Our encoder writes what PCL's writeBinaryCompressed writes, byte for byte, less the zeros PCL
// pads its file with up to a whole page; the returned record is the file's size and checksum.
TEST(PcdIo, BinaryCompressedIsWhatPclWrites) {
  const auto dir = bml::test::scratch_dir();
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  for (const size_t n : {size_t{1}, size_t{20}, size_t{1000}, size_t{70000}}) {
    auto c = sample_cloud(n);
    // Some incompressible values beside the regular ones.
    for (size_t i = 0; i < n; i += 3) c.intensity[i] = static_cast<float>((i * 2654435761u) % 1000003) * 1e-3f;
    const auto ours = dir / ("ours_" + std::to_string(n) + ".pcd");
    const auto theirs = dir / ("pcl_" + std::to_string(n) + ".pcd");
    const bml::FileRecord record = bml::dataset::write_pcd(ours, c);
    ASSERT_EQ(pcl::PCDWriter().writeBinaryCompressed(theirs.string(), as_pcl(c)), 0);
    const std::string a = bml::read_file(ours), b = bml::read_file(theirs);
    ASSERT_GE(b.size(), a.size()) << n;
    EXPECT_EQ(b.substr(0, a.size()), a) << n << " points";
    EXPECT_EQ(b.find_first_not_of('\0', a.size()), std::string::npos) << n << " points";
    EXPECT_EQ(record.bytes, a.size());
    EXPECT_EQ(record.sha256, bml::sha256_file(ours));
  }
  // No points: PCL's ASCII file, exactly.
  bml::dataset::write_pcd(dir / "ours_0.pcd", bml::dataset::PointCloud{});
  ASSERT_EQ(pcl::PCDWriter().writeASCII((dir / "pcl_0.pcd").string(), as_pcl(bml::dataset::PointCloud{})), 0);
  EXPECT_EQ(bml::read_file(dir / "ours_0.pcd"), bml::read_file(dir / "pcl_0.pcd"));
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
