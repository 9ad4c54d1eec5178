#include "bml/core/hash.hpp"

#include <gtest/gtest.h>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "bml/testsupport/shared_data.hpp"

TEST(Hash, Sha256KnownVectors) {
  EXPECT_EQ(bml::sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(bml::sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(Hash, FileHashEqualsBytesHash) {
  const auto dir = bml::test::scratch_dir();
  const std::string data(200000, 'q');
  bml::write_file_atomic(dir / "f", data);
  EXPECT_EQ(bml::sha256_file(dir / "f"), bml::sha256_hex(data));
  EXPECT_THROW(bml::sha256_file(dir / "missing"), bml::InputError);
}
