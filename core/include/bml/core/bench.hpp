#pragma once
// Benchmark figures and timing. Timing runs on Google Benchmark; a Report
// collects every printed figure (name, value, unit and, for comparisons, the
// reference measured in the same run and the ratio) and writes them as JSON.
#include <filesystem>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace bml::bench {

struct Figure {
  std::string name;
  double value = 0;
  std::string unit;
  std::string reference_name;       // empty unless a comparison
  std::optional<double> reference;  // the reference's value, same unit
  std::optional<double> ratio;      // how many times better than the reference
  std::string note;
};

class Report {
 public:
  explicit Report(std::string suite) : suite_(std::move(suite)) {}
  void add(std::string name, double value, std::string unit, std::string note = {});
  // ratio = value / ref when higher is better, ref / value otherwise.
  void compare(std::string name, double value, std::string reference_name, double reference, std::string unit,
               bool higher_is_better, std::string note = {});
  const std::vector<Figure>& figures() const { return figures_; }
  const std::string& suite() const { return suite_; }
  void print(std::ostream& out) const;
  // {"suite": .., "figures": [{"name", "value", "unit", "reference_name", "reference", "ratio", "note"}]}
  void write_json(const std::filesystem::path& path) const;

 private:
  std::string suite_;
  std::vector<Figure> figures_;
};

// Seconds per call of fn: Google Benchmark sizes the loop to min_time_s and
// repeats it `repeats` times; the median is returned.
double seconds_per_call(const std::string& name, const std::function<void()>& fn, double min_time_s = 0.2,
                        int repeats = 3);

}  // namespace bml::bench
