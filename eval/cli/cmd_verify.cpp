// `bmlicap verify DIR`: re-hash every file listed in DIR/manifest.json.
#include <cstdio>

#include "bml/core/error.hpp"
#include "bml/core/manifest.hpp"
#include "command.hpp"

namespace {

struct Options {
  std::string dir;
};

void run(const Options& o) {
  const bml::VerifyResult r = bml::verify_manifest(o.dir);
  for (const auto& m : r.missing) std::printf("missing: %s\n", m.c_str());
  for (const auto& c : r.corrupt) std::printf("corrupt: %s\n", c.c_str());
  std::printf("%s: %zu files checked, %zu missing, %zu corrupt\n", o.dir.c_str(), r.checked, r.missing.size(),
              r.corrupt.size());
  if (!r.ok()) throw bml::RuntimeError(o.dir + ": verification failed");
}

void setup(CLI::App& app) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "verify",
      "Check every checksum in DIR/manifest.json; names each missing or corrupt file. "
      "Exit 0 when all match, 1 when any is missing or corrupt, 2 when the manifest is absent or malformed");
  cmd->add_option("dir", o->dir, "Output directory holding manifest.json")->required();
  cmd->callback([o] { run(*o); });
}

BML_CLI_COMMAND("", 90, setup);

}  // namespace
