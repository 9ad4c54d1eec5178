#pragma once
// A small dataset from the real generator for tests that read datasets. Header-only so the
// support library does not link the simulator; the test links bml::sim.
#include <unistd.h>

#include <bml/sim/generator.hpp>
#include <bml/testsupport/shared_data.hpp>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace bml::test {

// A small, fast scenario: `sequences` x `frames` of one procedural subject 4-6 m from `sensor`
// (30 Hz motion, 8 time slices, a few boxes, no whole-scan PCDs). Tests change what they probe.
inline sim::GeneratorConfig small_scenario(uint64_t seed, int sequences, int frames,
                                           const std::string& sensor) {
  sim::GeneratorConfig c;
  c.dataset.seed = seed;
  c.dataset.sequences = sequences;
  c.dataset.frames = frames;
  c.dataset.slices = 8;
  c.sensor.model = sensor;
  c.scene.clutter.count = 3;
  c.scene.subject.min_distance_m = 4;
  c.scene.subject.max_distance_m = 6;
  c.scene.subject.motion_fps = 30;
  c.output.frame_pcd = false;
  return c;
}

// Generates `config` into a directory unique to this process (parallel test processes never
// share one) under the build's scratch root, and returns it.
inline std::filesystem::path generated_dataset(const sim::GeneratorConfig& config, const std::string& tag) {
  const std::filesystem::path dir = binary_dir() / "test-scratch" / (tag + "_" + std::to_string(::getpid()));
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
