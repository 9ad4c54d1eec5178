#include "bml/testsupport/shared_data.hpp"

#include <cstdlib>
#include <string_view>

namespace bml::test {

std::filesystem::path shared_data_root() {
  if (const char* env = std::getenv("BML_SHARED_DATA")) return env;
  const char* src = std::getenv("BML_SOURCE_DIR");
  const std::filesystem::path repo = src ? src : std::filesystem::current_path();
  return (repo / ".." / "shared" / "data").lexically_normal();
}

bool running_in_ci() {
  const char* ci = std::getenv("CI");
  return ci && std::string_view(ci) == "true";
}

std::filesystem::path binary_dir() {
  const char* bin = std::getenv("BML_BINARY_DIR");
  return bin && *bin ? std::filesystem::path(bin) : std::filesystem::path(BML_TEST_BINARY_DIR);
}

std::filesystem::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::filesystem::path dir =
      binary_dir() / "test-scratch" / (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace bml::test
