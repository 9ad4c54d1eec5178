#pragma once
// The config of the main job (`bmlicap run`): a `run` section naming the
// stages, then one section per stage input. Module sections keep their own
// schemas; this struct only composes them.
#include <bml/capture/train_config.hpp>
#include <bml/core/config.hpp>
#include <bml/eval/metrics.hpp>
#include <bml/sim/generator_config.hpp>
#include <cstdint>
#include <string>
#include <vector>

namespace bml::eval {

struct RunSection {
  std::string name = "quickstart";
  uint64_t seed = 20261212;
  std::string out = "out/quickstart";
  std::vector<std::string> stages;

  template <class V>
  void visit(V& v) {
    v.field("name", name, cfg::doc("name of the run, used in reports"));
    v.field("seed", seed, cfg::doc("master seed; every output is a function of (config, seed, index)"));
    v.field("out", out, cfg::doc("output directory (relative to the working directory; --out overrides)"));
    v.field("stages", stages, cfg::doc("stages to run, in order (bmlicap run --list-stages)"));
  }
};

// Where motion comes from, for the stages that need motion.
struct MotionSpec {
  std::string source = "synthetic";
  cfg::FilePath file;
  double fps = 0.0;
  int frames = 320;
  int clips = 8;

  template <class V>
  void visit(V& v) {
    v.field("source", source, cfg::doc("motion source").one_of({"synthetic", "procedural", "bvh"}));
    v.field("file", file, cfg::doc("motion file for source: bvh").existing());
    v.field("fps", fps, cfg::doc("resample to this rate (0 = the source's)").in("Hz").range(0, 1000));
    v.field("frames", frames, cfg::doc("frames per synthetic or procedural clip").range(32, 100000));
    v.field("clips", clips, cfg::doc("number of synthetic or procedural clips").range(1, 10000));
  }
};

// The representation compression study (method doc section 13).
struct StudySpec {
  int window = 32;
  std::vector<double> fractions = {0.5, 0.25, 0.125, 0.0625};
  std::vector<std::string> representations = {"bezier_tad", "linear", "dct", "bspline"};

  template <class V>
  void visit(V& v) {
    v.field("window", window, cfg::doc("frames per non-overlapping window").range(4, 1024));
    v.field("fractions", fractions, cfg::doc("retained fractions r (M = ceil(r T))").range(0.001, 1));
    v.field("representations", representations,
            cfg::doc("representations compared: bezier_tad, linear, dct, bspline"));
  }
};

// The closed-loop evaluation: which split is scored, and the metric switches.
struct EvaluateSpec {
  std::string split = "val";
  MetricOptions metrics;

  template <class V>
  void visit(V& v) {
    v.field("split", split,
            cfg::doc("dataset split scored by infer/evaluate").one_of({"train", "val", "all"}));
    v.section("metrics", metrics, "metric conventions (evaluation-protocol.md)");
  }
};

// The closed-loop robustness sweep: deterministic test scenarios at each occlusion level x
// frame-drop rate, never used in training, scored for every model.
struct SweepSpec {
  std::vector<double> occlusion_levels = {0.0, 0.2, 0.4, 0.6, 0.8};
  std::vector<double> drop_rates = {0.0, 0.25, 0.5};
  int sequences = 2;
  int frames = 32;
  uint64_t seed = 0;
  int clutter = 0;
  std::string occlusion_mode;  // empty: generate.scene.occlusion.mode
  std::string crop;            // empty: generate.crop.method
  std::vector<std::string> viewer = {"0.4/0.25"};
  int viewer_points = 3000;

  template <class V>
  void visit(V& v) {
    v.field("occlusion_levels", occlusion_levels,
            cfg::doc("target external occlusion ratios (the controller's walls)").range(0, 0.9));
    v.field("drop_rates", drop_rates, cfg::doc("probability that a frame is dropped").range(0, 0.95));
    v.field("sequences", sequences, cfg::doc("test sequences per (level, rate) cell").range(1, 10000));
    v.field("frames", frames, cfg::doc("frames per test sequence").range(16, 100000));
    v.field("seed", seed,
            cfg::doc("seed of the test scenarios; 0 = generate.dataset.seed + 1000003, which no training set "
                     "of this config uses"));
    v.field("clutter", clutter,
            cfg::doc("random boxes in the test scenes (0: occlusion only from the controlled wall)").range(0, 1000));
    v.field("occlusion_mode", occlusion_mode,
            cfg::doc("occluder the test scenes' controller sizes (empty: generate.scene.occlusion.mode)")
                .one_of({"", "lower_body_wall", "passing", "joints"}));
    v.field("crop", crop,
            cfg::doc("how the test scenes' human/ points are cut: labels, or segmented without labels (empty: "
                     "generate.crop.method)")
                .one_of({"", "labels", "segmented"}));
    v.field("viewer", viewer, cfg::doc("cells shown in the report's 3D viewer, as \"level/rate\" (first sequence)"));
    v.field("viewer_points", viewer_points, cfg::doc("most points per viewer frame").range(100, 100000));
  }
};

struct RunConfig {
  RunSection run;
  sim::GeneratorConfig generate;
  capture::TrainConfig train;
  std::vector<std::string> baselines;
  std::vector<std::string> ablations;
  EvaluateSpec evaluate;
  SweepSpec sweep;
  MotionSpec motion;
  StudySpec representation_study;

  template <class V>
  void visit(V& v) {
    v.section("run", run, "the job: name, seed, output, stages");
    v.section("generate", generate, "the synthetic dataset of the generate stage (as bmlicap generate)");
    v.section("train", train, "the BMLiCap model and its training (as bmlicap train)");
    v.field("baselines", baselines,
            cfg::doc("architectures trained beside it by the train stage, same data and schedule "
                     "(lidarcap, livehps), into train_<name>/"));
    v.field("ablations", ablations,
            cfg::doc("BMLiCap ablations trained beside it, same data and schedule (linear, no_tad, single_level, "
                     "no_block_mask, no_mma), into train_ablation_<name>/"));
    v.section("evaluate", evaluate, "closed-loop scoring of the predictions on the generated dataset");
    v.section("sweep", sweep, "the occlusion x frame-drop sweep over every trained model");
    v.section("motion", motion, "motion input of the motion stages");
    v.section("representation_study", representation_study, "the representation compression study");
  }
};

}  // namespace bml::eval
