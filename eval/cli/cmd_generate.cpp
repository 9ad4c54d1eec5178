// `bmlicap generate`: the paired point-cloud / motion dataset generator.
#include <cstdio>

#include "bml/core/error.hpp"
#include "bml/core/log.hpp"
#include "bml/sim/generator.hpp"
#include "command.hpp"

namespace {

struct Options {
  std::string config, out, shard = "0/1";
  std::vector<std::string> overrides;
  int sequences = 0, workers = 1;
  bool resume = false, force = false;
};

void run(const Options& o) {
  bml::sim::GeneratorConfig config;
  std::vector<std::string> overrides = o.overrides;
  if (o.sequences > 0) overrides.push_back("dataset.sequences=" + std::to_string(o.sequences));
  bml::cfg::load(o.config, overrides, config);
  bml::sim::validate_generator_config(config);

  bml::sim::GenerateOptions g;
  g.out = o.out;
  g.resume = o.resume;
  g.force = o.force;
  g.workers = o.workers;
  const size_t slash = o.shard.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    g.shard_index = std::stoi(o.shard.substr(0, slash));
    g.shard_count = std::stoi(o.shard.substr(slash + 1));
  } catch (const std::exception&) {
    throw bml::InputError("--shard: expected i/N, got '" + o.shard + "'");
  }
  g.resolved_config_yaml = bml::cfg::to_yaml(bml::cfg::write(config));
  const auto s = bml::sim::generate(config, g);
  std::printf("generate: %d sequences written (%ld frames), %d already done; %s\n", s.generated, s.frames,
              s.skipped,
              s.complete ? ("dataset complete: " + (g.out / "manifest.json").string()).c_str()
                         : "other shards still to run (manifest.json is written by the last)");
}

void setup(CLI::App& app) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "generate",
      "Generate a paired point-cloud / motion dataset: per sequence, PCD scans and human crops, "
      "SMPL-convention "
      "motion.npz with occlusion and drop labels, and a checksummed sequence.json; manifest.json last. "
      "Sequence i is a pure function of (config, seed, i): --workers, --shard and --resume never change "
      "bytes");
  cmd->add_option("--config", o->config, "Generator config (YAML), e.g. configs/generate.yaml")->required();
  cmd->add_option("--out", o->out, "Output directory")->required();
  cmd->add_option("--set", o->overrides, "Override a config value: key.path=value (repeatable)");
  cmd->add_option("--sequences", o->sequences, "Number of sequences (overrides dataset.sequences)");
  cmd->add_option("--shard", o->shard, "Generate only sequences i with i % N == k, given as k/N")
      ->capture_default_str();
  cmd->add_option("--workers", o->workers, "Sequences generated in parallel")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  cmd->add_flag("--resume", o->resume, "Keep finished sequences in --out and redo unfinished ones");
  cmd->add_flag("--force", o->force, "Write into a non-empty directory holding another dataset");
  cmd->callback([o] { run(*o); });
}

BML_CLI_COMMAND("", 20, setup);

}  // namespace
