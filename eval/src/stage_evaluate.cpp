#include <spdlog/spdlog.h>

#include <bml/core/files.hpp>

#include "bml/eval/evaluate.hpp"
#include "stages.hpp"

namespace bml::eval {

void validate_evaluate(const RunConfig&) {}

void run_evaluate(StageContext& context) {
  const RunConfig& c = context.config;
  MetricOptions m = c.evaluate.metrics;
  if (c.generate.sensor.rate_hz > 0) m.fps = c.generate.sensor.rate_hz;
  const DatasetEvaluation e =
      evaluate_dataset(context.out / "predictions", context.out / "dataset", c.evaluate.split, m);
  write_file_atomic(context.out / "evaluation.json", dataset_evaluation_json(e, m));
  write_file_atomic(context.out / "evaluation.txt", dataset_evaluation_text(e, m));
  context.manifest.add_file(context.out, "evaluation.json");
  context.manifest.add_file(context.out, "evaluation.txt");
  spdlog::info("evaluate: MPJPE {:.1f} mm, PA-MPJPE {:.1f} mm on {} frames (mean-pose baseline {:.1f} mm)",
               e.all.mpjpe_mm, e.all.pa_mpjpe_mm, e.frames, e.mean_pose.mpjpe_mm);
}

}  // namespace bml::eval
