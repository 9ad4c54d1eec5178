#include "bml/eval/pipeline.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <nlohmann/json.hpp>

#include "bml/core/error.hpp"
#include "stages.hpp"

namespace bml::eval {
namespace fs = std::filesystem;

const std::vector<Stage>& stages() {
  static const std::vector<Stage> all = {
      {"generate", "synthetic LiDAR dataset of the configured scene into <out>/dataset (as bmlicap generate)",
       validate_generate, run_generate},
      {"pretrain",
       "PointNet++ pre-training on the human instances of <out>/dataset into <out>/pretrain; the train stage "
       "then starts from its encoder (as bmlicap pretrain)",
       validate_pretrain, run_pretrain},
      {"train",
       "BMLiCap training on <out>/dataset into <out>/train, and each baseline into <out>/train_<name> (as "
       "bmlicap train)",
       validate_train, run_train},
      {"infer",
       "sliding-window inference of <out>/train/best.pt on the evaluated split into <out>/predictions",
       validate_infer, run_infer},
      {"evaluate", "metrics of the predictions against the ground truth, beside a mean-pose baseline",
       validate_evaluate, run_evaluate},
      {"sweep",
       "every trained model on fresh test scenarios at each occlusion level x frame-drop rate, scored into "
       "<out>/sweep/results.json (as bmlicap sweep)",
       validate_sweep, run_sweep_stage},
      {"report",
       "the sweep as report.csv, report.md, PNG plots and index.html with a 3D viewer into <out>/report (as "
       "bmlicap report)",
       validate_report, run_report},
      {"representation_study",
       "compression study of the motion representations (Bezier+TAD, linear, DCT, B-spline) on the "
       "configured motion",
       validate_representation_study, run_representation_study},
  };
  return all;
}

RunConfig load_run_config(const RunOptions& options, cfg::Node* resolved) {
  RunConfig config;
  cfg::load(options.config_file, options.overrides, config);
  if (config.run.stages.empty())
    throw InputError(options.config_file.string() + ": run.stages: no stages listed");
  for (const auto& name : config.run.stages) {
    const auto& all = stages();
    const auto it = std::find_if(all.begin(), all.end(), [&](const Stage& s) { return name == s.name; });
    if (it == all.end()) {
      std::string known;
      for (const auto& s : all) known += (known.empty() ? "" : ", ") + std::string(s.name);
      throw InputError(options.config_file.string() + ": run.stages: unknown stage '" + name +
                       "' (known: " + known + ")");
    }
    it->validate(config);
  }
  if (resolved) *resolved = cfg::write(config);
  return config;
}

fs::path run_pipeline(const RunOptions& options) {
  cfg::Node resolved;
  const RunConfig config = load_run_config(options, &resolved);
  const fs::path out = options.out.empty() ? fs::path(config.run.out) : fs::path(options.out);

  OutputDir dir(out, options.existing);
  write_file_atomic(out / "resolved_config.yaml", cfg::to_yaml(resolved));
  Manifest manifest;
  manifest.add_file(out, "resolved_config.yaml");

  nlohmann::json timings = nlohmann::json::object();
  for (const auto& name : config.run.stages) {
    const auto& all = stages();
    const Stage& stage =
        *std::find_if(all.begin(), all.end(), [&](const Stage& s) { return name == s.name; });
    spdlog::info("stage {}: {}", stage.name, stage.summary);
    const auto start = std::chrono::steady_clock::now();
    StageContext context{config, out, manifest};
    stage.run(context);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    timings[stage.name] = seconds;
    spdlog::info("stage {} done in {:.1f} s", stage.name, seconds);
  }

  nlohmann::json meta{{"run", config.run.name},
                      {"seed", config.run.seed},
                      {"stages", config.run.stages},
                      {"stage_seconds", timings},
                      {"tool", "bmlicap 0.1.0"}};
  manifest.metadata_json = meta.dump();
  manifest.write(out);
  dir.keep();
  return out;
}

}  // namespace bml::eval
