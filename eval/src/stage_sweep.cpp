// The sweep stage: every model the run trained, on the sweep's test scenarios.
#include <spdlog/spdlog.h>
#include <tbb/global_control.h>

#include <bml/core/error.hpp>

#include "bml/eval/sweep.hpp"
#include "stages.hpp"

namespace bml::eval {

void validate_sweep(const RunConfig& config) {
  if (config.sweep.occlusion_levels.empty() || config.sweep.drop_rates.empty())
    throw InputError("sweep: needs at least one occlusion level and one drop rate");
  if (config.train.window > config.sweep.frames)
    throw InputError("sweep.frames: " + std::to_string(config.sweep.frames) + " frames, fewer than train.window (" +
                     std::to_string(config.train.window) + ")");
  for (const auto& v : config.sweep.viewer) {
    double level = 0, rate = 0;
    if (std::sscanf(v.c_str(), "%lf/%lf", &level, &rate) != 2)
      throw InputError("sweep.viewer: '" + v + "' is not \"level/rate\"");
  }
}

void run_sweep_stage(StageContext& context) {
  SweepRun run;
  run.out = context.out / "sweep";
  run.models = trained_models(context.config, context.out);
  run.training_data = context.out / "dataset";
  run.threads =
      static_cast<int>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  const SweepSummary s = run_sweep(context.config, run);
  context.manifest.add_file(context.out, "sweep/results.json");
  spdlog::info("sweep: {} cells x {} models, {} rows in {}", s.cells, run.models.size() + 1, s.rows,
               s.results.string());
}

}  // namespace bml::eval
