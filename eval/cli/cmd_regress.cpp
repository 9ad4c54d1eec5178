// `bmlicap regress SCENARIO...`: run regression scenarios and check them against their golden values.
#include <cstdio>
#include <filesystem>
#include <map>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "bml/eval/pipeline.hpp"
#include "bml/eval/regression.hpp"
#include "command.hpp"

namespace {

namespace fs = std::filesystem;
namespace rg = bml::eval::regression;

struct Options {
  std::vector<std::string> paths;
  std::string out = "out/regression";
  bool update = false, reuse = false;
};

// Scenario files from the arguments; a directory stands for every scenario in it.
std::vector<fs::path> scenarios(const std::vector<std::string>& paths) {
  std::vector<fs::path> out;
  for (const auto& p : paths) {
    if (fs::is_directory(p)) {
      const auto found = rg::find_scenarios(p);
      if (found.empty())
        throw bml::InputError(p + ": no scenario (*.yaml with a run section) in this directory");
      out.insert(out.end(), found.begin(), found.end());
    } else if (!fs::exists(p)) {
      throw bml::InputError(p + ": no such file");
    } else if (!rg::is_scenario(p)) {
      throw bml::InputError(p +
                            ": not a regression scenario: no run section (a scenario is a run config, as " +
                            "bmlicap run takes)");
    } else {
      out.emplace_back(p);
    }
  }
  return out;
}

void run(const Options& o) {
  const std::vector<fs::path> list = scenarios(o.paths);
  // Everything is checked before the first scenario runs.
  std::map<std::string, fs::path> by_name;
  for (const auto& s : list) {
    const std::string name = s.stem().string();
    if (!by_name.emplace(name, s).second)
      throw bml::InputError(s.string() + ": same name as " + by_name[name].string() +
                            " (each scenario runs into --out/<name>)");
    bml::eval::RunOptions ro;
    ro.config_file = s;
    bml::eval::load_run_config(ro);
    const fs::path golden = rg::golden_path(s);
    if (!o.update && !fs::exists(golden))
      throw bml::InputError(s.string() + ": no golden values (" + golden.string() +
                            "); create them with: bmlicap regress " + s.string() + " --update-golden");
    if (fs::exists(golden)) rg::read_golden(golden);
  }

  int failed = 0;
  for (const auto& s : list) {
    const std::string name = s.stem().string();
    const fs::path golden = rg::golden_path(s), dir = fs::path(o.out) / name;
    std::printf("regress %s: %s %s\n", name.c_str(), o.reuse ? "checking the run in" : "running into",
                dir.c_str());
    std::fflush(stdout);
    rg::run_scenario(s, dir, o.reuse);
    const rg::Golden measured = rg::measure(dir);
    const size_t values = measured.checksums.size() + measured.counts.size() + measured.metrics.size();
    if (o.update) {
      const rg::Golden old = fs::exists(golden) ? rg::read_golden(golden) : rg::Golden{};
      const rg::Golden now = rg::updated(old, measured);
      const auto changes = rg::diff(old, now);
      for (const auto& line : changes) std::printf("%s\n", line.c_str());
      if (changes.empty() && fs::exists(golden)) {
        std::printf("regress %s: golden unchanged (%s)\n", name.c_str(), golden.c_str());
      } else {
        bml::write_file_atomic(golden, rg::to_json(now, name));
        std::printf("regress %s: wrote %s (%zu values, %zu diff lines above)\n", name.c_str(), golden.c_str(),
                    values, changes.size());
      }
      continue;
    }
    const auto mismatches = rg::compare(rg::read_golden(golden), measured);
    for (const auto& line : mismatches) std::printf("%s\n", line.c_str());
    if (mismatches.empty()) {
      std::printf("regress %s: ok, %zu values match %s\n", name.c_str(), values, golden.c_str());
    } else {
      ++failed;
      std::printf("regress %s: FAILED, %zu of %zu values differ from %s\n", name.c_str(), mismatches.size(),
                  values, golden.c_str());
    }
    std::fflush(stdout);
  }
  if (failed)
    throw bml::RuntimeError(std::to_string(failed) + " of " + std::to_string(list.size()) +
                            " scenarios differ from their golden values; if the change is intended, rerun "
                            "with --update-golden and commit the diff");
}

void setup(CLI::App& app) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "regress",
      "Run regression scenarios (run configs, e.g. configs/regression/) into --out/<name> and compare each "
      "with SCENARIO.golden.json beside it: exact checksums of the config and the motion arrays, bounds for "
      "point counts and the trained model's metrics (docs/regression.md). Exit 0 when all match, 1 with one "
      "line per mismatch, 2 for a bad scenario or a missing golden file");
  cmd->add_option("scenarios", o->paths, "Scenario files (run configs), or directories of them")->required();
  cmd->add_option("--out", o->out,
                  "Directory of the runs, one folder per scenario (earlier runs are replaced)")
      ->capture_default_str();
  cmd->add_flag("--update-golden", o->update,
                "Rewrite SCENARIO.golden.json from this run (tolerances kept) and print the diff");
  cmd->add_flag("--reuse", o->reuse,
                "Check the runs already in --out instead of running again (their config must match)");
  cmd->callback([o] { run(*o); });
}

BML_CLI_COMMAND("", 95, setup);

}  // namespace
