// `bmlicap bench <suite>`: benchmark suites; every figure is printed and, with
// --json FILE, written as JSON with its reference and ratio.
#include "command.hpp"

namespace {

void setup(CLI::App& app) {
  CLI::App* bench = app.add_subcommand(
      "bench", "Run a benchmark suite; each comparison is measured against its reference in the same run");
  bench->require_subcommand(1);
}

BML_CLI_COMMAND("", 80, setup);

}  // namespace
