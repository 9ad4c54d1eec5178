// The sweep's PNG plots: every metric against occlusion level and against drop rate.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "bml/core/plot.hpp"
#include "bml/eval/report.hpp"
#include "report_model.hpp"

namespace bml::eval::report {
namespace fs = std::filesystem;
namespace {

constexpr int kPanelWidth = 620, kPanelHeight = 400, kColumns = 2;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The y bounds of one metric over every row, shared by all panels of its plots.
std::optional<std::pair<double, double>> metric_range(const Sweep& s, size_t metric) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& r : s.rows)
    if (std::isfinite(r.metrics[metric])) {
      lo = std::min(lo, r.metrics[metric]);
      hi = std::max(hi, r.metrics[metric]);
    }
  if (!std::isfinite(lo)) return std::nullopt;
  return std::make_pair(lo, hi);
}

// One line per model over the levels (by_level) or the rates, the other index held fixed.
LinePlot panel(const Sweep& s, size_t metric, bool by_level, size_t fixed) {
  LinePlot p;
  const std::string& label = s.metrics[metric].label;
  // Short titles: the metric is the y label, and a long title would run into it.
  p.title = by_level ? fmt::format("drop rate {:g}", s.rates[fixed])
                     : fmt::format("occlusion {:g}", s.levels[fixed]);
  p.x_label = by_level ? "occlusion level (target)" : "frame-drop rate";
  p.y_label = label;
  p.y_range = metric_range(s, metric);
  const std::vector<double>& xs = by_level ? s.levels : s.rates;
  for (size_t m = 0; m < s.models.size(); ++m) {
    Series line{s.models[m], xs, {}, report_model_color(m)};
    for (size_t i = 0; i < xs.size(); ++i) {
      const SweepRow* r = by_level ? s.find(m, i, fixed) : s.find(m, fixed, i);
      line.y.push_back(r ? r->metrics[metric] : kNaN);
    }
    p.series.push_back(std::move(line));
  }
  return p;
}

// Panels in a grid of up to two columns (1240 px, shown unscaled on the page), one PNG.
void write_panels(const fs::path& file, const std::vector<LinePlot>& panels) {
  const int n = static_cast<int>(panels.size());
  const int cols = std::min(n, kColumns), rows = (n + kColumns - 1) / kColumns;
  Canvas canvas(cols * kPanelWidth, rows * kPanelHeight);
  for (int i = 0; i < n; ++i)
    draw_line_plot(canvas, panels[static_cast<size_t>(i)], (i % kColumns) * kPanelWidth,
                   (i / kColumns) * kPanelHeight, kPanelWidth, kPanelHeight);
  canvas.write_png(file);
}

}  // namespace

std::vector<PlotFile> write_plots(const Sweep& s, const fs::path& out_dir) {
  std::vector<PlotFile> files;
  for (size_t m = 0; m < s.metrics.size(); ++m) {
    const Metric& metric = s.metrics[m];
    std::vector<LinePlot> by_level, by_rate;
    for (size_t k = 0; k < s.rates.size(); ++k) by_level.push_back(panel(s, m, true, k));
    for (size_t l = 0; l < s.levels.size(); ++l) by_rate.push_back(panel(s, m, false, l));
    const std::string level_file = metric.key + "_vs_occlusion.png",
                      rate_file = metric.key + "_vs_drop_rate.png";
    write_panels(out_dir / level_file, by_level);
    files.push_back({level_file, metric.label + " against occlusion level, one panel per drop rate"});
    write_panels(out_dir / rate_file, by_rate);
    files.push_back({rate_file, metric.label + " against frame-drop rate, one panel per occlusion level"});
  }
  return files;
}

}  // namespace bml::eval::report
