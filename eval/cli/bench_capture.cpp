// `bmlicap bench capture`: inference throughput of the BMLiCap networks on this machine, the
// tiny and small presets side by side, and the single-pass model beside a K-step iterative
// refinement with the same backbone, all measured in one run.
#include <fmt/format.h>

#include "bml/capture/train_config.hpp"
#include "bml/capture_torch/trainer.hpp"
#include "bml/core/bench.hpp"
#include "command.hpp"

namespace {

struct Options {
  int points = 512;
  int window = 16;
  int batch = 4;
  int refine_steps = 3;
  double seconds = 2.0;
};

void run(const Options& o, bml::bench::Report& report) {
  const int threads = bml::cli::thread_count();
  auto config = [&](const char* model, int steps) {
    bml::capture::TrainConfig c;
    c.model = model;
    c.points = o.points;
    c.window = o.window;
    c.batch = o.batch;
    c.refine_steps = steps;
    return c;
  };
  const double tiny = bml::capture_torch::inference_frames_per_second(config("tiny", 1), threads, o.seconds);
  const double small =
      bml::capture_torch::inference_frames_per_second(config("small", 1), threads, o.seconds);
  const double refined =
      bml::capture_torch::inference_frames_per_second(config("small", o.refine_steps), threads, o.seconds);
  const std::string shape =
      fmt::format("{} threads, {}, {} windows of {} frames x {} points", threads,
                  bml::capture_torch::default_device(), o.batch, o.window, o.points);
  report.compare("infer: tiny model", tiny, "small model", small, "frames/s", true, shape);
  report.compare(fmt::format("infer: small model, {}-step iterative refinement", o.refine_steps), refined,
                 "small model, single pass", small, "frames/s", true, shape);
}

void setup(CLI::App& bench) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = bml::cli::add_bench_suite(
      bench, "capture",
      "BMLiCap inference throughput: tiny vs small, single pass vs K-step refinement (one run)",
      [o](bml::bench::Report& r) { run(*o, r); });
  cmd->add_option("--points", o->points, "Points per frame")->capture_default_str();
  cmd->add_option("--window", o->window, "Frames per window")->capture_default_str();
  cmd->add_option("--batch", o->batch, "Windows per forward pass")->capture_default_str();
  cmd->add_option("--refine-steps", o->refine_steps, "Steps of the refinement variant")
      ->capture_default_str();
  cmd->add_option("--seconds", o->seconds, "Minimum timed seconds per model")->capture_default_str();
}

BML_CLI_COMMAND("bench", 50, setup);

}  // namespace
