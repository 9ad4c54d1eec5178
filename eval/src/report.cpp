// write_report: validate the whole sweep first, then write CSV, markdown, plots and the HTML last.
#include "bml/eval/report.hpp"

#include <spdlog/spdlog.h>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "report_model.hpp"

namespace bml::eval {
namespace fs = std::filesystem;

Rgb report_model_color(size_t model_index) {
  // Apart from bml::label_color's table, so skeletons never look like labelled points.
  static const Rgb table[] = {{230, 170, 0},  {220, 0, 220},   {0, 190, 230}, {110, 200, 0},
                              {255, 80, 120}, {150, 110, 255}, {0, 140, 110}, {190, 140, 90}};
  return table[model_index % (sizeof(table) / sizeof(table[0]))];
}

Rgb viewer_gt_color() {
  return {255, 255, 255};
}

Rgb viewer_background_color() {
  return {17, 20, 26};
}

Rgb viewer_dropped_color() {
  return {210, 40, 40};
}

ReportSummary write_report(const fs::path& sweep_dir, const fs::path& out_dir) {
  const report::Sweep sweep = report::read_sweep(sweep_dir);
  spdlog::info("report: {} rows, {} models, {} viewer files read from {}", sweep.rows.size(),
               sweep.models.size(), sweep.viewers.size(), sweep_dir.string());

  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw RuntimeError(out_dir.string() + ": cannot create output directory: " + ec.message());

  ReportSummary summary;
  summary.rows = sweep.rows.size();
  summary.models = sweep.models;
  summary.viewers = sweep.viewers.size();
  const std::vector<report::Table> tables = report::sweep_tables(sweep);

  summary.csv = out_dir / "report.csv";
  write_file_atomic(summary.csv, report::sweep_csv(sweep));
  summary.markdown = out_dir / "report.md";
  write_file_atomic(summary.markdown, report::tables_markdown(sweep, tables));
  const std::vector<report::PlotFile> plots = report::write_plots(sweep, out_dir);
  for (const auto& p : plots) summary.plots.push_back(out_dir / p.file);
  spdlog::info("report: {} plots written", plots.size());

  summary.index_html = out_dir / "index.html";
  write_file_atomic(summary.index_html, report::report_html(sweep, tables, plots));
  return summary;
}

}  // namespace bml::eval
