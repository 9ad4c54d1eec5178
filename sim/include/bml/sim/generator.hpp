#pragma once
// The paired point-cloud / motion dataset generator (docs/dataset-format.md).
//
// Sequence i is a pure function of (config, seed, i): its layout, motion,
// noise and frame drops come from streams keyed by i, so the bytes do not
// depend on --workers, on sharding or on interruption. Every file is written
// to a temp name and renamed; a sequence counts as done only when its
// sequence.json (with the checksums of its files) is in place, and the root
// manifest.json is written last, once every sequence is done.
#include <bml/sim/generator_config.hpp>
#include <cstdint>
#include <filesystem>
#include <string>

namespace bml::sim {

struct GenerateOptions {
  std::filesystem::path out;
  int shard_index = 0, shard_count = 1;  // this run generates sequences i with i % count == index
  bool resume = false;                   // keep finished sequences, redo unfinished ones
  bool force = false;                    // write into a non-empty directory
  int workers = 1;                       // sequences generated in parallel
  std::string resolved_config_yaml;      // written as resolved_config.yaml
};

// Where generation time goes, summed over sequences (seconds of wall time per worker).
struct GenerateTimings {
  double setup = 0;      // layout, body, motion, MuJoCo world
  double control = 0;    // occlusion controller probes
  double world = 0;      // physics stepping and skinning inside sweeps
  double cast = 0;       // sweeps without their world callbacks: rays, casts, noise
  double occlusion = 0;  // per-frame occlusion measurement (clean sweeps)
  double write = 0;      // PCD, KITTI, EXR, npz, checksums
  GenerateTimings& operator+=(const GenerateTimings& o);
  double total() const { return setup + control + world + cast + occlusion + write; }
};

struct GenerateSummary {
  int generated = 0, skipped = 0;
  long frames = 0;
  bool complete = false;  // every sequence done and manifest.json written
  GenerateTimings timings;
};

// InputError for a config the generator cannot use (checked before anything is written).
void validate_generator_config(const GeneratorConfig& config);

GenerateSummary generate(const GeneratorConfig& config, const GenerateOptions& options);

// One sequence into `dir` (created); returns its frame count.
int generate_sequence(const GeneratorConfig& config, uint64_t index, const std::filesystem::path& dir,
                      GenerateTimings* timings = nullptr);

// "seq_000042"
std::string sequence_name(uint64_t index);

}  // namespace bml::sim
