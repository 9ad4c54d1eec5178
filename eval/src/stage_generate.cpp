#include <spdlog/spdlog.h>

#include <bml/sim/generator.hpp>

#include "stages.hpp"

namespace bml::eval {

void validate_generate(const RunConfig& config) {
  sim::validate_generator_config(config.generate);
}

void run_generate(StageContext& context) {
  sim::GenerateOptions o;
  o.out = context.out / "dataset";
  o.resume = true;  // a rerun of the job with --resume keeps finished sequences
  sim::GeneratorConfig config = context.config.generate;
  o.resolved_config_yaml = cfg::to_yaml(cfg::write(config));
  const auto s = sim::generate(context.config.generate, o);
  context.manifest.add_file(context.out, "dataset/manifest.json");
  spdlog::info("generate: {} sequences ({} frames) in {}", s.generated + s.skipped, s.frames, o.out.string());
}

}  // namespace bml::eval
