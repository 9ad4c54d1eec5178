// `bmlicap inspect config [CONFIG]`: the resolved run config, or its schema.
#include <cstdio>

#include "bml/eval/pipeline.hpp"
#include "command.hpp"

namespace {

struct Options {
  bml::eval::RunOptions run;
  bool schema = false;
};

void setup(CLI::App& inspect) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = inspect.add_subcommand(
      "config",
      "Check a run config and print it fully resolved (includes, overrides, defaults); "
      "--schema prints every key with its type, default, constraint and meaning");
  cmd->add_option("config", o->run.config_file, "Run config (YAML)");
  cmd->add_option("--set", o->run.overrides, "Override a config value: key.path=value (repeatable)");
  cmd->add_flag("--schema", o->schema, "Print the schema of run configs instead");
  cmd->callback([o] {
    if (o->schema) {
      bml::eval::RunConfig defaults;
      std::fputs(bml::cfg::describe(defaults).c_str(), stdout);
      return;
    }
    if (o->run.config_file.empty()) throw bml::InputError("inspect config: a config file is required");
    bml::cfg::Node resolved;
    bml::eval::load_run_config(o->run, &resolved);
    std::fputs(bml::cfg::to_yaml(resolved).c_str(), stdout);
  });
}

BML_CLI_COMMAND("inspect", 0, setup);

}  // namespace
