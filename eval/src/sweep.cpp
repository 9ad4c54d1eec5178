#include "bml/eval/sweep.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <bml/capture_torch/trainer.hpp>
#include <bml/core/error.hpp>
#include <bml/core/files.hpp>
#include <bml/core/hash.hpp>
#include <bml/core/limits.hpp>
#include <bml/core/npy.hpp>
#include <bml/core/progress.hpp>
#include <bml/dataset/pcd_io.hpp>
#include <bml/sim/generator.hpp>
#include <cmath>
#include <nlohmann/json.hpp>

#include "bml/eval/evaluate.hpp"

namespace bml::eval {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

struct Cell {
  double level = 0, rate = 0;
  std::string name;
};

std::vector<Cell> cells_of(const SweepSpec& s) {
  std::vector<Cell> cells;
  for (double level : s.occlusion_levels)
    for (double rate : s.drop_rates) cells.push_back({level, rate, sweep_cell_name(level, rate)});
  return cells;
}

// The test scenario of one cell: the training scene with the controlled wall at the level,
// single-frame drops at the rate, its own seed.
sim::GeneratorConfig cell_config(const RunConfig& c, const Cell& cell, size_t index) {
  sim::GeneratorConfig g = c.generate;
  const uint64_t base = c.sweep.seed ? c.sweep.seed : c.generate.dataset.seed + 1000003ULL;
  g.dataset.seed = base + 7919ULL * index;
  g.dataset.sequences = c.sweep.sequences;
  g.dataset.frames = c.sweep.frames;
  g.dataset.val_fraction = 1.0;
  g.scene.clutter.count = c.sweep.clutter;
  g.scene.occlusion.target = cell.level;
  g.scene.frame_drops.probability = cell.rate;
  g.scene.frame_drops.mean_burst = 1.0;
  if (!c.sweep.occlusion_mode.empty()) g.scene.occlusion.mode = c.sweep.occlusion_mode;
  if (!c.sweep.crop.empty()) g.crop.method = c.sweep.crop;
  g.output.kitti_bin = false;
  g.output.range_exr = false;
  g.output.frame_pcd = true;
  g.output.human_pcd = true;
  return g;
}

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

json metrics_row(const MetricReport& m, const MetricOptions& o) {
  json j{{"mpjpe_mm", m.mpjpe_mm},
         {"pa_mpjpe_mm", m.pa_mpjpe_mm},
         {"accel_mm_frame2", m.accel_mm_frame2},
         {"accel_m_s2", m.accel_m_s2},
         {"jitter", m.jitter},
         {"mpvpe_mm", m.mpvpe_mm >= 0 ? json(m.mpvpe_mm) : json()}};
  for (size_t k = 0; k < o.pck_thresholds.size() && k < m.pck.size(); ++k)
    j[fmt::format("pck_{:g}", o.pck_thresholds[k])] = m.pck[k];
  return j;
}

json metric_labels(const MetricOptions& o) {
  json j{{"mpjpe_mm", "MPJPE (mm)"},
         {"pa_mpjpe_mm", "PA-MPJPE (mm)"},
         {"accel_mm_frame2", "accel error (mm/frame^2)"},
         {"accel_m_s2", "accel error (m/s^2)"},
         {"jitter", "jitter (m/s^3)"},
         {"mpvpe_mm", "MPVPE (mm)"}};
  for (double t : o.pck_thresholds) j[fmt::format("pck_{:g}", t)] = fmt::format("PCK@{:g}", t);
  return j;
}

std::vector<double> flat(const npy::Archive& a, const std::string& key, const fs::path& file) {
  return npy::require(a, key, file.string()).as_double(npy::Finite::kAllow);
}

// Every model's joints and the sequence's points (near the subject, at most `limit` per frame).
json viewer_file(const fs::path& data, const std::string& sequence, const std::vector<SweepModel>& models,
                 const fs::path& pred_root, const std::string& cell, int limit, double fps) {
  const fs::path dir = data / sequence;
  const npy::Archive motion = npy::load_npz(dir / "motion.npz");
  const std::vector<double> gt = flat(motion, "joints", dir / "motion.npz");
  const std::vector<double> dropped = flat(motion, "dropped", dir / "motion.npz");
  const size_t frames = gt.size() / 72;
  std::vector<std::vector<double>> pred;
  json names = json::array();
  for (const auto& m : models) {
    const fs::path f = pred_root / m.name / cell / (sequence + ".npz");
    pred.push_back(flat(npy::load_npz(f), "joints", f));
    names.push_back(m.name);
  }
  json out{{"fps", fps},
           {"parents", {-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21}},
           {"label_names",
            {{"0", "none"}, {"1", "human"}, {"2", "ground"}, {"3", "static occluder"},
             {"4", "dynamic occluder"}, {"5", "wall"}, {"6", "pedestrian"}}},
           {"models", names},
           {"frames", json::array()}};
  for (size_t f = 0; f < frames; ++f) {
    const double* pelvis = &gt[72 * f];
    json points = json::array(), labels = json::array();
    const fs::path pcd = dir / "frames" / fmt::format("{:06d}.pcd", f);
    if (fs::exists(pcd)) {
      const dataset::PointCloud cloud = dataset::read_pcd(pcd);
      // Every human point (up to the limit), then an even subsample of the rest within 3 m.
      const auto human = [&](size_t i) { return cloud.label[i] == static_cast<uint8_t>(dataset::Label::kHuman); };
      std::vector<size_t> keep, rest;
      for (size_t i = 0; i < cloud.size(); ++i) {
        const double dx = cloud.x[i] - pelvis[0], dy = cloud.y[i] - pelvis[1];
        if (human(i)) {
          if (keep.size() < static_cast<size_t>(limit)) keep.push_back(i);
        } else if (dx * dx + dy * dy < 9.0) {
          rest.push_back(i);
        }
      }
      const size_t room = static_cast<size_t>(limit) - keep.size();
      if (room > 0 && !rest.empty()) {
        const size_t stride = (rest.size() + room - 1) / room;
        for (size_t k = 0; k < rest.size(); k += stride) keep.push_back(rest[k]);
      }
      for (size_t i : keep) {
        for (float v : {cloud.x[i], cloud.y[i], cloud.z[i]}) points.push_back(std::round(v * 1000.0) / 1000.0);
        labels.push_back(cloud.label[i]);
      }
    }
    json frame{{"t", static_cast<double>(f) / fps},
               {"dropped", f < dropped.size() && dropped[f] != 0},
               {"points", points},
               {"labels", labels},
               {"gt", std::vector<double>(gt.begin() + 72 * f, gt.begin() + 72 * (f + 1))},
               {"pred", json::object()}};
    for (size_t m = 0; m < models.size(); ++m)
      if (pred[m].size() >= 72 * (f + 1))
        frame["pred"][models[m].name] = std::vector<double>(pred[m].begin() + 72 * f, pred[m].begin() + 72 * (f + 1));
    out["frames"].push_back(frame);
  }
  return out;
}

}  // namespace

