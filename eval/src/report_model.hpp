#pragma once
// The validated sweep result the report is made from, and the report's parts (private to eval).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace bml::eval::report {

struct Metric {
  std::string key, label;
};

// One row of results.json; NaN stands for null (n/a).
struct SweepRow {
  std::string model;
  size_t model_index = 0, level_index = 0, rate_index = 0;
  double occlusion_target = 0, occlusion_measured = 0, drop_rate = 0;
  double drop_measured = 0;  // NaN where the row does not give it
  int64_t sequences = 0, frames = 0;
  std::vector<double> metrics;  // in the order of Sweep::metrics
};

struct ViewerFrame {
  double t = 0;
  bool dropped = false;
  std::vector<double> points;                       // x, y, z per point
  std::vector<int> labels;                          // one per point
  std::vector<double> gt;                           // x, y, z per joint
  std::map<std::string, std::vector<double>> pred;  // model -> joints (NaN: that joint not predicted)
};

// One viewer file of results.json's "viewer" list.
struct Viewer {
  std::string title, file;  // file relative to the sweep directory, as listed
  double fps = 0;
  std::vector<int> parents;
  std::map<int, std::string> label_names;
  std::vector<std::string> models;
  std::vector<ViewerFrame> frames;
};

struct Sweep {
  std::filesystem::path dir;
  std::vector<std::string> models;
  std::vector<double> levels, rates;
  std::vector<Metric> metrics;
  std::vector<SweepRow> rows;
  bool has_drop_measured = false;  // some row gives its measured drop rate
  std::vector<Viewer> viewers;
  // The row of one (model, level, rate) cell, or null when the sweep has none.
  const SweepRow* find(size_t model, size_t level, size_t rate) const;
};

// Reads results.json and every viewer file; InputError "<file>: <json path>: <fault>" otherwise.
Sweep read_sweep(const std::filesystem::path& dir);

// A table as header and cells, rendered to markdown or HTML.
struct Table {
  std::string title;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};
// One table per metric, one of the measured occlusion (and drop rate, when the sweep gives it):
// rows are models, columns the
// (occlusion level, drop rate) cells; "-" where the sweep has no row, "n/a" for NaN.
std::vector<Table> sweep_tables(const Sweep& sweep);
std::string tables_markdown(const Sweep& sweep, const std::vector<Table>& tables);
std::string tables_html(const std::vector<Table>& tables);
// Long format: one line per row of results.json (drop_measured after drop_rate when given).
std::string sweep_csv(const Sweep& sweep);

// A written plot: file name in the output directory and a caption.
struct PlotFile {
  std::string file, caption;
};
// Per metric: against occlusion level (one panel per drop rate) and against drop rate (one
// panel per occlusion level), one line per model.
std::vector<PlotFile> write_plots(const Sweep& sweep, const std::filesystem::path& out_dir);

// index.html: tables, plots and one 3D viewer per viewer file, scripts and data inlined.
std::string report_html(const Sweep& sweep, const std::vector<Table>& tables,
                        const std::vector<PlotFile>& plots);
// Escapes &, <, >, " for HTML text and attributes.
std::string html_escape(const std::string& s);

}  // namespace bml::eval::report
