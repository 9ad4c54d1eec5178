// bmlicap: one binary, one subcommand per file in this folder.
// Exit codes: 0 ok, 1 runtime failure, 2 bad usage, config or input.
#include <tbb/global_control.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <thread>
#include <vector>

#include "bml/capture_torch/trainer.hpp"
#include "bml/core/bench.hpp"
#include "bml/core/error.hpp"
#include "bml/core/limits.hpp"
#include "bml/core/log.hpp"
#include "command.hpp"

namespace bml::cli {
namespace {

struct Entry {
  std::string parent;
  int order;
  Setup setup;
};

std::vector<Entry>& registry() {
  static std::vector<Entry> entries;
  return entries;
}

int g_threads = 1;

}  // namespace

Registrar::Registrar(const char* parent, int order, Setup setup) {
  registry().push_back(Entry{parent, order, setup});
}

void register_all(CLI::App& app) {
  auto entries = registry();
  std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    if (a.parent.empty() != b.parent.empty()) return a.parent.empty();
    return a.order < b.order;
  });
  for (const auto& e : entries) {
    CLI::App* parent = &app;
    if (!e.parent.empty()) {
      const auto found = app.get_subcommands([&](CLI::App* s) { return s->get_name() == e.parent; });
      if (found.empty()) throw RuntimeError("cli: parent command '" + e.parent + "' is not registered");
      parent = found.front();
    }
    e.setup(*parent);
  }
}

CLI::App* add_bench_suite(CLI::App& bench, const std::string& name, const std::string& description,
                          std::function<void(bench::Report&)> run) {
  auto json = std::make_shared<std::string>();
  CLI::App* sub = bench.add_subcommand(name, description);
  sub->add_option("--json", *json, "Also write every printed figure as JSON to FILE");
  sub->callback([name, json, run] {
    bench::Report report(name);
    run(report);
    report.print(std::cout);
    if (!json->empty()) report.write_json(*json);
  });
  return sub;
}

int thread_count() {
  return g_threads;
}

}  // namespace bml::cli

int main(int argc, char** argv) {
  CLI::App app{
      "bmlicap: synthetic LiDAR human-motion data generator, BMLiCap pipeline and evaluation harness.\n"
      "Exit codes: 0 ok, 1 runtime failure, 2 bad usage, config or input."};
  app.require_subcommand(1);
  app.set_version_flag("--version", [] { return "bmlicap 0.1.0 (" + bml::capture_torch::torch_build_info() + ")"; });
  std::string level = "info";
  app.add_option("--log-level", level, "Log level: trace, debug, info, warn, error, off")
      ->capture_default_str();
  bml::cli::g_threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  app.add_option("--threads", bml::cli::g_threads, "Worker threads for every parallel stage")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  std::string device = "cpu";
  app.add_option("--device", device, "Device of the networks (train, pretrain, infer, run, sweep, bench): cpu, cuda or cuda:N")
      ->capture_default_str();
  uint64_t max_file_mb = bml::ProcessLimits{}.max_file_bytes >> 20, max_memory_mb = 0;
  app.add_option("--max-file-mb", max_file_mb, "Largest input file any reader accepts (MiB)")
      ->check(CLI::Range(uint64_t{1}, uint64_t{1} << 30))
      ->capture_default_str();
  app.add_option("--max-memory-mb", max_memory_mb,
                 "Resident memory cap (MiB) checked between frames, batches and cells; 0 = 90 % of physical memory")
      ->check(CLI::Range(uint64_t{0}, uint64_t{1} << 30))
      ->capture_default_str();
  std::unique_ptr<tbb::global_control> threads;
  app.parse_complete_callback([&] {
    bml::log::setup(level);
    const uint64_t memory = max_memory_mb ? max_memory_mb << 20 : bml::physical_memory_bytes() / 10 * 9;
    bml::set_process_limits({max_file_mb << 20, memory});
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    static_cast<size_t>(bml::cli::g_threads));
    bml::capture_torch::set_default_device(device);
  });

  try {
    bml::cli::register_all(app);
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? bml::kExitOk : bml::kExitInput;
  } catch (const bml::InputError& e) {
    std::fprintf(stderr, "bmlicap: error: %s\n", e.what());
    return bml::kExitInput;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "bmlicap: failed: out of memory (lower --threads, workers or batch, or set --max-memory-mb)\n");
    return bml::kExitRuntime;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bmlicap: failed: %s\n", e.what());
    return bml::kExitRuntime;
  }
  return bml::kExitOk;
}