std::string sweep_cell_name(double level, double rate) {
  return fmt::format("occ{:.2f}_drop{:.2f}", level, rate);
}

std::vector<SweepModel> trained_models(const RunConfig& config, const fs::path& run_out) {
  std::vector<SweepModel> models{{"bmlicap-" + config.train.model, run_out / "train" / "best.pt"}};
  for (const auto& b : config.baselines) models.push_back({b, run_out / ("train_" + b) / "best.pt"});
  for (const auto& a : config.ablations)
    models.push_back({"bmlicap-" + config.train.model + "-" + a, run_out / ("train_ablation_" + a) / "best.pt"});
  return models;
}

SweepSummary run_sweep(const RunConfig& c, const SweepRun& run) {
  if (run.models.empty()) throw InputError("sweep: no models to run");
  for (const auto& m : run.models)
    if (!fs::exists(m.checkpoint))
      throw InputError(m.checkpoint.string() + ": no checkpoint for model '" + m.name + "'");
  const std::vector<Cell> cells = cells_of(c.sweep);
  MetricOptions metrics = c.evaluate.metrics;
  if (c.generate.sensor.rate_hz > 0) metrics.fps = c.generate.sensor.rate_hz;
  json results{{"format", 1},
               {"models", json::array()},
               {"occlusion_levels", c.sweep.occlusion_levels},
               {"drop_rates", c.sweep.drop_rates},
               {"metrics", metric_labels(metrics)},
               {"rows", json::array()},
               {"viewer", json::array()}};
  for (const auto& m : run.models) results["models"].push_back(m.name);
  results["models"].push_back("mean-pose");
  // What a cell's rows depend on besides its own scenario: the models' weights, the reference's
  // training set, the metrics and the viewer selection.
  json inputs{{"metrics", cfg::to_yaml(cfg::write(metrics))},
              {"viewer", c.sweep.viewer},
              {"viewer_points", c.sweep.viewer_points},
              {"models", json::array()}};
  for (const auto& m : run.models) inputs["models"].push_back({m.name, sha256_file(m.checkpoint)});
  const fs::path training_manifest = run.training_data / "manifest.json";
  inputs["training_data"] = fs::exists(training_manifest) ? sha256_file(training_manifest) : run.training_data.string();
  Progress progress("sweep", cells.size(), "cells");
  for (size_t k = 0; k < cells.size(); ++k) {
    const Cell& cell = cells[k];
    progress.status(cell.name);
    check_memory(run.out.string() + ": sweep cell " + cell.name);
    sim::GeneratorConfig g = cell_config(c, cell, k);
    sim::GenerateOptions go;
    go.out = run.out / "data" / cell.name;
    go.resume = true;
    go.resolved_config_yaml = cfg::to_yaml(cfg::write(g));
    // A cell finished by an earlier (killed) run of the same inputs is taken as it is.
    const fs::path cell_file = run.out / "cells" / (cell.name + ".json");
    const std::string key = sha256_hex(go.resolved_config_yaml + inputs.dump());
    if (fs::exists(cell_file)) {
      const json done = json::parse(read_file(cell_file), nullptr, false);
      if (!done.is_discarded() && done.value("key", "") == key) {
        for (const auto& r : done["rows"]) results["rows"].push_back(r);
        for (const auto& v : done["viewer"]) results["viewer"].push_back(v);
        progress.advance();
        continue;
      }
    }
    json rows = json::array(), viewer = json::array();
    // The test set of the cell (kept across resumes), then every model on it.
    sim::generate(g, go);
    std::vector<double> occlusion, dropped, precision, recall;
    for (int q = 0; q < c.sweep.sequences; ++q) {
      const fs::path f = go.out / sim::sequence_name(static_cast<uint64_t>(q)) / "motion.npz";
      const npy::Archive a = npy::load_npz(f);
      for (double v : flat(a, "occlusion", f)) occlusion.push_back(v);
      for (double v : flat(a, "dropped", f)) dropped.push_back(v);
      // A segmented crop's scores, over the frames where they are defined.
      if (a.count("crop_precision"))
        for (double v : flat(a, "crop_precision", f))
          if (std::isfinite(v)) precision.push_back(v);
      if (a.count("crop_recall"))
        for (double v : flat(a, "crop_recall", f))
          if (std::isfinite(v)) recall.push_back(v);
    }
    json scenario{{"occlusion_mode", g.scene.occlusion.mode}, {"crop", g.crop.method}};
    if (g.crop.method == "segmented")
      scenario.update({{"crop_precision", mean_of(precision)}, {"crop_recall", mean_of(recall)}});
    // One row per model, then the mean-pose reference (the same for every model's evaluation).
    const auto row = [&](const std::string& model, const MetricReport& m, long frames) {
      rows.push_back({{"model", model},
                      {"occlusion_target", cell.level},
                      {"occlusion_measured", mean_of(occlusion)},
                      {"drop_rate", cell.rate},
                      {"drop_measured", mean_of(dropped)},
                      {"sequences", c.sweep.sequences},
                      {"frames", frames},
                      {"scenario", scenario},
                      {"metrics", metrics_row(m, metrics)}});
    };
    DatasetEvaluation reference;
    for (const auto& m : run.models) {
      capture_torch::InferRun ir;
      ir.data = go.out;
      ir.checkpoint = m.checkpoint;
      ir.out = run.out / "pred" / m.name / cell.name;
      ir.split = "all";
      ir.threads = run.threads;
      capture_torch::infer(ir);
      reference = evaluate_dataset(ir.out, go.out, "all", metrics, run.training_data);
      row(m.name, reference.all, reference.frames);
    }
    row("mean-pose", reference.mean_pose, reference.frames);
    // The viewer's sequences.
    for (const auto& v : c.sweep.viewer) {
      double level = 0, rate = 0;
      if (std::sscanf(v.c_str(), "%lf/%lf", &level, &rate) != 2)
        throw InputError("sweep.viewer: '" + v + "' is not \"level/rate\"");
      if (sweep_cell_name(level, rate) != cell.name) continue;
      const std::string seq = sim::sequence_name(0);
      const fs::path file = fs::path("viewer") / (cell.name + "_" + seq + ".json");
      fs::create_directories(run.out / "viewer");
      write_file_atomic(run.out / file, viewer_file(go.out, seq, run.models, run.out / "pred", cell.name,
                                                    c.sweep.viewer_points, metrics.fps)
                                            .dump());
      viewer.push_back({{"title", fmt::format("occlusion {:g}, drop {:g}, {}", level, rate, seq)},
                        {"file", file.string()}});
    }
    fs::create_directories(cell_file.parent_path());
    write_file_atomic(cell_file, json{{"key", key}, {"rows", rows}, {"viewer", viewer}}.dump(1));
    for (const auto& r : rows) results["rows"].push_back(r);
    for (const auto& v : viewer) results["viewer"].push_back(v);
    progress.advance();
  }
  progress.finish();
  SweepSummary s;
  s.cells = cells.size();
  s.rows = results["rows"].size();
  s.results = run.out / "results.json";
  write_file_atomic(s.results, results.dump(1));
  return s;
}

}  // namespace bml::eval
