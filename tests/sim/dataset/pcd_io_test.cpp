#include "bml/dataset/pcd_io.hpp"

#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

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

// The compressed size a binary_compressed PCD file holds (the uint32 after the header).
uint32_t packed_size(const std::string& file) {
  const std::string data = "DATA binary_compressed\n";
  const size_t at = file.find(data);
  uint32_t packed = 0;
  if (at != std::string::npos && file.size() >= at + data.size() + 4) std::memcpy(&packed, file.data() + at + data.size(), 4);
  return packed;
}

// Our files against PCL's writeBinaryCompressed: the same header byte for byte, point data that
// PCL's reader decodes to exactly what PCL's writer stored, and LZF about as compact as PCL's
// (our encoder skips ahead in incompressible runs); the returned record is the file's size and
// checksum.
TEST(PcdIo, BinaryCompressedIsWhatPclReadsAsItsOwn) {
  const auto dir = bml::test::scratch_dir();
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  for (const size_t n : {size_t{1}, size_t{2}, size_t{20}, size_t{1000}, size_t{70000}}) {
    auto c = sample_cloud(n);
    // Some incompressible values beside the regular ones.
    for (size_t i = 0; i < n; i += 3) c.intensity[i] = static_cast<float>((i * 2654435761u) % 1000003) * 1e-3f;
    const auto ours = dir / ("ours_" + std::to_string(n) + ".pcd");
    const auto theirs = dir / ("pcl_" + std::to_string(n) + ".pcd");
    const bml::FileRecord record = bml::dataset::write_pcd(ours, c);
    ASSERT_EQ(pcl::PCDWriter().writeBinaryCompressed(theirs.string(), as_pcl(c)), 0);
    const std::string a = bml::read_file(ours), b = bml::read_file(theirs);
    const size_t head = a.find("DATA binary_compressed\n");
    ASSERT_NE(head, std::string::npos);
    EXPECT_EQ(a.substr(0, head), b.substr(0, head)) << n << " points";
    pcl::PCLPointCloud2 ra, rb;
    ASSERT_EQ(pcl::PCDReader().read(ours.string(), ra), 0) << n;
    ASSERT_EQ(pcl::PCDReader().read(theirs.string(), rb), 0) << n;
    EXPECT_EQ(ra.data, as_pcl(c).data) << n << " points";
    EXPECT_EQ(ra.data, rb.data) << n << " points";
    EXPECT_LE(packed_size(a), 1.1 * packed_size(b) + 64) << n << " points";
    EXPECT_EQ(record.bytes, a.size());
    EXPECT_EQ(record.sha256, bml::sha256_file(ours));
  }
  // No points: PCL's ASCII file, exactly.
  bml::dataset::write_pcd(dir / "ours_0.pcd", bml::dataset::PointCloud{});
  ASSERT_EQ(pcl::PCDWriter().writeASCII((dir / "pcl_0.pcd").string(), as_pcl(bml::dataset::PointCloud{})), 0);
  EXPECT_EQ(bml::read_file(dir / "ours_0.pcd"), bml::read_file(dir / "pcl_0.pcd"));
}

// Inputs at the edges of the LZF encoder, each decoded by PCL: random bits (nothing to match),
// one value throughout (back-references overlapping what they copy, up to 264 bytes), columns
// repeating exactly at the 8192-byte reach and just beyond it, and a run of random values
// followed by a copy of itself (matches after the search has sped up).
TEST(PcdIo, BinaryCompressedRoundTripsHardInputs) {
  const auto dir = bml::test::scratch_dir();
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  uint64_t state = 0x9E3779B97F4A7C15ULL;
  const auto next = [&] {
    state ^= state << 13, state ^= state >> 7, state ^= state << 17;
    return state;
  };
  const auto random_float = [&] { return static_cast<float>(static_cast<int64_t>(next() >> 40) - (int64_t{1} << 23)) * 1e-3f; };
  std::vector<std::pair<std::string, bml::dataset::PointCloud>> cases;
  for (const size_t n : {size_t{3}, size_t{5000}}) {
    bml::dataset::PointCloud r = sample_cloud(n);
    for (size_t i = 0; i < n; ++i) {
      r.x[i] = random_float(), r.y[i] = random_float(), r.z[i] = random_float(), r.t[i] = random_float();
      r.instance[i] = static_cast<int32_t>(next());
      r.ring[i] = static_cast<uint16_t>(next());
    }
    cases.emplace_back("random_" + std::to_string(n), r);
  }
  bml::dataset::PointCloud flat = sample_cloud(9000);
  for (auto* f : {&flat.x, &flat.y, &flat.z, &flat.intensity, &flat.t}) std::fill(f->begin(), f->end(), 1.0f);
  std::fill(flat.ring.begin(), flat.ring.end(), 7), std::fill(flat.label.begin(), flat.label.end(), 1);
  std::fill(flat.part.begin(), flat.part.end(), 3), std::fill(flat.instance.begin(), flat.instance.end(), 0);
  cases.emplace_back("flat", flat);
  for (const size_t period : {size_t{2048}, size_t{2049}}) {
    bml::dataset::PointCloud p = sample_cloud(3 * period + 17);
    for (size_t i = 0; i < p.size(); ++i) p.x[i] = p.y[i] = p.z[i] = static_cast<float>((i % period) * 2654435761u % 65521);
    cases.emplace_back("period_" + std::to_string(period), p);
  }
  bml::dataset::PointCloud twice = sample_cloud(4000);
  for (size_t i = 0; i < 1000; ++i) twice.x[i] = twice.x[i + 1000] = random_float();
  cases.emplace_back("twice", twice);
  for (const auto& [name, c] : cases) {
    const auto file = dir / (name + ".pcd");
    bml::dataset::write_pcd(file, c);
    pcl::PCLPointCloud2 r;
    ASSERT_EQ(pcl::PCDReader().read(file.string(), r), 0) << name;
    EXPECT_EQ(r.data, as_pcl(c).data) << name;
  }
  // A single value compresses to a small fraction, random bits grow by at most 1/32.
  EXPECT_LT(bml::read_file(dir / "flat.pcd").size(), 9000u * 29 / 20);
  EXPECT_LE(packed_size(bml::read_file(dir / "random_5000.pcd")), 5000u * 29 + 5000u * 29 / 32 + 1);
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
