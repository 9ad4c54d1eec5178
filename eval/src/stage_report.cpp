// The report stage: the sweep's results as CSV, markdown, plots and an HTML page with a 3D viewer.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <bml/core/error.hpp>
#include <string>

#include "bml/eval/report.hpp"
#include "stages.hpp"

namespace bml::eval {

void validate_report(const RunConfig& config) {
  const auto& s = config.run.stages;
  if (std::find(s.begin(), s.end(), "sweep") == s.end())
    throw InputError("run.stages: report needs the sweep stage before it");
}

void run_report(StageContext& context) {
  const ReportSummary r = write_report(context.out / "sweep", context.out / "report");
  for (const auto& p : {r.index_html, r.csv, r.markdown})
    context.manifest.add_file(context.out, std::filesystem::relative(p, context.out).string());
  for (const auto& p : r.plots) context.manifest.add_file(context.out, std::filesystem::relative(p, context.out).string());
  spdlog::info("report: {} rows, {} models, {} viewers -> {}", r.rows, r.models.size(), r.viewers,
               r.index_html.string());
}

}  // namespace bml::eval
