#include "bml/eval/regression.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bml/core/config.hpp>
#include <bml/core/error.hpp>
#include <bml/core/files.hpp>
#include <bml/core/hash.hpp>
#include <bml/core/manifest.hpp>
#include <bml/core/npy.hpp>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "bml/eval/pipeline.hpp"

namespace bml::eval::regression {
namespace fs = std::filesystem;
using json = nlohmann::json;
using ordered_json = nlohmann::ordered_json;

namespace {

constexpr const char* kFormat = "bmlicap-regression-golden";

// Members of motion.npz computed by the body and motion code alone, never from ray hits.
constexpr const char* kMotionArrays[] = {
    "poses",           "trans",  "betas", "joints", "joints_world", "timestamps", "world_from_sensor",
    "world_from_body", "dropped"};

// Ray-cast counts: Embree's ISA dispatch may move a point in rare edge cases.
constexpr Bound kCountBound{0, 0.02, 10};
// Figures of the trained model: float reductions vary with the thread count and CPU.
constexpr double kModelRelTol = 0.05;
// PCK is a fraction: a few frames more or less inside the threshold.
constexpr double kPckAbsTol = 0.02;
// The mean-pose baseline comes from the ground truth only.
constexpr double kGroundTruthRelTol = 1e-9;

std::vector<std::string> about() {
  return {
      "Golden values of a bmlicap regression scenario (docs/regression.md), checked by `bmlicap regress` "
      "and rewritten by `bmlicap regress --update-golden`.",
      "checksums: SHA-256 compared exactly: the resolved config, and per sequence the raw bytes of the "
      "motion.npz arrays made by the body and motion code. Point clouds and ray-derived labels (occlusion, "
      "visibility) are not checksummed: Embree dispatches on the CPU at run time.",
      fmt::format(
          "counts and metrics: a value passes when |got - value| <= max(abs_tol, rel_tol * |value|). "
          "Defaults: point counts {:g} % (at least {:g} points); figures of the trained model {:g} % "
          "(PCK also {:g} absolute); the mean-pose baseline, computed from the ground truth only, {:g}; "
          "frame counts exact.",
          100 * kCountBound.rel_tol, kCountBound.abs_tol, 100 * kModelRelTol, kPckAbsTol, kGroundTruthRelTol),
      "--update-golden keeps the tolerances of keys already here, so hand-tuned tolerances survive updates.",
  };
}

// Readable: integers as such, anything else with 6 significant digits.
std::string readable(double v) {
  if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 1e15) return fmt::format("{:.0f}", v);
  return fmt::format("{:.6g}", v);
}

// Exact: the shortest text that reads back as the same double.
std::string exact(double v) {
  if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 1e15) return fmt::format("{:.0f}", v);
  return json(v).dump();
}

Bound model_bound(const std::string& key, double value) {
  if (key == "evaluate.frames") return {value, 0, 0};
  if (key.find("baseline_mean_pose") != std::string::npos) return {value, kGroundTruthRelTol, 0};
  if (key.find("pck@") != std::string::npos) return {value, kModelRelTol, kPckAbsTol};
  return {value, kModelRelTol, 0};
}

double sum_of(const npy::Archive& a, const std::string& name, const std::string& origin) {
  double s = 0;
  for (const int64_t v : npy::require(a, name, origin).as_int64()) s += static_cast<double>(v);
  return s;
}

// The last epoch's loss and validation errors from a training directory's metrics.jsonl.
void add_training(const fs::path& dir, const std::string& name, Golden& g) {
  const fs::path file = dir / "metrics.jsonl";
  if (!fs::exists(file)) return;
  std::istringstream lines(read_file(file));
  std::string line, last;
  while (std::getline(lines, line))
    if (!line.empty()) last = line;
  if (last.empty()) return;
  try {
    const json j = json::parse(last);
    for (const char* figure : {"loss", "val_mpjpe_mm", "val_pa_mpjpe_mm"})
      if (j.contains(figure) && j.at(figure).is_number())
        g.metrics[name + "." + figure] = model_bound(name + "." + figure, j.at(figure).get<double>());
  } catch (const json::exception& e) {
    throw InputError(file.string() + ": last line: " + e.what());
  }
}

void add_evaluation(const fs::path& file, Golden& g) {
  if (!fs::exists(file)) return;
  try {
    const json j = json::parse(read_file(file));
    const auto add = [&](const std::string& key, double v) { g.metrics[key] = model_bound(key, v); };
    add("evaluate.frames", j.at("frames").get<double>());
    for (const char* part : {"prediction", "baseline_mean_pose"}) {
      const json& m = j.at(part);
      for (const char* name : {"mpjpe_mm", "pa_mpjpe_mm", "accel_mm_frame2"})
        add(fmt::format("evaluate.{}.{}", part, name), m.at(name).get<double>());
      for (const auto& [name, v] : m.items())
        if (name.rfind("pck@", 0) == 0) add(fmt::format("evaluate.{}.{}", part, name), v.get<double>());
    }
    for (const auto& [seq, v] : j.at("per_sequence_mpjpe_mm").items())
      add(fmt::format("evaluate.{}.mpjpe_mm", seq), v.get<double>());
  } catch (const json::exception& e) {
    throw InputError(file.string() + ": " + e.what());
  }
}

