#include "bml/core/limits.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "bml/core/npy.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace bml {
namespace {
namespace fs = std::filesystem;

// Restores the default caps when a test ends.
struct ScopedLimits {
  explicit ScopedLimits(ProcessLimits l) { set_process_limits(l); }
  ~ScopedLimits() { set_process_limits({}); }
};

std::string message(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(Limits, ResidentAndPhysicalMemoryAreMeasured) {
  EXPECT_GT(resident_bytes(), uint64_t{1} << 20);
  EXPECT_GT(physical_memory_bytes(), resident_bytes());
}

TEST(Limits, ReadersRefuseFilesOverTheCap) {
  const fs::path dir = test::scratch_dir();
  write_file_atomic(dir / "big.txt", std::string(3000, 'x'));
  npy::Archive a;
  a.emplace("x", npy::Array::from_double({500}, std::vector<double>(500, 1.0)));
  npy::save_npz(dir / "big.npz", a);
  EXPECT_EQ(read_file(dir / "big.txt").size(), 3000u);
  EXPECT_EQ(npy::load_npz(dir / "big.npz").size(), 1u);
  const ScopedLimits cap({2048, 0});
  const std::string m = message([&] { read_file(dir / "big.txt"); });
  EXPECT_NE(m.find("big.txt: file is 3000 bytes, over the file size cap of 2048 bytes (--max-file-mb)"), std::string::npos)
      << m;
  EXPECT_THROW(read_file(dir / "big.txt"), InputError);
  EXPECT_THROW(npy::load_npz(dir / "big.npz"), InputError);
  // A reader's own lower limit names the kind of file instead.
  set_process_limits({});
  EXPECT_NE(message([&] { read_file(dir / "big.txt", 100); }).find("over the limit of 100 bytes"), std::string::npos);
}

TEST(Limits, MemoryCapStopsWithAResourceError) {
  EXPECT_NO_THROW(check_memory("no cap"));
  const ScopedLimits cap({ProcessLimits{}.max_file_bytes, 1 << 20});
  EXPECT_THROW(check_memory("here"), ResourceError);
  const std::string m = message([] { check_memory("generate seq_000001: frame 7"); });
  EXPECT_EQ(m.rfind("generate seq_000001: frame 7: resident memory ", 0), 0u) << m;
  EXPECT_NE(m.find("over the cap of 1.0 MiB (--max-memory-mb)"), std::string::npos) << m;
  set_process_limits({ProcessLimits{}.max_file_bytes, uint64_t{1} << 50});
  EXPECT_NO_THROW(check_memory("a large cap"));
}

}  // namespace
}  // namespace bml
