#pragma once
// A small dataset from the real generator for tests that read datasets. Header-only so the
// support library does not link the simulator; the test links bml::sim.
#include <unistd.h>

#include <bml/sim/generator.hpp>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace bml::test {

// Generates `config` into a directory unique to this process (parallel test processes never
// share one) under the build's scratch root, and returns it.
inline std::filesystem::path generated_dataset(const sim::GeneratorConfig& config, const std::string& tag) {
  const char* bin = std::getenv("BML_BINARY_DIR");
  const std::filesystem::path dir =
      std::filesystem::path(bin ? bin : std::filesystem::temp_directory_path().string()) / "test-scratch" /
      (tag + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  sim::GenerateOptions o;
  o.out = dir;
  o.workers = 2;
  o.resolved_config_yaml = "dataset: {}\n";
  if (!sim::generate(config, o).complete)
    throw std::runtime_error("test dataset incomplete: " + dir.string());
  return dir;
}

}  // namespace bml::test
