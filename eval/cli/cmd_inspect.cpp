// `bmlicap inspect <what>`: look at configs, sensors, bodies and motions.
#include "command.hpp"

namespace {

void setup(CLI::App& app) {
  CLI::App* inspect =
      app.add_subcommand("inspect", "Render or print what the tool would use, for a person to check");
  inspect->require_subcommand(1);
}

BML_CLI_COMMAND("", 85, setup);

}  // namespace
