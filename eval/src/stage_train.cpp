// The closed loop's network stages: train on the generated dataset, infer on the evaluated split.
#include <spdlog/spdlog.h>
#include <tbb/global_control.h>

#include <bml/capture_torch/trainer.hpp>
#include <algorithm>
#include <bml/core/error.hpp>

#include "stages.hpp"

namespace bml::eval {
namespace {

int threads() {
  return static_cast<int>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
}

}  // namespace

void validate_train(const RunConfig& config) {
  for (size_t k = 0; k < config.baselines.size(); ++k) {
    const std::string& b = config.baselines[k];
    if (b != "lidarcap" && b != "livehps")
      throw InputError("baselines[" + std::to_string(k) + "]: '" + b + "' is not one of lidarcap, livehps");
  }
  capture::validate(config.train);
  for (size_t k = 0; k < config.ablations.size(); ++k) {
    try {
      capture::validate(capture::with_ablation(config.train, config.ablations[k]));
    } catch (const InputError& e) {
      throw InputError("ablations[" + std::to_string(k) + "]: " + e.what());
    }
  }
  if (config.train.architecture != "bmlicap")
    throw InputError("train.architecture: the run's main model is bmlicap; list baselines under baselines:");
  if (config.train.window > config.generate.dataset.frames)
    throw InputError("train.window: " + std::to_string(config.train.window) +
                     " frames, but generate.dataset.frames is " +
                     std::to_string(config.generate.dataset.frames));
}

void validate_pretrain(const RunConfig&) {}

void run_pretrain(StageContext& context) {
  capture_torch::PretrainRun run;
  run.data = context.out / "dataset";
  run.out = context.out / "pretrain";
  run.threads = threads();
  const auto s = capture_torch::pretrain(context.config.train, run);
  context.manifest.add_file(context.out, "pretrain/encoder.pt");
  spdlog::info("pretrain: part accuracy {:.1f}%, joints {:.1f} mm on {} validation frames", 100 * s.val_part_accuracy,
               s.val_joint_mm, s.val_frames);
}

void run_train(StageContext& context) {
  capture_torch::TrainRun run;
  run.data = context.out / "dataset";
  run.out = context.out / "train";
  run.resume = true;
  run.threads = threads();
  // The pre-train stage's encoder, unless the config names its own.
  capture::TrainConfig config = context.config.train;
  const auto& stages = context.config.run.stages;
  if (config.encoder.empty() && std::find(stages.begin(), stages.end(), "pretrain") != stages.end()) {
    config.encoder.resolved = context.out / "pretrain" / "encoder.pt";
    config.encoder.text = config.encoder.resolved.string();
  }
  const auto s = capture_torch::train(config, run);
  for (const char* f : {"train/best.pt", "train/metrics.csv", "train/metrics.jsonl"})
    context.manifest.add_file(context.out, f);
  spdlog::info("train: best val MPJPE {:.1f} mm (mean-pose baseline {:.1f} mm), {} parameters",
               s.best_val_mpjpe_mm, s.mean_pose_mpjpe_mm, s.parameters);
  // Each baseline with the same data, schedule and seed, into train_<name>/.
  for (const std::string& name : context.config.baselines) {
    capture::TrainConfig c = config;
    c.architecture = name;
    if (name == "livehps") c.encoder = {};
    run.out = context.out / ("train_" + name);
    const auto b = capture_torch::train(c, run);
    for (const char* f : {"best.pt", "metrics.csv", "metrics.jsonl"})
      context.manifest.add_file(context.out, "train_" + name + "/" + f);
    spdlog::info("train {}: best val MPJPE {:.1f} mm, {} parameters", name, b.best_val_mpjpe_mm, b.parameters);
  }
  // Each ablation of the main model, into train_ablation_<name>/.
  for (const std::string& name : context.config.ablations) {
    run.out = context.out / ("train_ablation_" + name);
    const auto b = capture_torch::train(capture::with_ablation(config, name), run);
    for (const char* f : {"best.pt", "metrics.csv", "metrics.jsonl"})
      context.manifest.add_file(context.out, "train_ablation_" + name + "/" + f);
    spdlog::info("train ablation {}: best val MPJPE {:.1f} mm, {} parameters", name, b.best_val_mpjpe_mm,
                 b.parameters);
  }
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
