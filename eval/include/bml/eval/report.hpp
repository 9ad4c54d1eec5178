#pragma once
// The sweep report: a sweep result directory (results.json + viewer files) turned into
// report.csv, report.md, PNG plots and index.html with an interactive 3D viewer.
#include <bml/core/image.hpp>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace bml::eval {

// What write_report wrote.
struct ReportSummary {
  std::filesystem::path index_html, csv, markdown;
  std::vector<std::filesystem::path> plots;
  size_t rows = 0;                  // rows of results.json
  std::vector<std::string> models;  // results.json "models", in order
  size_t viewers = 0;               // 3D viewers embedded in index.html
};

// Reads and validates SWEEP/results.json and every viewer file it lists, then writes the report
// into out_dir (created when absent; existing files of the same names are replaced), each file
// atomically and index.html last. A malformed input is an InputError naming the file, the JSON
// path and the fault ("results.json: rows[3].metrics.mpjpe_mm: expected a number"), raised
// before anything is written; unknown keys are faults too. null (how NaN and inf are written) is
// "n/a" in metrics, occlusion_measured and the optional drop_measured, and a joint left out of
// a prediction; anywhere else it is a fault.
ReportSummary write_report(const std::filesystem::path& sweep_dir, const std::filesystem::path& out_dir);

// Colours the report draws with: a model's colour (index into results.json "models") in the
// plots and for its skeleton in the viewer, the ground-truth skeleton, the viewer background and
// the mark of a dropped frame. Points are drawn in bml::label_color(label).
Rgb report_model_color(size_t model_index);
Rgb viewer_gt_color();
Rgb viewer_background_color();
Rgb viewer_dropped_color();

}  // namespace bml::eval
