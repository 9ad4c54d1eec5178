#pragma once
// Regression scenarios (`bmlicap regress`, docs/regression.md): a run config SCENARIO.yaml and its
// golden values in SCENARIO.golden.json beside it. The golden holds exact SHA-256 checksums of the
// CPU-independent outputs (the resolved config, the motion arrays of every generated sequence) and
// bounds for what may vary with the CPU or thread count (point counts, metrics of the trained model).
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace bml::eval::regression {

// A measured number and the band a later run must land in:
// |got - value| <= max(abs_tol, rel_tol * |value|).
struct Bound {
  double value = 0;
  double rel_tol = 0;
  double abs_tol = 0;

  double margin() const;
  bool accepts(double got) const;
  bool operator==(const Bound& o) const {
    return value == o.value && rel_tol == o.rel_tol && abs_tol == o.abs_tol;
  }
};

struct Golden {
  std::map<std::string, std::string> checksums;  // sha256 hex, compared exactly
  std::map<std::string, Bound> counts;           // point counts per sequence
  std::map<std::string, Bound> metrics;          // evaluation and training figures
};

// SCENARIO.yaml -> SCENARIO.golden.json.
std::filesystem::path golden_path(const std::filesystem::path& scenario);

// Whether a YAML file is a run config (a top-level `run` section), i.e. a scenario.
bool is_scenario(const std::filesystem::path& file);
// The scenarios among the *.yaml files of `dir`, sorted by name.
std::vector<std::filesystem::path> find_scenarios(const std::filesystem::path& dir);

// Runs `scenario` into `run_dir`, which must be absent, empty or an earlier run (then replaced).
// With `reuse`, checks instead that run_dir holds a complete, intact run of this very config.
void run_scenario(const std::filesystem::path& scenario, const std::filesystem::path& run_dir, bool reuse);

// The golden values of the finished run in `run_dir`, with the default tolerances.
Golden measure(const std::filesystem::path& run_dir);

// One line per value that does not match, "key: golden X, got Y", in key order.
std::vector<std::string> compare(const Golden& golden, const Golden& measured);

// What --update-golden writes: the measured values, with the tolerances of keys `old` already has.
Golden updated(const Golden& old, const Golden& measured);

// "- key: old" and "+ key: new" for every changed, removed or added value, in key order.
std::vector<std::string> diff(const Golden& old, const Golden& updated);

std::string to_json(const Golden& golden, const std::string& scenario_name);
// InputError naming the file if it is missing or malformed.
Golden read_golden(const std::filesystem::path& file);

}  // namespace bml::eval::regression
