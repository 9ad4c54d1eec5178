#pragma once
// Access to the reference data in ../shared/data for tests.
// Outside CI a missing folder skips the test with a clear message;
// under CI=true its absence is a failure.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace bml::test {

// <repo>/../shared/data, or $BML_SHARED_DATA when set.
std::filesystem::path shared_data_root();
// True when CI=true is set in the environment.
bool running_in_ci();
// A scratch directory unique to the running test, removed and recreated.
std::filesystem::path scratch_dir();
// The build tree the tests belong to ($BML_BINARY_DIR, else the one CMake configured).
std::filesystem::path binary_dir();

}  // namespace bml::test

// Resolves `rel` under the shared data root into `var`; skips (or fails in CI)
// when it does not exist.
#define BML_REQUIRE_SHARED(var, rel)                                                    \
  const std::filesystem::path var = ::bml::test::shared_data_root() / (rel);            \
  if (!std::filesystem::exists(var)) {                                                  \
    if (::bml::test::running_in_ci()) {                                                 \
      FAIL() << "shared data missing under CI: " << var.string();                       \
    } else {                                                                            \
      GTEST_SKIP() << "shared data not found: " << var.string()                         \
                   << " (check out ../shared next to the repository to run this test)"; \
    }                                                                                   \
  }