Bound read_bound(const json& j, const std::string& where) {
  if (!j.is_object() || !j.contains("value") || !j.at("value").is_number())
    throw InputError(where + ": expected {\"value\": number, \"rel_tol\": number, \"abs_tol\": number}");
  Bound b{j.at("value").get<double>(), 0, 0};
  for (auto [name, field] : {std::pair{"rel_tol", &b.rel_tol}, std::pair{"abs_tol", &b.abs_tol}}) {
    if (!j.contains(name)) continue;
    if (!j.at(name).is_number() || j.at(name).get<double>() < 0)
      throw InputError(where + "." + name + ": expected a number >= 0");
    *field = j.at(name).get<double>();
  }
  return b;
}

// Integral values (counts, frames) are written as integers.
ordered_json number_json(double v) {
  if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 1e15) return static_cast<int64_t>(v);
  return v;
}

ordered_json bound_json(const Bound& b) {
  return ordered_json{{"value", number_json(b.value)},
                      {"rel_tol", number_json(b.rel_tol)},
                      {"abs_tol", number_json(b.abs_tol)}};
}

std::string bound_text(const Bound& b) {
  return fmt::format("{} [{}, {}]", readable(b.value), readable(b.value - b.margin()),
                     readable(b.value + b.margin()));
}

template <class V, class Same, class Text>
void compare_section(const std::string& section, const std::map<std::string, V>& golden,
                     const std::map<std::string, V>& measured, Same same, Text text,
                     std::vector<std::string>& out) {
  std::set<std::string> keys;
  for (const auto& kv : golden) keys.insert(kv.first);
  for (const auto& kv : measured) keys.insert(kv.first);
  for (const auto& key : keys) {
    const auto g = golden.find(key), m = measured.find(key);
    const std::string name = section + "." + key;
    if (m == measured.end())
      out.push_back(name + ": golden " + text(g->second, true) + ", got nothing (not produced by this run)");
    else if (g == golden.end())
      out.push_back(name + ": not in the golden, got " + text(m->second, false));
    else if (!same(g->second, m->second))
      out.push_back(name + ": golden " + text(g->second, true) + ", got " + text(m->second, false));
  }
}

template <class V, class Text>
void diff_section(const std::string& section, const std::map<std::string, V>& old,
                  const std::map<std::string, V>& now, Text text, std::vector<std::string>& out) {
  std::set<std::string> keys;
  for (const auto& kv : old) keys.insert(kv.first);
  for (const auto& kv : now) keys.insert(kv.first);
  for (const auto& key : keys) {
    const auto o = old.find(key), n = now.find(key);
    if (o != old.end() && n != now.end() && o->second == n->second) continue;
    if (o != old.end()) out.push_back("- " + section + "." + key + ": " + text(o->second));
    if (n != now.end()) out.push_back("+ " + section + "." + key + ": " + text(n->second));
  }
}

}  // namespace

double Bound::margin() const {
  return std::max(abs_tol, rel_tol * std::abs(value));
}

bool Bound::accepts(double got) const {
  return std::isfinite(got) && std::abs(got - value) <= margin();
}

fs::path golden_path(const fs::path& scenario) {
  fs::path p = scenario;
  return p.replace_extension(".golden.json");
}

bool is_scenario(const fs::path& file) {
  const cfg::Node root = cfg::load_file(file);
  return root.kind == cfg::Node::Kind::Map && root.find("run") != nullptr;
}

std::vector<fs::path> find_scenarios(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".yaml" && is_scenario(e.path()))
      out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

void run_scenario(const fs::path& scenario, const fs::path& run_dir, bool reuse) {
  RunOptions o;
  o.config_file = scenario;
  o.out = run_dir.string();
  cfg::Node resolved;
  load_run_config(o, &resolved);
  if (reuse) {
    if (!fs::exists(run_dir / "manifest.json"))
      throw InputError(run_dir.string() + ": --reuse: no finished run here (no manifest.json)");
    const VerifyResult v = verify_manifest(run_dir);
    if (!v.ok())
      throw InputError(fmt::format("{}: --reuse: the run is damaged ({} files missing, {} corrupt)",
                                   run_dir.string(), v.missing.size(), v.corrupt.size()));
    if (read_file(run_dir / "resolved_config.yaml") != cfg::to_yaml(resolved))
      throw InputError(run_dir.string() + ": --reuse: the run was made from another config than " +
                       scenario.string() + " (resolved_config.yaml differs); run without --reuse");
    return;
  }
  // Only an earlier run is replaced: never a directory that holds something else.
  if (fs::exists(run_dir) && !fs::is_empty(run_dir)) {
    const fs::path earlier = run_dir / "resolved_config.yaml";
    if (!fs::exists(earlier) || !is_scenario(earlier))
      throw InputError(run_dir.string() + ": not empty and not an earlier run; refusing to replace it");
    fs::remove_all(run_dir);
  }
  run_pipeline(o);
}

