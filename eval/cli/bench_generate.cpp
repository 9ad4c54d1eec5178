// `bmlicap bench generate`: end-to-end dataset generation on the default
// scenario (OS1-128 x 1024, one subject, 20 occluders, noise and rolling
// shutter, PCD + npz), against the sensor's own frame rate.
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>

#include "bml/core/bench.hpp"
#include "bml/sim/generator.hpp"
#include "command.hpp"

namespace {

struct Options {
  // The default dataset's sequence length (configs/generate.yaml), four sequences.
  int frames = 64;
  int sequences = 4;
  int workers = 0;  // 0 = one per thread
};

void run(const Options& o, bml::bench::Report& report) {
  bml::sim::GeneratorConfig c;
  c.dataset.sequences = o.sequences;
  c.dataset.frames = o.frames;
  c.dataset.slices = 64;
  c.sensor.model = "os1-128";
  c.sensor.columns = 1024;
  c.scene.clutter.count = 20;
  const auto dir =
      std::filesystem::temp_directory_path() / ("bml_bench_generate_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  bml::sim::GenerateOptions g;
  g.out = dir;
  g.workers = o.workers > 0 ? o.workers : bml::cli::thread_count();
  // The body is built once per process; build it before the clock starts.
  bml::sim::validate_generator_config(c);
  const auto start = std::chrono::steady_clock::now();
  const auto summary = bml::sim::generate(c, g);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  uintmax_t bytes = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file()) bytes += e.file_size();
  std::filesystem::remove_all(dir);
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  const double fps = summary.frames / seconds;
  report.compare(
      "generate: frames/s (OS1-128x1024, 20 occluders, 64 slices, noise, PCD+npz)", fps, "sensor real time",
      10.0, "frames/s", true,
      std::to_string(bml::cli::thread_count()) + " threads, " + std::to_string(g.workers) + " workers");
  report.add("generate: bytes per frame", static_cast<double>(bytes) / summary.frames, "B");
  report.add("generate: peak RSS", ru.ru_maxrss / 1024.0, "MiB");
  // Where the time goes, as fractions of the instrumented total.
  const auto& t = summary.timings;
  const double total = t.total();
  const std::pair<const char*, double> parts[] = {{"setup (layout, body, motion, MuJoCo)", t.setup},
                                                  {"occlusion control probes", t.control},
                                                  {"simulation + skinning in sweeps", t.world},
                                                  {"ray casting + noise", t.cast},
                                                  {"occlusion measurement", t.occlusion},
                                                  {"writing (PCD, npz, checksums)", t.write}};
  for (const auto& [name, share] : parts)
    report.add(std::string("generate: time share, ") + name, 100.0 * share / total, "%");
}

void setup(CLI::App& bench) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = bml::cli::add_bench_suite(
      bench, "generate", "End-to-end dataset generation (default scenario) against the sensor's real time",
      [o](bml::bench::Report& r) { run(*o, r); });
  cmd->add_option("--frames", o->frames, "Frames per sequence")->capture_default_str();
  cmd->add_option("--sequences", o->sequences, "Sequences")->capture_default_str();
  cmd->add_option("--workers", o->workers, "Sequences in parallel (0 = one per thread)")
      ->capture_default_str();
}

BML_CLI_COMMAND("bench", 40, setup);

}  // namespace
