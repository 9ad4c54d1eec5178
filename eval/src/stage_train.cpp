// The closed loop's network stages: train on the generated dataset, infer on the evaluated split.
#include <spdlog/spdlog.h>
#include <tbb/global_control.h>

#include <bml/capture_torch/trainer.hpp>
#include <bml/core/error.hpp>

#include "stages.hpp"

namespace bml::eval {
namespace {

int threads() {
  return static_cast<int>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
}

}  // namespace

void validate_train(const RunConfig& config) {
  if (config.train.window > config.generate.dataset.frames)
    throw InputError("train.window: " + std::to_string(config.train.window) +
                     " frames, but generate.dataset.frames is " +
                     std::to_string(config.generate.dataset.frames));
}

void run_train(StageContext& context) {
  capture_torch::TrainRun run;
  run.data = context.out / "dataset";
  run.out = context.out / "train";
  run.resume = true;
  run.threads = threads();
  const auto s = capture_torch::train(context.config.train, run);
  for (const char* f : {"train/best.pt", "train/metrics.csv", "train/metrics.jsonl"})
    context.manifest.add_file(context.out, f);
  spdlog::info("train: best val MPJPE {:.1f} mm (mean-pose baseline {:.1f} mm), {} parameters",
               s.best_val_mpjpe_mm, s.mean_pose_mpjpe_mm, s.parameters);
}

void validate_infer(const RunConfig&) {}

void run_infer(StageContext& context) {
  capture_torch::InferRun run;
  run.data = context.out / "dataset";
  run.checkpoint = context.out / "train" / "best.pt";
  run.out = context.out / "predictions";
  run.split = context.config.evaluate.split;
  run.threads = threads();
  const auto s = capture_torch::infer(run);
  spdlog::info("infer: {} sequences, {} frames, {:.1f} frames/s", s.sequences, s.frames,
               s.frames_per_second());
}

}  // namespace bml::eval
