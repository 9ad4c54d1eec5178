// Regression scenarios: every run config in configs/regression matches its golden values, and
// `bmlicap regress` names each tampered value, prints the diff on --update-golden and refuses to
// check without a golden file. The comparison and diff logic is checked on its own first.
#include "bml/eval/regression.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "bml/testsupport/process.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace fs = std::filesystem;
namespace rg = bml::eval::regression;
using json = nlohmann::json;

namespace {

using Result = bml::test::CommandResult;

Result bmlicap(const std::string& args) {
  return bml::test::run_command(std::string(BML_BMLICAP) + " " + args);
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

size_t count_lines_starting(const std::string& text, const std::string& prefix) {
  size_t n = 0, at = 0;
  while (at < text.size()) {
    const size_t end = text.find('\n', at);
    if (text.compare(at, prefix.size(), prefix) == 0) ++n;
    if (end == std::string::npos) break;
    at = end + 1;
  }
  return n;
}

rg::Golden sample() {
  rg::Golden g;
  g.checksums["resolved_config"] = "aaaa";
  g.checksums["seq_000000.poses"] = "bbbb";
  g.counts["seq_000000.points"] = {1000, 0.02, 10};
  g.metrics["evaluate.frames"] = {24, 0, 0};
  g.metrics["evaluate.prediction.mpjpe_mm"] = {250.5, 0.05, 0};
  return g;
}

TEST(RegressionGolden, BoundAcceptsTheLargerOfRelativeAndAbsoluteTolerance) {
  const rg::Bound rel{100, 0.05, 1};
  EXPECT_TRUE(rel.accepts(104.9));
  EXPECT_TRUE(rel.accepts(95.1));
  EXPECT_FALSE(rel.accepts(105.1));
  EXPECT_FALSE(rel.accepts(std::nan("")));
  const rg::Bound near_zero{0.01, 0.05, 0.02};
  EXPECT_TRUE(near_zero.accepts(0.0));
  EXPECT_TRUE(near_zero.accepts(0.03));
  EXPECT_FALSE(near_zero.accepts(0.031));
  const rg::Bound exact{24, 0, 0};
  EXPECT_TRUE(exact.accepts(24));
  EXPECT_FALSE(exact.accepts(25));
}

TEST(RegressionGolden, CompareNamesEveryMismatchAndNothingElse) {
  const rg::Golden golden = sample();
  EXPECT_TRUE(rg::compare(golden, golden).empty());

  rg::Golden got = golden;
  got.checksums["seq_000000.poses"] = "cccc";
  got.counts["seq_000000.points"].value = 1015;             // inside 2 %
  got.metrics["evaluate.prediction.mpjpe_mm"].value = 300;  // outside 5 %
  got.metrics.erase("evaluate.frames");
  got.metrics["train.loss"] = {8.5, 0.05, 0};
  const auto lines = rg::compare(golden, got);
  ASSERT_EQ(lines.size(), 4u) << ::testing::PrintToString(lines);
  EXPECT_EQ(lines[0], "checksums.seq_000000.poses: golden bbbb, got cccc");
  EXPECT_EQ(lines[1], "metrics.evaluate.frames: golden 24 [24, 24], got nothing (not produced by this run)");
  EXPECT_EQ(lines[2], "metrics.evaluate.prediction.mpjpe_mm: golden 250.5 [237.975, 263.025], got 300");
  EXPECT_EQ(lines[3], "metrics.train.loss: not in the golden, got 8.5");
}

TEST(RegressionGolden, DiffListsChangedRemovedAndAddedValues) {
  const rg::Golden old = sample();
  EXPECT_TRUE(rg::diff(old, old).empty());
  rg::Golden now = old;
  now.checksums["seq_000000.poses"] = "cccc";
  now.metrics["evaluate.prediction.mpjpe_mm"].value = 251.25;
  now.counts.erase("seq_000000.points");
  now.metrics["train.loss"] = {8.5, 0.05, 0};
  const std::vector<std::string> expected = {
      "- checksums.seq_000000.poses: bbbb",
      "+ checksums.seq_000000.poses: cccc",
      "- counts.seq_000000.points: 1000",
      "- metrics.evaluate.prediction.mpjpe_mm: 250.5",
      "+ metrics.evaluate.prediction.mpjpe_mm: 251.25",
      "+ metrics.train.loss: 8.5",
  };
  EXPECT_EQ(rg::diff(old, now), expected);
}

TEST(RegressionGolden, UpdateKeepsTheTolerancesOfKnownKeys) {
  rg::Golden old = sample();
  old.metrics["evaluate.prediction.mpjpe_mm"].rel_tol = 0.2;
  rg::Golden measured = sample();
  measured.metrics["evaluate.prediction.mpjpe_mm"].value = 260;
  measured.metrics["train.loss"] = {8.5, 0.05, 0};
  const rg::Golden now = rg::updated(old, measured);
  EXPECT_EQ(now.metrics.at("evaluate.prediction.mpjpe_mm"), (rg::Bound{260, 0.2, 0}));
  EXPECT_EQ(now.metrics.at("train.loss"), (rg::Bound{8.5, 0.05, 0}));
}

TEST(RegressionGolden, JsonRoundTripsAndBadFilesAreInputErrors) {
  const auto dir = bml::test::scratch_dir();
  const rg::Golden g = sample();
  bml::write_file_atomic(dir / "s.golden.json", rg::to_json(g, "s"));
  const rg::Golden back = rg::read_golden(dir / "s.golden.json");
  EXPECT_TRUE(rg::diff(g, back).empty());
  EXPECT_EQ(back.checksums, g.checksums);

  EXPECT_EQ(rg::golden_path("configs/regression/walk.yaml"), fs::path("configs/regression/walk.golden.json"));
  EXPECT_THROW(rg::read_golden(dir / "absent.golden.json"), bml::InputError);
  bml::write_file_atomic(dir / "bad.golden.json", "{\"format\": \"other\"}");
  EXPECT_THROW(rg::read_golden(dir / "bad.golden.json"), bml::InputError);
  json j = json::parse(rg::to_json(g, "s"));
  j["metrics"]["evaluate.frames"]["rel_tol"] = -1;
  bml::write_file_atomic(dir / "neg.golden.json", j.dump());
  try {
    rg::read_golden(dir / "neg.golden.json");
    FAIL() << "negative tolerance accepted";
  } catch (const bml::InputError& e) {
    EXPECT_TRUE(has(e.what(), "metrics.evaluate.frames.rel_tol")) << e.what();
  }
}

// A scenario small enough to run in seconds: 2 sequences, one epoch of training.
const char* kTinyScenario = R"(run:
  name: tiny
  seed: 4244
  stages: [generate, train]
generate:
  dataset: {seed: 4244, sequences: 2, frames: 16, slices: 4}
  sensor: {model: os1-64, columns: 256}
  scene:
    clutter: {count: 2}
    subject: {actions: [walk], path: straight, min_distance_m: 4, max_distance_m: 6, motion_fps: 30}
  output: {frame_pcd: false}
train: {model: tiny, window: 8, stride: 8, points: 32, epochs: 1, batch: 4, warmup_steps: 0}
)";

fs::path write_tiny(const fs::path& dir, const std::string& extra = "") {
  std::ofstream(dir / "tiny.yaml") << kTinyScenario << extra;
  return dir / "tiny.yaml";
}

TEST(RegressCli, MissingGoldenIsAnInputErrorAndRunsNothing) {
  const auto dir = bml::test::scratch_dir();
  const fs::path scenario = write_tiny(dir);
  const Result r = bmlicap("regress " + scenario.string() + " --out " + (dir / "runs").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "tiny.yaml: no golden values")) << r.output;
  EXPECT_TRUE(has(r.output, "--update-golden")) << r.output;
  EXPECT_FALSE(fs::exists(dir / "runs"));
}

