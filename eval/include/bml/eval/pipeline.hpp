#pragma once
// The main job: load and validate a run config (every fault is reported before
// anything is written), create the output directory, run the configured stages
// in order, and finish with resolved_config.yaml and manifest.json.
#include <bml/core/files.hpp>
#include <bml/core/manifest.hpp>
#include <bml/eval/run_config.hpp>
#include <filesystem>
#include <string>
#include <vector>

namespace bml::eval {

struct StageContext {
  const RunConfig& config;
  std::filesystem::path out;  // the run's output directory
  Manifest& manifest;         // stages add the files they write (paths relative to out)
};

struct Stage {
  const char* name;
  const char* summary;
  // Throws InputError for anything in the config this stage cannot use.
  void (*validate)(const RunConfig& config);
  void (*run)(StageContext& context);
};

// Every stage the pipeline knows, in pipeline order.
const std::vector<Stage>& stages();

struct RunOptions {
  std::filesystem::path config_file;
  std::vector<std::string> overrides;  // --set key.path=value
  std::string out;                     // empty = run.out from the config
  ExistingOutput existing = ExistingOutput::kRefuse;
};

// Loads, overrides and checks the config, including each stage's validate().
RunConfig load_run_config(const RunOptions& options, cfg::Node* resolved = nullptr);

// Runs the job; returns the output directory.
std::filesystem::path run_pipeline(const RunOptions& options);

}  // namespace bml::eval
