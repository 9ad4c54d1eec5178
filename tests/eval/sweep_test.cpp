#include "bml/eval/sweep.hpp"

#include <gtest/gtest.h>

#include <bml/capture_torch/trainer.hpp>
#include <bml/core/files.hpp>
#include <signal.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "bml/core/config.hpp"
#include "bml/core/error.hpp"
#include "bml/testsupport/generated_dataset.hpp"
#include "bml/testsupport/process.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace bml::eval {
namespace {
namespace fs = std::filesystem;
using json = nlohmann::json;

// A small run: 3 training sequences, a tiny BMLiCap and a LiveHPS baseline trained one epoch,
// and a 2 x 2 sweep of one 20-frame sequence per cell.
struct SmallRun {
  RunConfig config;
  fs::path data, scratch;
  std::vector<SweepModel> models;
};

const SmallRun& small_run() {
  static const SmallRun run = [] {
    SmallRun r;
    r.config.generate = test::small_scenario(91, 3, 20, "os1-32");
    r.config.generate.sensor.columns = 512;
    r.config.generate.dataset.val_fraction = 0.34;
    r.data = test::generated_dataset(r.config.generate, "sweep_training");
    r.scratch = r.data.parent_path() / (r.data.filename().string() + "_runs");
    fs::remove_all(r.scratch);
    capture::TrainConfig& t = r.config.train;
    t.window = 16;
    t.stride = 4;
    t.points = 64;
    t.epochs = 1;
    t.batch = 2;
    r.config.sweep.occlusion_levels = {0.0, 0.4};
    r.config.sweep.drop_rates = {0.0, 0.5};
    r.config.sweep.sequences = 1;
    r.config.sweep.frames = 20;
    r.config.sweep.viewer = {"0.4/0.5"};
    r.config.sweep.viewer_points = 500;
    // The closed loop without ground-truth cropping, under passing occluders.
    r.config.sweep.crop = "segmented";
    r.config.sweep.occlusion_mode = "passing";
    for (const char* arch : {"bmlicap", "livehps"}) {
      capture::TrainConfig c = t;
      c.architecture = arch;
      capture_torch::TrainRun tr;
      tr.data = r.data;
      tr.out = r.scratch / arch;
      tr.quiet = true;
      capture_torch::train(c, tr);
      r.models.push_back({arch, tr.out / "best.pt"});
    }
    return r;
  }();
  return run;
}

const json& sweep_results() {
  static const json results = [] {
    const SmallRun& r = small_run();
    SweepRun run;
    run.out = r.scratch / "sweep";
    run.models = r.models;
    run.training_data = r.data;
    const SweepSummary s = run_sweep(r.config, run);
    EXPECT_EQ(s.cells, 4u);
    return json::parse(read_file(s.results));
  }();
  return results;
}

TEST(OcclusionSweep, ScoresEveryModelAndTheReferenceInEveryCell) {
  const json& j = sweep_results();
  ASSERT_EQ(j.at("rows").size(), 4u * 3u);
  EXPECT_EQ(j.at("models"), (json{"bmlicap", "livehps", "mean-pose"}));
  for (const auto& row : j.at("rows")) {
    EXPECT_EQ(row.at("frames").get<long>(), 20);
    const double mpjpe = row.at("metrics").at("mpjpe_mm").get<double>();
    EXPECT_GT(mpjpe, 1.0) << row.dump();
    EXPECT_LT(mpjpe, 2000.0) << row.dump();
    EXPECT_TRUE(row.at("metrics").contains("pck_0.5"));
    const json& scenario = row.at("scenario");
    EXPECT_EQ(scenario.at("occlusion_mode"), "passing");
    EXPECT_EQ(scenario.at("crop"), "segmented");
    // The segmenter loses the subject while the panel leaves only the head in view (about 0.9 occluded).
    EXPECT_GT(scenario.at("crop_precision").get<double>(), 0.9) << row.dump();
    EXPECT_GT(scenario.at("crop_recall").get<double>(), 0.3) << row.dump();
    // MPVPE for the models (their poses through the dataset's body), none for the joints-only reference.
    const json& mpvpe = row.at("metrics").at("mpvpe_mm");
    if (row.at("model") == "mean-pose") {
      EXPECT_TRUE(mpvpe.is_null()) << row.dump();
    } else {
      EXPECT_GT(mpvpe.get<double>(), 1.0) << row.dump();
      EXPECT_LT(mpvpe.get<double>(), 2000.0) << row.dump();
    }
  }
}

TEST(OcclusionSweep, TestScenariosReachTheirOcclusionAndDropLevels) {
  for (const auto& row : sweep_results().at("rows")) {
    const double level = row.at("occlusion_target"), rate = row.at("drop_rate");
    const double occ = row.at("occlusion_measured"), drop = row.at("drop_measured");
    // The controller's tolerance is 0.05 on the sequence mean; no clutter at level 0.
    if (level == 0.0) {
      EXPECT_LT(occ, 0.05) << row.dump();
    } else {
      EXPECT_NEAR(occ, level, 0.05) << row.dump();
    }
    // 20 independent drops at 0.5: outside [0.15, 0.85] has probability < 0.3 %.
    if (rate == 0.0) {
      EXPECT_EQ(drop, 0.0);
    } else {
      EXPECT_NEAR(drop, rate, 0.35) << row.dump();
    }
  }
}

TEST(OcclusionSweep, ViewerFileHoldsPointsAndEverySkeleton) {
  const json& j = sweep_results();
  ASSERT_EQ(j.at("viewer").size(), 1u);
  const fs::path file = small_run().scratch / "sweep" / j["viewer"][0].at("file").get<std::string>();
  const json v = json::parse(read_file(file));
  ASSERT_EQ(v.at("frames").size(), 20u);
  size_t human = 0, dropped = 0;
  for (const auto& f : v.at("frames")) {
    EXPECT_EQ(f.at("gt").size(), 72u);
    EXPECT_EQ(f.at("points").size(), 3 * f.at("labels").size());
    EXPECT_LE(f.at("labels").size(), 500u);
    EXPECT_EQ(f.at("pred").at("bmlicap").size(), 72u);
    EXPECT_EQ(f.at("pred").at("livehps").size(), 72u);
    dropped += f.at("dropped").get<bool>();
    for (const auto& l : f.at("labels")) human += l.get<int>() == 1;
  }
  EXPECT_GT(human, 50u);
  EXPECT_GT(dropped, 0u);
}

// `bmlicap sweep --model ...` as a child process, with the small run's config and models.
std::vector<std::string> sweep_command(const fs::path& out, bool resume) {
  const SmallRun& r = small_run();
  const fs::path config = r.scratch / "sweep_config.yaml";
  RunConfig c = r.config;
  if (!fs::exists(config)) write_file_atomic(config, cfg::to_yaml(cfg::write(c)));
  std::vector<std::string> args{BML_BMLICAP, "--threads", "2", "--log-level", "warn", "sweep", "--config",
                                config.string(), "--out", out.string(), "--train-data", r.data.string()};
  for (const auto& m : r.models) args.insert(args.end(), {"--model", m.name + "=" + m.checkpoint.string()});
  if (resume) args.push_back("--resume");
  return args;
}

TEST(OcclusionSweep, KilledSweepResumesToTheSameResults) {
  const SmallRun& r = small_run();
  const fs::path whole = r.scratch / "cli_whole", killed = r.scratch / "cli_killed";
  fs::remove_all(whole);
  fs::remove_all(killed);
  ASSERT_EQ(test::wait_exit(test::spawn(sweep_command(whole, false))), 0);
  // SIGKILL as soon as the first cell is scored.
  const pid_t child = test::spawn(sweep_command(killed, false));
  const fs::path first = killed / "cells" / (sweep_cell_name(0.0, 0.0) + ".json");
  for (int i = 0; i < 60000 && !fs::exists(first); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(child, SIGKILL);
  EXPECT_EQ(test::wait_exit(child), -1);
  ASSERT_TRUE(fs::exists(first));
  EXPECT_FALSE(fs::exists(killed / "results.json"));
  const auto scored = fs::last_write_time(first);
  ASSERT_EQ(test::wait_exit(test::spawn(sweep_command(killed, true))), 0);
  // The finished cell is kept, the rest is scored again, and the results are the same bytes.
  EXPECT_EQ(fs::last_write_time(first), scored);
  EXPECT_EQ(read_file(killed / "results.json"), read_file(whole / "results.json"));
  for (const auto& cell : {sweep_cell_name(0.4, 0.5), sweep_cell_name(0.0, 0.5)})
    EXPECT_EQ(read_file(killed / "cells" / (cell + ".json")), read_file(whole / "cells" / (cell + ".json")));
}

TEST(OcclusionSweep, ChangedModelInvalidatesTheFinishedCells) {
  const SmallRun& r = small_run();
  const fs::path out = r.scratch / "changed";
  fs::remove_all(out);
  SweepRun run;
  run.out = out;
  run.models = {r.models[0]};
  run.training_data = r.data;
  run_sweep(r.config, run);
  const json one = json::parse(read_file(out / "results.json"));
  // The other model's weights under the same name: no cell may be reused.
  run.models = {{r.models[0].name, r.models[1].checkpoint}};
  run_sweep(r.config, run);
  const json other = json::parse(read_file(out / "results.json"));
  ASSERT_EQ(one.at("rows").size(), other.at("rows").size());
  EXPECT_NE(one.at("rows")[0].at("metrics"), other.at("rows")[0].at("metrics"));
}

TEST(OcclusionSweep, TrainedModelsAreTheMainModelItsBaselinesAndAblations) {
  RunConfig c;
  c.baselines = {"lidarcap"};
  c.ablations = {"no_mma", "linear"};
  const auto models = trained_models(c, "run");
  ASSERT_EQ(models.size(), 4u);
  EXPECT_EQ(models[0].name, "bmlicap-tiny");
  EXPECT_EQ(models[1].checkpoint, fs::path("run") / "train_lidarcap" / "best.pt");
  EXPECT_EQ(models[2].name, "bmlicap-tiny-no_mma");
  EXPECT_EQ(models[3].checkpoint, fs::path("run") / "train_ablation_linear" / "best.pt");
}

TEST(OcclusionSweep, MissingCheckpointIsAnInputError) {
  const SmallRun& r = small_run();
  SweepRun run;
  run.out = r.scratch / "missing";
  run.models = {{"ghost", r.scratch / "nowhere.pt"}};
  run.training_data = r.data;
  EXPECT_THROW(run_sweep(r.config, run), InputError);
  EXPECT_FALSE(fs::exists(run.out / "results.json"));
}

}  // namespace
}  // namespace bml::eval
