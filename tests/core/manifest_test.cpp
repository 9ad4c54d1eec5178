#include "bml/core/manifest.hpp"

#include <gtest/gtest.h>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "bml/testsupport/shared_data.hpp"

TEST(Manifest, RoundTripAndVerify) {
  const auto dir = bml::test::scratch_dir();
  std::filesystem::create_directories(dir / "seq0");
  bml::write_file_atomic(dir / "seq0" / "a.bin", "aaaa");
  bml::write_file_atomic(dir / "b.txt", "bb");
  bml::Manifest m;
  m.metadata_json = R"({"seed": 3})";
  m.add_file(dir, "seq0/a.bin");
  m.add_file(dir, "b.txt");
  m.write(dir);
  const auto back = bml::Manifest::read(dir);
  ASSERT_EQ(back.files.size(), 2u);
  EXPECT_EQ(back.files[0].bytes, 4u);
  EXPECT_TRUE(bml::verify_manifest(dir).ok());
}

TEST(Manifest, NamesMissingAndCorruptFiles) {
  const auto dir = bml::test::scratch_dir();
  bml::write_file_atomic(dir / "a", "1");
  bml::write_file_atomic(dir / "b", "2");
  bml::Manifest m;
  m.add_file(dir, "a");
  m.add_file(dir, "b");
  m.write(dir);
  std::filesystem::remove(dir / "a");
  bml::write_file_atomic(dir / "b", "3");
  const auto r = bml::verify_manifest(dir);
  EXPECT_EQ(r.missing, std::vector<std::string>{"a"});
  EXPECT_EQ(r.corrupt, std::vector<std::string>{"b"});
}

TEST(Manifest, MalformedManifestIsAnInputError) {
  const auto dir = bml::test::scratch_dir();
  bml::write_file_atomic(dir / "manifest.json", "{\"files\": [");
  EXPECT_THROW(bml::Manifest::read(dir), bml::InputError);
  bml::write_file_atomic(dir / "manifest.json",
                         R"({"format_version": 1, "files": [{"path": "../x", "sha256": "", "bytes": 0}]})");
  EXPECT_THROW(bml::Manifest::read(dir), bml::InputError);
  EXPECT_THROW(bml::Manifest::read(dir / "nowhere"), bml::InputError);
  bml::write_file_atomic(dir / "manifest.json", R"({"format_version": 1e999})");
  EXPECT_THROW(bml::Manifest::read(dir), bml::InputError);
}
