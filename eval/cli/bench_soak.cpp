// `bmlicap bench soak`: one long generation run (10k frames by default) while a sampler thread
// reads the resident memory; after warm-up it must stay flat (growth reported as a ratio).
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>
#include <vector>

#include "bml/core/bench.hpp"
#include "bml/core/limits.hpp"
#include "bml/sim/generator.hpp"
#include "command.hpp"

namespace {

struct Options {
  int frames = 500;
  int sequences = 20;
  int workers = 0;  // 0 = one per thread
};

struct Sample {
  double seconds;
  uint64_t rss;
};

void run(const Options& o, bml::bench::Report& report) {
  bml::sim::GeneratorConfig c;
  c.dataset.sequences = o.sequences;
  c.dataset.frames = o.frames;
  c.dataset.slices = 8;
  c.sensor.model = "os1-32";
  c.sensor.columns = 512;
  c.scene.clutter.count = 10;
  const auto dir = std::filesystem::temp_directory_path() / ("bml_bench_soak_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  bml::sim::GenerateOptions g;
  g.out = dir;
  g.workers = o.workers > 0 ? o.workers : bml::cli::thread_count();
  bml::sim::validate_generator_config(c);
  // The sampler: resident memory every 20 ms while the generator runs.
  std::vector<Sample> samples;
  std::atomic<bool> done{false};
  const auto start = std::chrono::steady_clock::now();
  std::thread sampler([&] {
    while (!done) {
      samples.push_back({std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                         bml::resident_bytes()});
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  bml::sim::GenerateSummary summary;
  try {
    summary = bml::sim::generate(c, g);
  } catch (...) {
    done = true;
    sampler.join();
    std::filesystem::remove_all(dir);
    throw;
  }
  done = true;
  sampler.join();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::filesystem::remove_all(dir);
  // Warm-up: the first quarter of the run (body, MuJoCo models, caches, and the allocator pools of
  // every worker thread, which glibc fills over the first sequences).
  uint64_t warm = 0, peak = 0, low = UINT64_MAX;
  for (const auto& s : samples) {
    if (s.seconds < 0.25 * seconds) continue;
    if (warm == 0) warm = s.rss;
    peak = std::max(peak, s.rss);
    low = std::min(low, s.rss);
  }
  if (warm == 0) warm = low = peak = bml::resident_bytes();
  // The resident size at half time: a leak keeps growing over the second half, a warm pool does not.
  uint64_t mid = warm;
  for (const auto& s : samples)
    if (s.seconds <= 0.5 * seconds) mid = s.rss;
  const double mib = 1 << 20;
  report.add("soak: frames generated", static_cast<double>(summary.frames), "frames",
             std::to_string(o.sequences) + " x " + std::to_string(o.frames) + ", OS1-32x512, " +
                 std::to_string(g.workers) + " workers");
  report.add("soak: frames/s", summary.frames / seconds, "frames/s");
  report.add("soak: RSS after warm-up", warm / mib, "MiB");
  report.add("soak: RSS lowest after warm-up", low / mib, "MiB");
  report.add("soak: RSS peak after warm-up", peak / mib, "MiB");
  report.add("soak: RSS at the end", samples.empty() ? 0.0 : samples.back().rss / mib, "MiB");
  report.add("soak: RSS at half time", mid / mib, "MiB");
  report.compare("soak: RSS growth (peak / after warm-up)", static_cast<double>(peak) / static_cast<double>(warm),
                 "flat", 1.0, "x", false, "goal <= 1.10");
}

void setup(CLI::App& bench) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = bml::cli::add_bench_suite(
      bench, "soak", "Resident memory over one long generation run (10k frames): flat after warm-up",
      [o](bml::bench::Report& r) { run(*o, r); });
  cmd->add_option("--frames", o->frames, "Frames per sequence")->capture_default_str();
  cmd->add_option("--sequences", o->sequences, "Sequences")->capture_default_str();
  cmd->add_option("--workers", o->workers, "Sequences in parallel (0 = one per thread)")->capture_default_str();
}

BML_CLI_COMMAND("bench", 45, setup);

}  // namespace