TEST(RegressCli, GenerateConfigIsNotAScenario) {
  const auto dir = bml::test::scratch_dir();
  std::ofstream(dir / "gen.yaml") << "dataset:\n  seed: 1\n";
  const Result r = bmlicap("regress " + (dir / "gen.yaml").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "gen.yaml: not a regression scenario")) << r.output;
}

TEST(RegressCli, UpdatePrintsTheDiffAndTamperedValuesFail) {
  const auto dir = bml::test::scratch_dir();
  const fs::path scenario = write_tiny(dir), golden = dir / "tiny.golden.json";
  const std::string base = "--threads 1 regress " + scenario.string() + " --out " + (dir / "runs").string();

  // First update: every value is new.
  Result r = bmlicap(base + " --update-golden");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(has(r.output, "+ checksums.resolved_config: ")) << r.output;
  EXPECT_TRUE(has(r.output, "+ checksums.seq_000000.poses: ")) << r.output;
  EXPECT_TRUE(has(r.output, "+ counts.seq_000001.human_points: ")) << r.output;
  EXPECT_TRUE(has(r.output, "+ metrics.train.loss: ")) << r.output;
  EXPECT_EQ(count_lines_starting(r.output, "- "), 0u) << r.output;
  const std::string written = bml::read_file(golden);
  // Atomic write: nothing but the scenario, its golden and the runs.
  size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 3u);

  r = bmlicap(base + " --reuse");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(has(r.output, "regress tiny: ok")) << r.output;

  // A changed checksum fails, naming the key with both values.
  json j = json::parse(written);
  const std::string poses = j["checksums"]["seq_000000.poses"];
  j["checksums"]["seq_000000.poses"] = std::string(64, '0');
  bml::write_file_atomic(golden, j.dump(2));
  r = bmlicap(base + " --reuse");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(has(r.output, "checksums.seq_000000.poses: golden " + std::string(64, '0') + ", got " + poses))
      << r.output;
  EXPECT_TRUE(has(r.output, "regress tiny: FAILED, 1 of ")) << r.output;

  // A metric outside its bounds fails, naming the key.
  j = json::parse(written);
  const double loss = j["metrics"]["train.loss"]["value"];
  j["metrics"]["train.loss"]["value"] = 3 * loss;
  j["metrics"]["train.loss"]["rel_tol"] = 0.25;
  bml::write_file_atomic(golden, j.dump(2));
  r = bmlicap(base + " --reuse");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(has(r.output, "metrics.train.loss: golden ")) << r.output;
  EXPECT_TRUE(has(r.output, "regress tiny: FAILED, 1 of ")) << r.output;

  // Updating prints exactly the changed value and keeps its hand-set tolerance.
  r = bmlicap(base + " --reuse --update-golden");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(count_lines_starting(r.output, "- "), 1u) << r.output;
  EXPECT_EQ(count_lines_starting(r.output, "+ "), 1u) << r.output;
  EXPECT_TRUE(has(r.output, "- metrics.train.loss: " + json(3 * loss).dump() + "\n")) << r.output;
  EXPECT_TRUE(has(r.output, "+ metrics.train.loss: " + json(loss).dump() + "\n")) << r.output;
  const json now = json::parse(bml::read_file(golden));
  EXPECT_EQ(now["metrics"]["train.loss"]["value"].get<double>(), loss);
  EXPECT_EQ(now["metrics"]["train.loss"]["rel_tol"].get<double>(), 0.25);
  r = bmlicap(base + " --reuse");
  EXPECT_EQ(r.code, 0) << r.output;
  r = bmlicap(base + " --reuse --update-golden");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(has(r.output, "golden unchanged")) << r.output;

  // --reuse refuses a run of another config.
  write_tiny(dir, "representation_study: {window: 16}\n");
  r = bmlicap(base + " --reuse");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "made from another config")) << r.output;
}

// The committed scenarios: every *.yaml in configs/regression with a run section.
std::vector<std::string> committed_scenarios() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(BML_REGRESSION_DIR)) {
    if (e.path().extension() != ".yaml") continue;
    bool scenario = true;  // a file that does not parse is kept, so that its test fails
    try {
      scenario = rg::is_scenario(e.path());
    } catch (const std::exception&) {
    }
    if (scenario) out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

class Scenario : public ::testing::TestWithParam<std::string> {};

TEST_P(Scenario, MatchesGolden) {
  const fs::path scenario = GetParam();
  const auto dir = bml::test::scratch_dir();
  const Result r = bmlicap("--threads 1 regress " + scenario.string() + " --out " + dir.string());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(has(r.output, "regress " + scenario.stem().string() + ": ok")) << r.output;
}

INSTANTIATE_TEST_SUITE_P(Committed, Scenario, ::testing::ValuesIn(committed_scenarios()),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                           std::string name = fs::path(p.param).stem().string();
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

}  // namespace
