#include "bml/core/files.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>

#include "bml/core/error.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace fs = std::filesystem;

namespace {

size_t count_entries(const fs::path& dir) {
  return static_cast<size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

TEST(Files, AtomicWriteReplacesContentAndLeavesNoTemp) {
  const auto dir = bml::test::scratch_dir();
  bml::write_file_atomic(dir / "a.txt", "first");
  bml::write_file_atomic(dir / "a.txt", "second");
  EXPECT_EQ(bml::read_file(dir / "a.txt"), "second");
  EXPECT_EQ(count_entries(dir), 1u);
}

TEST(Files, AtomicWriteIntoMissingDirectoryFailsCleanly) {
  const auto dir = bml::test::scratch_dir();
  EXPECT_THROW(bml::write_file_atomic(dir / "no" / "a.txt", "x"), bml::RuntimeError);
}

TEST(Files, AtomicWriteThatRunsOutOfSpaceLeavesNothing) {
  // A file-size limit makes write() fail the way a full disk does, even as root.
  const auto dir = bml::test::scratch_dir();
  bml::write_file_atomic(dir / "a.txt", "old");
  struct rlimit old_limit {};
  ::getrlimit(RLIMIT_FSIZE, &old_limit);
  auto* old_handler = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = old_limit;
  small.rlim_cur = 1024;
  ::setrlimit(RLIMIT_FSIZE, &small);
  std::string message;
  try {
    bml::write_file_atomic(dir / "a.txt", std::string(64 * 1024, 'x'));
  } catch (const bml::RuntimeError& e) {
    message = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &old_limit);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_NE(message.find("a.txt: write failed"), std::string::npos) << message;
  EXPECT_EQ(bml::read_file(dir / "a.txt"), "old");
  EXPECT_EQ(count_entries(dir), 1u);
}

TEST(Files, AtomicFileIsInvisibleUntilCommitted) {
  const auto dir = bml::test::scratch_dir();
  {
    bml::AtomicFile f(dir / "b.bin");
    f.stream() << "partial";
    EXPECT_FALSE(fs::exists(dir / "b.bin"));
  }
  EXPECT_EQ(count_entries(dir), 0u);
  bml::AtomicFile g(dir / "b.bin");
  g.stream() << "done";
  g.commit();
  EXPECT_EQ(bml::read_file(dir / "b.bin"), "done");
}

TEST(Files, ReadFileRefusesMissingAndOversized) {
  const auto dir = bml::test::scratch_dir();
  EXPECT_THROW(bml::read_file(dir / "none"), bml::InputError);
  bml::write_file_atomic(dir / "big", std::string(100, 'x'));
  EXPECT_THROW(bml::read_file(dir / "big", 10), bml::InputError);
}

TEST(Files, OutputDirIsRemovedUnlessKept) {
  const auto dir = bml::test::scratch_dir();
  { bml::OutputDir out(dir / "run1", bml::ExistingOutput::kRefuse); }
  EXPECT_FALSE(fs::exists(dir / "run1"));
  {
    bml::OutputDir out(dir / "run2", bml::ExistingOutput::kRefuse);
    out.keep();
  }
  EXPECT_TRUE(fs::exists(dir / "run2"));
}

TEST(Files, NonEmptyOutputDirNeedsResumeOrForce) {
  const auto dir = bml::test::scratch_dir();
  bml::write_file_atomic(dir / "x", "1");
  EXPECT_THROW(bml::OutputDir(dir, bml::ExistingOutput::kRefuse), bml::InputError);
  { bml::OutputDir resumed(dir, bml::ExistingOutput::kResume); }
  EXPECT_TRUE(fs::exists(dir / "x"));  // an existing directory is never removed
}

}  // namespace