Golden measure(const fs::path& run_dir) {
  Golden g;
  g.checksums["resolved_config"] = sha256_file(run_dir / "resolved_config.yaml");
  const fs::path data = run_dir / "dataset";
  if (fs::is_directory(data)) {
    std::vector<fs::path> sequences;
    for (const auto& e : fs::directory_iterator(data))
      if (e.is_directory() && e.path().filename().string().rfind("seq_", 0) == 0)
        sequences.push_back(e.path());
    std::sort(sequences.begin(), sequences.end());
    for (const auto& dir : sequences) {
      const std::string seq = dir.filename().string();
      const fs::path file = dir / "motion.npz";
      const npy::Archive a = npy::load_npz(file);
      for (const char* name : kMotionArrays) {
        const npy::Array& array = npy::require(a, name, file.string());
        g.checksums[seq + "." + name] = sha256_hex(
            std::string_view(reinterpret_cast<const char*>(array.bytes.data()), array.bytes.size()));
      }
      for (const char* name : {"points", "human_points"}) {
        Bound b = kCountBound;
        b.value = sum_of(a, name, file.string());
        g.counts[seq + "." + name] = b;
      }
    }
  }
  std::vector<fs::path> trainings;
  for (const auto& e : fs::directory_iterator(run_dir)) {
    const std::string name = e.path().filename().string();
    if (e.is_directory() && (name == "pretrain" || name == "train" || name.rfind("train_", 0) == 0))
      trainings.push_back(e.path());
  }
  for (const auto& dir : trainings) add_training(dir, dir.filename().string(), g);
  add_evaluation(run_dir / "evaluation.json", g);
  return g;
}

std::vector<std::string> compare(const Golden& golden, const Golden& measured) {
  std::vector<std::string> out;
  const auto same_text = [](const std::string& a, const std::string& b) { return a == b; };
  const auto hex = [](const std::string& h, bool) { return h; };
  const auto within = [](const Bound& g, const Bound& m) { return g.accepts(m.value); };
  const auto number = [](const Bound& b, bool is_golden) {
    return is_golden ? bound_text(b) : readable(b.value);
  };
  compare_section("checksums", golden.checksums, measured.checksums, same_text, hex, out);
  compare_section("counts", golden.counts, measured.counts, within, number, out);
  compare_section("metrics", golden.metrics, measured.metrics, within, number, out);
  return out;
}

Golden updated(const Golden& old, const Golden& measured) {
  Golden g = measured;
  for (auto [now, before] : {std::pair{&g.counts, &old.counts}, std::pair{&g.metrics, &old.metrics}}) {
    for (auto& [key, bound] : *now) {
      const auto o = before->find(key);
      if (o == before->end()) continue;
      bound.rel_tol = o->second.rel_tol;
      bound.abs_tol = o->second.abs_tol;
    }
  }
  return g;
}

std::vector<std::string> diff(const Golden& old, const Golden& now) {
  std::vector<std::string> out;
  const auto value = [](const Bound& b) { return exact(b.value); };
  diff_section(
      "checksums", old.checksums, now.checksums, [](const std::string& h) { return h; }, out);
  diff_section("counts", old.counts, now.counts, value, out);
  diff_section("metrics", old.metrics, now.metrics, value, out);
  return out;
}

std::string to_json(const Golden& golden, const std::string& scenario_name) {
  ordered_json j;
  j["format"] = kFormat;
  j["format_version"] = 1;
  j["scenario"] = scenario_name;
  j["about"] = about();
  j["checksums"] = golden.checksums;
  j["counts"] = ordered_json::object();
  for (const auto& [k, b] : golden.counts) j["counts"][k] = bound_json(b);
  j["metrics"] = ordered_json::object();
  for (const auto& [k, b] : golden.metrics) j["metrics"][k] = bound_json(b);
  return j.dump(2) + "\n";
}

Golden read_golden(const fs::path& file) {
  const std::string origin = file.string();
  json j;
  try {
    j = json::parse(read_file(file));
  } catch (const json::parse_error& e) {
    throw InputError(origin + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object() || j.value("format", "") != kFormat || j.value("format_version", 0) != 1)
    throw InputError(origin + ": not a golden file (expected format " + kFormat + ", format_version 1)");
  Golden g;
  for (const char* section : {"checksums", "counts", "metrics"})
    if (!j.contains(section) || !j.at(section).is_object())
      throw InputError(origin + ": " + section + ": expected an object");
  for (const auto& [k, v] : j.at("checksums").items()) {
    if (!v.is_string()) throw InputError(origin + ": checksums." + k + ": expected a sha256 hex string");
    g.checksums[k] = v.get<std::string>();
  }
  for (const auto& [k, v] : j.at("counts").items()) g.counts[k] = read_bound(v, origin + ": counts." + k);
  for (const auto& [k, v] : j.at("metrics").items()) g.metrics[k] = read_bound(v, origin + ": metrics." + k);
  return g;
}

}  // namespace bml::eval::regression
