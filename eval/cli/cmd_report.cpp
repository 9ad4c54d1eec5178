// `bmlicap report --sweep DIR --out DIR`: the HTML/markdown/CSV report of an occlusion sweep.
#include <cstdio>
#include <filesystem>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "bml/eval/report.hpp"
#include "command.hpp"

namespace {

struct Options {
  std::string sweep, out;
  bool force = false;
};

void run(const Options& o) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!o.force && fs::is_directory(o.out, ec) && !fs::is_empty(o.out, ec))
    throw bml::InputError(o.out + ": output directory is not empty (use --force to write into it)");
  // Removed again when this command created it and then fails.
  bml::OutputDir out(o.out, bml::ExistingOutput::kOverwrite);
  const bml::eval::ReportSummary s = bml::eval::write_report(o.sweep, out.path());
  out.keep();
  std::printf("report: %zu rows, %zu models, %zu plots, %zu viewer%s; %s, %s\n", s.rows, s.models.size(),
              s.plots.size(), s.viewers, s.viewers == 1 ? "" : "s", s.csv.c_str(), s.markdown.c_str());
  std::printf("%s\n", s.index_html.c_str());
}

void setup(CLI::App& app) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "report",
      "Report of an occlusion / frame-drop sweep directory (results.json and its viewer files): report.csv "
      "(one line per row), report.md (one table per metric), PNG plots against occlusion level and drop "
      "rate, "
      "and index.html with the tables, the plots and an interactive 3D viewer (points by label, ground-truth "
      "and predicted skeletons). Prints the path of index.html last");
  cmd->add_option("--sweep", o->sweep, "Sweep result directory holding results.json")->required();
  cmd->add_option("--out", o->out, "Output directory (refused when not empty, unless --force)")->required();
  cmd->add_flag("--force", o->force,
                "Write into a non-empty output directory, replacing files of the same names");
  cmd->callback([o] { run(*o); });
}

BML_CLI_COMMAND("", 65, setup);

}  // namespace
