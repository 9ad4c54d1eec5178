#pragma once
// The closed-loop robustness sweep (run stage `sweep`, `bmlicap sweep`): for every occlusion
// level x frame-drop rate of the config's `sweep` section, a deterministic test set is generated
// (a seed no training set uses, the controller's wall set to the level, i.i.d. frame drops at the
// rate), every model is run on it and scored beside the mean-pose reference. Writes, under `out`:
//   data/<cell>/          the test sets (resumable)
//   pred/<model>/<cell>/  each model's predictions
//   viewer/<cell>_<sequence>.json  points, GT and predicted skeletons for the report's viewer
//   cells/<cell>.json     the rows of each finished cell, keyed by a hash of its inputs (a resumed
//                         sweep keeps the cells whose key matches)
//   results.json          every row (model x cell), the input of `bmlicap report`
#include <bml/eval/run_config.hpp>
#include <filesystem>
#include <string>
#include <vector>

namespace bml::eval {

struct SweepModel {
  std::string name;
  std::filesystem::path checkpoint;
};

struct SweepRun {
  std::filesystem::path out;
  std::vector<SweepModel> models;
  std::filesystem::path training_data;  // its train split gives the mean pose of the reference
  int threads = 1;
};

struct SweepSummary {
  size_t cells = 0, rows = 0;
  std::filesystem::path results;
};

// Cell folder name of (level, rate), e.g. "occ0.40_drop0.25".
std::string sweep_cell_name(double level, double rate);
// The models a run trained: train/best.pt as "bmlicap-<size>", train_<baseline>/best.pt.
std::vector<SweepModel> trained_models(const RunConfig& config, const std::filesystem::path& run_out);

SweepSummary run_sweep(const RunConfig& config, const SweepRun& run);

}  // namespace bml::eval
