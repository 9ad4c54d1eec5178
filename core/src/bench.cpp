#include "bml/core/bench.hpp"

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"

namespace bml::bench {
namespace {

// Collects per-repetition real time per iteration, printing nothing.
class Capture : public benchmark::BenchmarkReporter {
 public:
  bool ReportContext(const Context&) override { return true; }
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs)
      if (r.run_type == Run::RT_Iteration && r.iterations > 0)
        seconds.push_back(r.real_accumulated_time / static_cast<double>(r.iterations));
  }
  std::vector<double> seconds;
};

}  // namespace

void Report::add(std::string name, double value, std::string unit, std::string note) {
  figures_.push_back(
      Figure{std::move(name), value, std::move(unit), {}, std::nullopt, std::nullopt, std::move(note)});
}

void Report::compare(std::string name, double value, std::string reference_name, double reference,
                     std::string unit, bool higher_is_better, std::string note) {
  Figure f{std::move(name), value,        std::move(unit), std::move(reference_name),
           reference,       std::nullopt, std::move(note)};
  if (higher_is_better ? reference > 0 : value > 0)
    f.ratio = higher_is_better ? value / reference : reference / value;
  figures_.push_back(std::move(f));
}

void Report::print(std::ostream& out) const {
  out << fmt::format("bench {}\n", suite_);
  for (const auto& f : figures_) {
    out << fmt::format("  {:<48} {:>12.4g} {:<12}", f.name, f.value, f.unit);
    if (f.reference)
      out << fmt::format(" vs {} {:.4g}: {:.2f}x", f.reference_name, *f.reference, f.ratio.value_or(0.0));
    if (!f.note.empty()) out << "  (" << f.note << ")";
    out << "\n";
  }
}

void Report::write_json(const std::filesystem::path& path) const {
  nlohmann::json j;
  j["suite"] = suite_;
  j["figures"] = nlohmann::json::array();
  for (const auto& f : figures_) {
    nlohmann::json e{{"name", f.name}, {"value", f.value}, {"unit", f.unit}};
    if (f.reference) {
      e["reference_name"] = f.reference_name;
      e["reference"] = *f.reference;
      e["ratio"] = f.ratio ? nlohmann::json(*f.ratio) : nlohmann::json(nullptr);
    }
    if (!f.note.empty()) e["note"] = f.note;
    j["figures"].push_back(std::move(e));
  }
  write_file_atomic(path, j.dump(2) + "\n");
}

double seconds_per_call(const std::string& name, const std::function<void()>& fn, double min_time_s,
                        int repeats) {
  benchmark::ClearRegisteredBenchmarks();
  benchmark::RegisterBenchmark(name.c_str(),
                               [&fn](benchmark::State& st) {
                                 for (auto _ : st) fn();
                               })
      ->MinTime(min_time_s)
      ->Repetitions(std::max(1, repeats))
      ->UseRealTime();
  Capture capture;
  benchmark::RunSpecifiedBenchmarks(&capture);
  benchmark::ClearRegisteredBenchmarks();
  if (capture.seconds.empty()) throw RuntimeError("bench: '" + name + "' produced no timing");
  std::sort(capture.seconds.begin(), capture.seconds.end());
  return capture.seconds[capture.seconds.size() / 2];
}

}  // namespace bml::bench
