// `bmlicap run CONFIG`: the main job, the stages listed in the config's run.stages.
#include <cstdio>
#include <filesystem>

#include "bml/eval/pipeline.hpp"
#include "command.hpp"

namespace {

struct Options {
  bml::eval::RunOptions run;
  bool resume = false, force = false, list = false;
};

void setup(CLI::App& app) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "run",
      "Run the main job: the stages listed in the config's run.stages, in order, into one output directory "
      "(resolved_config.yaml and manifest.json included). The config is checked completely before anything "
      "is written");
  cmd->add_option("config", o->run.config_file, "Run config (YAML), e.g. configs/quickstart.yaml");
  cmd->add_option("--set", o->run.overrides, "Override a config value: key.path=value (repeatable)");
  cmd->add_option("--out", o->run.out, "Output directory (default: run.out of the config)");
  cmd->add_flag("--resume", o->resume, "Continue in an existing output directory");
  cmd->add_flag("--force", o->force, "Write into a non-empty output directory");
  cmd->add_flag("--list-stages", o->list, "List the stages the pipeline knows and exit");
  cmd->callback([o] {
    if (o->list) {
      for (const auto& s : bml::eval::stages()) std::printf("%-24s %s\n", s.name, s.summary);
      return;
    }
    if (o->run.config_file.empty()) throw bml::InputError("run: a config file is required");
    o->run.existing = o->force    ? bml::ExistingOutput::kOverwrite
                      : o->resume ? bml::ExistingOutput::kResume
                                  : bml::ExistingOutput::kRefuse;
    const auto out = bml::eval::run_pipeline(o->run);
    std::printf("run finished: outputs in %s (manifest.json lists every file)\n", out.c_str());
    if (std::filesystem::exists(out / "report" / "index.html"))
      std::printf("report: %s\n", (out / "report" / "index.html").c_str());
  });
}

BML_CLI_COMMAND("", 10, setup);

}  // namespace
