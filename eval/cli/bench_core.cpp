// `bmlicap bench core`: the infrastructure's own costs. Pattern for every
// suite: measure with bml::bench::seconds_per_call, report figures (with the
// reference measured in the same run for comparisons) into the Report.
#include <random>

#include "bml/core/bench.hpp"
#include "bml/core/hash.hpp"
#include "bml/core/rng.hpp"
#include "command.hpp"

namespace {

void run(bml::bench::Report& report) {
  const int n = 1 << 16;
  volatile double sink = 0;

  // Counter-based stream draws against std::mt19937_64 as the reference.
  bml::Stream stream(1, 0, "bench");
  const double t_philox = bml::bench::seconds_per_call("philox uniform", [&] {
    double s = 0;
    for (int i = 0; i < n; ++i) s += stream.uniform();
    sink = s;
  });
  std::mt19937_64 mt(1);
  const double t_mt = bml::bench::seconds_per_call("mt19937_64 uniform", [&] {
    double s = 0;
    for (int i = 0; i < n; ++i) s += static_cast<double>(mt() >> 11) * 0x1.0p-53;
    sink = s;
  });
  report.compare("rng: philox4x32 stream uniforms", n / t_philox / 1e6, "std::mt19937_64", n / t_mt / 1e6,
                 "M/s", true);

  // Random access (what per-ray noise uses) costs one Philox block per draw.
  const double t_at = bml::bench::seconds_per_call("philox random access", [&] {
    double s = 0;
    for (int i = 0; i < n; ++i) s += stream.uniform_at(static_cast<uint64_t>(i));
    sink = s;
  });
  report.compare("rng: random-access uniform_at(k)", n / t_at / 1e6, "std::mt19937_64", n / t_mt / 1e6, "M/s",
                 true);

  // Manifest checksums.
  const std::string block(8 << 20, 'x');
  const double t_sha = bml::bench::seconds_per_call("sha256", [&] { sink = bml::sha256_hex(block).size(); });
  report.add("sha256 throughput", block.size() / t_sha / 1e6, "MB/s");
}

void setup(CLI::App& bench) {
  bml::cli::add_bench_suite(bench, "core",
                            "Infrastructure: RNG stream throughput (vs std::mt19937_64), SHA-256", run);
}

BML_CLI_COMMAND("bench", 0, setup);

}  // namespace
