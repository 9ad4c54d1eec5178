// `bmlicap sweep --config C`: the closed-loop occlusion x frame-drop sweep. Without --model it
// runs the config's generate and train stages, then the sweep (and the report when the config
// lists it); with --model NAME=CHECKPOINT it sweeps those checkpoints alone.
#include <algorithm>
#include <cstdio>

#include "bml/eval/pipeline.hpp"
#include "bml/eval/sweep.hpp"
#include "command.hpp"

namespace {

namespace fs = std::filesystem;

struct Options {
  bml::eval::RunOptions run;
  std::vector<std::string> models;
  std::string train_data;
  bool resume = false, force = false;
};

// --model NAME=CHECKPOINT into a sweep model.
bml::eval::SweepModel parse_model(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw bml::InputError("--model: expected NAME=CHECKPOINT, got '" + text + "'");
  return {text.substr(0, eq), fs::path(text.substr(eq + 1))};
}

void setup(CLI::App& app) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "sweep",
      "Closed-loop robustness sweep: fresh deterministic test scenarios at every occlusion level x frame-drop "
      "rate of the config's sweep section, every model run and scored beside a mean-pose reference "
      "(results.json, the input of bmlicap report)");
  cmd->add_option("--config", o->run.config_file, "Run config (YAML), e.g. configs/sweeps/occlusion.yaml")->required();
  cmd->add_option("--set", o->run.overrides, "Override a config value: key.path=value (repeatable)");
  cmd->add_option("--out", o->run.out, "Output directory (default: run.out of the config)");
  cmd->add_option("--model", o->models,
                  "Sweep this checkpoint only, as NAME=CHECKPOINT (repeatable); skips generate and train");
  cmd->add_option("--train-data", o->train_data,
                  "With --model: the training dataset whose mean pose is the reference (required)");
  cmd->add_flag("--resume", o->resume, "Continue in an existing output directory");
  cmd->add_flag("--force", o->force, "Write into a non-empty output directory");
  cmd->callback([o] {
    o->run.existing = o->force    ? bml::ExistingOutput::kOverwrite
                      : o->resume ? bml::ExistingOutput::kResume
                                  : bml::ExistingOutput::kRefuse;
    if (o->models.empty()) {
      // The config's own training, then the sweep (and report) stages.
      bml::eval::RunConfig c = bml::eval::load_run_config(o->run);
      std::string stages = "[";
      for (const auto& s : c.run.stages)
        if (s == "generate" || s == "pretrain" || s == "train") stages += s + ",";
      stages += "sweep";
      if (std::find(c.run.stages.begin(), c.run.stages.end(), "report") != c.run.stages.end()) stages += ",report";
      o->run.overrides.push_back("run.stages=" + stages + "]");
      const fs::path out = bml::eval::run_pipeline(o->run);
      std::printf("sweep finished: %s\n", (out / "sweep" / "results.json").c_str());
      return;
    }
    if (o->train_data.empty()) throw bml::InputError("--train-data: required with --model (the mean-pose reference)");
    // Only the sweep, on the given checkpoints.
    o->run.overrides.push_back("run.stages=[sweep]");
    const bml::eval::RunConfig c = bml::eval::load_run_config(o->run);
    bml::eval::SweepRun run;
    const fs::path out = o->run.out.empty() ? fs::path(c.run.out) : fs::path(o->run.out);
    bml::OutputDir dir(out, o->run.existing);
    run.out = out;
    run.training_data = o->train_data;
    run.threads = bml::cli::thread_count();
    for (const auto& m : o->models) run.models.push_back(parse_model(m));
    const bml::eval::SweepSummary s = bml::eval::run_sweep(c, run);
    dir.keep();
    std::printf("sweep finished: %zu cells, %zu rows in %s\n", s.cells, s.rows, s.results.c_str());
  });
}

BML_CLI_COMMAND("", 35, setup);

}  // namespace
